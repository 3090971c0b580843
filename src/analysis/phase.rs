//! Instantaneous phase from the analytic signal (Hilbert transform via rustfft), as the paper's
//! Figs. 4, 7 and 13 use it, and phase differences between limbs.
//!
//! The analytic signal of a real signal u is obtained by an FFT, zeroing the negative
//! frequencies, doubling the positive ones and transforming back; its argument is the phase.
//! The mean is removed first. Near the ends of a window the phase is less accurate (the FFT treats
//! the window as periodic): callers that slide a window should trust its middle most.

use rustfft::num_complex::Complex64;
use rustfft::FftPlanner;

/// Instantaneous phase (rad, in (−π, π]) of every sample of `signal`.
pub fn instantaneous_phase(signal: &[f64]) -> Vec<f64> {
    let n = signal.len();
    if n < 4 {
        return vec![0.0; n];
    }
    let mean = signal.iter().sum::<f64>() / n as f64;
    let mut buf: Vec<Complex64> = signal
        .iter()
        .map(|&x| Complex64::new(x - mean, 0.0))
        .collect();
    let mut planner = FftPlanner::<f64>::new();
    planner.plan_fft_forward(n).process(&mut buf);
    // H: 1 at DC (and Nyquist for even n), 2 for positive, 0 for negative frequencies.
    let half = n / 2;
    for (k, c) in buf.iter_mut().enumerate() {
        let h = if k == 0 || (n % 2 == 0 && k == half) {
            1.0
        } else if k < n.div_ceil(2) {
            2.0
        } else {
            0.0
        };
        *c *= h;
    }
    planner.plan_fft_inverse(n).process(&mut buf);
    buf.iter().map(|c| c.im.atan2(c.re)).collect()
}

/// Phase of `b` relative to `a` at each sample, wrapped to [0, 2π).
pub fn phase_difference(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter()
        .zip(b.iter())
        .map(|(pa, pb)| (pa - pb).rem_euclid(std::f64::consts::TAU))
        .collect()
}

/// Phase differences of limbs 2, 3, 4 against limb 1 (units of π, 0…2) per window of
/// `samples_per_window` samples (e.g. one oscillator cycle): the instantaneous phase of each
/// limb's angle over the whole record, their difference per sample, and the circular mean within
/// each window (so that 0 and 2π average correctly).
pub fn phase_diffs_pi_per_window(
    theta_rad: &[[f64; 4]],
    samples_per_window: usize,
) -> Vec<[f64; 3]> {
    let m = samples_per_window.max(1);
    let phases: Vec<Vec<f64>> = (0..4)
        .map(|k| {
            let s: Vec<f64> = theta_rad.iter().map(|t| t[k]).collect();
            instantaneous_phase(&s)
        })
        .collect();
    let diffs: Vec<Vec<f64>> = (1..4)
        .map(|k| phase_difference(&phases[0], &phases[k]))
        .collect();
    (0..theta_rad.len() / m)
        .map(|c| {
            std::array::from_fn(|j| {
                let w = &diffs[j][c * m..(c + 1) * m];
                let (sx, sy) = w
                    .iter()
                    .fold((0.0, 0.0), |(x, y), d| (x + d.cos(), y + d.sin()));
                sy.atan2(sx).rem_euclid(std::f64::consts::TAU) / std::f64::consts::PI
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{PI, TAU};

    #[test]
    fn phase_of_a_sine_advances_linearly_and_lags_are_recovered() {
        let n = 2000;
        let f = 7.0 / n as f64; // 7 cycles in the window
        let a: Vec<f64> = (0..n).map(|i| (TAU * f * i as f64).sin() + 0.3).collect();
        let b: Vec<f64> = (0..n)
            .map(|i| (TAU * f * i as f64 - 0.5 * PI).sin())
            .collect();
        let pa = instantaneous_phase(&a);
        // sin has phase −π/2 at its zero upward crossing (analytic signal of sin is −i e^{iωt}).
        for (i, p) in pa.iter().enumerate().take(1500).skip(500) {
            let expect = (TAU * f * i as f64 - 0.5 * PI + PI).rem_euclid(TAU) - PI;
            let err = (p - expect + PI).rem_euclid(TAU) - PI;
            assert!(err.abs() < 0.02, "sample {i}: {p} vs {expect}");
        }
        let d = phase_difference(&pa, &instantaneous_phase(&b));
        for v in &d[500..1500] {
            assert!((v - 0.5 * PI).abs() < 0.02, "{v}");
        }
    }

    #[test]
    fn antiphase_and_in_phase_limbs() {
        let n = 1024;
        let s = |shift: f64| -> Vec<f64> {
            (0..n)
                .map(|i| (TAU * 9.0 * i as f64 / n as f64 + shift).cos())
                .collect()
        };
        let (p0, p1, p2) = (
            instantaneous_phase(&s(0.0)),
            instantaneous_phase(&s(PI)),
            instantaneous_phase(&s(0.0)),
        );
        let d01 = phase_difference(&p0, &p1);
        let d02 = phase_difference(&p0, &p2);
        assert!((d01[n / 2] - PI).abs() < 1e-6);
        assert!(d02[n / 2].abs() < 1e-6 || (d02[n / 2] - TAU).abs() < 1e-6);
    }
}
