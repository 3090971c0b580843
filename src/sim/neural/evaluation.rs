//! Evaluation and feedback bifurcation (eq. 3.8–3.10): performance E, desired performance E_d and
//! the global bifurcation parameter μ.
//!
//! τ_E dv̄/dt = −v̄ + v and E = |v̄|; τ_d dE_d/dt = −E_d + E; τ_μ dμ/dt = −μ + μ_c·G(E/E_d) with
//! G(x) = 1/(1 + e^{16x − 8}) for x < 1 and 0 for x ≥ 1. The oscillators see μ_eff, which is
//! zero while μ is below the threshold (1e−4 by default), a dt-independent reading of the paper's
//! "μ is set to zero below ≈1e−4".

/// The feedback-bifurcation sigmoid G (eq. 3.9).
#[inline]
pub fn g_sigmoid(x: f64) -> f64 {
    if x >= 1.0 {
        0.0
    } else {
        1.0 / (1.0 + libm::exp(16.0 * x - 8.0))
    }
}

/// The μ the oscillators and η see: 0 below `threshold`, μ otherwise.
#[inline]
pub fn mu_effective(mu: f64, threshold: f64) -> f64 {
    if mu < threshold {
        0.0
    } else {
        mu
    }
}

/// The performance ratio E/E_d, guarded against E_d → 0.
#[inline]
pub fn performance_ratio(e: f64, e_d: f64) -> f64 {
    e / e_d.max(1e-9)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sigmoid_checked_values() {
        assert!((g_sigmoid(0.0) - 0.99966).abs() < 1e-5);
        assert!((g_sigmoid(0.5) - 0.5).abs() < 1e-12);
        assert!((g_sigmoid(1.0 - 1e-12) - 3.35e-4).abs() < 1e-6);
        assert_eq!(g_sigmoid(1.0), 0.0);
        assert_eq!(g_sigmoid(3.0), 0.0);
    }

    #[test]
    fn threshold_zeroes_small_mu() {
        assert_eq!(mu_effective(5e-5, 1e-4), 0.0);
        assert_eq!(mu_effective(0.2, 1e-4), 0.2);
        assert!(performance_ratio(1.0, 0.0).is_finite());
    }
}
