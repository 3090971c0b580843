//! The Ekeberg muscle with stretch reflex (eq. A.7–A.10): an antagonistic pair driven by the
//! centred outputs x'_l, x'_r of one motor unit, giving one joint torque.
//!
//! T = α(σ_l − σ_r) − β(σ_l + σ_r + γ)θ − δθ̇, σ_{l,r} = tanh(x'_{l,r} ∓ k·s_m),
//! s_m = θ/Φ + R(θ̇/Φ), R(v) = sgn(v)·sqrt|v|, Φ = 2α/(βγ). The torque acts on the child body
//! of the joint about the joint axis and, equal and opposite, on the parent.

use serde::{Deserialize, Serialize};

/// Muscle constants of one robot (Table 2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MuscleParams {
    /// α (Nm): activation gain.
    pub alpha_nm: f64,
    /// β (Nm/rad): stiffness per unit co-activation.
    pub beta_nm: f64,
    /// γ (dimensionless): tonic stiffness.
    pub gamma: f64,
    /// δ (Nms/rad): damping.
    pub delta_nms: f64,
    /// Stretch-reflex gain k_m.
    pub k_reflex: f64,
}

/// What one muscle pair produced in one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MuscleOutput {
    /// Torque on the child body about the joint axis (Nm).
    pub torque_nm: f64,
    /// Activation of the l muscle.
    pub sigma_l: f64,
    /// Activation of the r muscle.
    pub sigma_r: f64,
}

impl MuscleParams {
    /// The swimmer's muscles: α 1.076, β 0.108, γ 20, δ 0.152.
    pub fn swimmer() -> Self {
        Self {
            alpha_nm: 1.076,
            beta_nm: 0.108,
            gamma: 20.0,
            delta_nms: 0.152,
            k_reflex: 0.1,
        }
    }
    /// The quadruped's muscles: α 7.935, β 1.684, γ 20, δ 1.156.
    pub fn quadruped() -> Self {
        Self {
            alpha_nm: 7.935,
            beta_nm: 1.684,
            gamma: 20.0,
            delta_nms: 1.156,
            k_reflex: 0.1,
        }
    }
    /// Φ = 2α/(βγ): the resting swing of the muscle at full activation (rad).
    pub fn phi_rad(&self) -> f64 {
        2.0 * self.alpha_nm / (self.beta_nm * self.gamma)
    }

    /// Torque and activations for oscillator outputs `x_l`, `x_r`, joint angle `theta_rad` and
    /// joint rate `theta_dot_rad_s`.
    #[inline]
    pub fn torque(&self, x_l: f64, x_r: f64, theta_rad: f64, theta_dot_rad_s: f64) -> MuscleOutput {
        let phi = self.phi_rad();
        let v = theta_dot_rad_s / phi;
        let s_m = theta_rad / phi + v.signum() * v.abs().sqrt();
        let sigma_l = libm::tanh(x_l - self.k_reflex * s_m);
        let sigma_r = libm::tanh(x_r + self.k_reflex * s_m);
        let torque_nm = self.alpha_nm * (sigma_l - sigma_r)
            - self.beta_nm * (sigma_l + sigma_r + self.gamma) * theta_rad
            - self.delta_nms * theta_dot_rad_s;
        MuscleOutput {
            torque_nm,
            sigma_l,
            sigma_r,
        }
    }

    /// The pair's stiffness β(σ_l + σ_r + γ) at `out` (Nm/rad, ≥ 0): the torque's derivative
    /// with respect to θ but for the reflex; with δ, what an engine integrating the muscle
    /// implicitly needs.
    pub fn stiffness_nm_per_rad(&self, out: &MuscleOutput) -> f64 {
        (self.beta_nm * (out.sigma_l + out.sigma_r + self.gamma)).max(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phi_values_match_spec() {
        assert!((MuscleParams::swimmer().phi_rad() - 0.99630).abs() < 1e-5);
        assert!((MuscleParams::quadruped().phi_rad() - 0.47120).abs() < 1e-5);
    }

    #[test]
    fn full_activation_rests_near_phi() {
        // σ_l = 1, σ_r = −1 (strong opposite drive): torque vanishes near θ = Φ·(1 − reflex).
        let m = MuscleParams::swimmer();
        let t_at = |th: f64| m.torque(10.0, -10.0, th, 0.0).torque_nm;
        assert!(t_at(0.0) > 2.0 * m.alpha_nm * 0.99);
        // The zero crossing lies between 0.9Φ and 1.0Φ.
        assert!(t_at(0.9 * m.phi_rad()) > 0.0 && t_at(1.01 * m.phi_rad()) < 0.0);
        // Symmetric drive gives no torque at θ = 0 and a restoring torque off centre.
        assert_eq!(m.torque(0.3, 0.3, 0.0, 0.0).torque_nm, 0.0);
        assert!(m.torque(0.3, 0.3, 0.2, 0.0).torque_nm < 0.0);
        // Damping opposes motion.
        assert!(m.torque(0.0, 0.0, 0.0, 1.0).torque_nm < 0.0);
    }
}
