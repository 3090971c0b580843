//! Sensor adaptation module (SAM, eq. 3.5–3.7): a homeostatic rescaling of one raw sensor.
//!
//! H = (s − s̄)·e^A + (s̄ + B), with τ_h dA/dt = rms(n − n̄) − rms(H − H̄) and
//! τ_h dB/dt = n̄ − H̄, where n is the antagonistic oscillator output. Running averages use
//! τ_h dū/dt = −ū + u; rms(u − ū) is the square root of the running average of (u − ū)².
//! The state of one sensor is seven numbers, laid out as [`SamState`] describes.

/// Number of state variables per sensor.
pub const SAM_STATE_LEN: usize = 7;

/// Indices of one sensor's SAM variables in its slice of the controller state.
#[derive(Debug, Clone, Copy)]
pub struct SamState;

impl SamState {
    /// Log gain A.
    pub const A: usize = 0;
    /// Offset B.
    pub const B: usize = 1;
    /// Running average of the raw sensor, s̄.
    pub const S_BAR: usize = 2;
    /// Running average of the reference signal, n̄.
    pub const N_BAR: usize = 3;
    /// Running average of the adapted output, H̄.
    pub const H_BAR: usize = 4;
    /// Running mean square of n − n̄.
    pub const N_MS: usize = 5;
    /// Running mean square of H − H̄.
    pub const H_MS: usize = 6;
}

/// The adapted sensor value H(s) for the SAM variables `sam` (a slice of length 7).
#[inline]
pub fn adapted(sam: &[f64], s: f64) -> f64 {
    let s_bar = sam[SamState::S_BAR];
    (s - s_bar) * libm::exp(sam[SamState::A]) + s_bar + sam[SamState::B]
}

/// Writes τ_h·d/dt of the SAM variables into `out`, given raw sensor `s`, reference `n` and the
/// current adapted value `h` (= [`adapted`]).
#[inline]
pub fn rhs(sam: &[f64], s: f64, n: f64, h: f64, out: &mut [f64]) {
    let n_dev = n - sam[SamState::N_BAR];
    let h_dev = h - sam[SamState::H_BAR];
    out[SamState::A] = sam[SamState::N_MS].max(0.0).sqrt() - sam[SamState::H_MS].max(0.0).sqrt();
    out[SamState::B] = sam[SamState::N_BAR] - sam[SamState::H_BAR];
    out[SamState::S_BAR] = s - sam[SamState::S_BAR];
    out[SamState::N_BAR] = n_dev;
    out[SamState::H_BAR] = h_dev;
    out[SamState::N_MS] = n_dev * n_dev - sam[SamState::N_MS];
    out[SamState::H_MS] = h_dev * h_dev - sam[SamState::H_MS];
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Drives one SAM with s = 0.1·sin(ωt) + 0.3 and n = 1.2·sin(ωt + 1) and checks that the
    /// output's rms and mean move to the reference's.
    #[test]
    fn sam_drives_rms_of_h_toward_rms_of_n() {
        let tau_h = 5.0;
        let dt = 0.01;
        let omega = 2.0;
        let mut sam = [0.0; SAM_STATE_LEN];
        let mut d = [0.0; SAM_STATE_LEN];
        let (mut h_sq, mut h_sum, mut count) = (0.0, 0.0, 0);
        let steps = (400.0 / dt) as usize;
        for i in 0..steps {
            let t = i as f64 * dt;
            let s = 0.1 * (omega * t).sin() + 0.3;
            let n = 1.2 * (omega * t + 1.0).sin();
            let h = adapted(&sam, s);
            rhs(&sam, s, n, h, &mut d);
            for (v, dv) in sam.iter_mut().zip(d.iter()) {
                *v += dt / tau_h * dv;
            }
            if t > 350.0 {
                h_sq += h * h;
                h_sum += h;
                count += 1;
            }
        }
        let mean = h_sum / count as f64;
        let rms = (h_sq / count as f64 - mean * mean).sqrt();
        let target = 1.2 / 2f64.sqrt();
        assert!(
            (rms / target - 1.0).abs() < 0.05,
            "rms(H) = {rms}, rms(n) = {target}"
        );
        assert!(mean.abs() < 0.05, "mean(H) = {mean}");
        // The gain went up from 1 to about 12 (1.2 / 0.1).
        assert!((sam[SamState::A].exp() / 12.0 - 1.0).abs() < 0.1);
    }
}
