//! The Bonhoeffer–van der Pol (BVP) oscillator of one side (l or r) of a motor unit.
//!
//! The paper's constants are fixed here and never tuned. The state is kept *centred* (x', y'),
//! so that the limit cycle at z = 0.73 orbits the origin; the right-hand side is written in the
//! uncentred x = x' + [`X_BAR`], y = y' + [`Y_BAR`] (SPEC §2). Two forms exist: the quadruped's
//! (eq. 3.1–3.4, with the decay term δ(H − x)) and the swimmer's (eq. A.11–A.12, one fin sensor
//! per unit). Every function returns τ·(dx'/dt, dy'/dt); callers divide by τ.

/// BVP parameter a.
pub const A: f64 = 0.7;
/// BVP parameter b.
pub const B: f64 = 0.675;
/// BVP parameter c.
pub const C: f64 = 1.75;
/// Gain of the sensor term in the x equation (δ).
pub const DELTA: f64 = 0.013;
/// Gain of the sensor term in the y equation (ε).
pub const EPSILON: f64 = 0.022;
/// Resting value of z for both oscillators (z2); z1 = z2 − μ.
pub const Z2: f64 = 0.73;
/// Cycle average of the uncentred x at z = z2 (SPEC §2, checked: −0.2138).
pub const X_BAR: f64 = -0.2138;
/// Cycle average of the uncentred y at z = z2 (SPEC §2, checked: +0.7202).
pub const Y_BAR: f64 = 0.7202;
/// Oscillator period in units of τ used by the paper to convert cycles to seconds (T = 8.13 τ).
pub const PERIOD_PER_TAU: f64 = 8.13;

/// Which right-hand side a motor unit uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BvpForm {
    /// Eq. 3.1–3.4: τẋ = c(x − x³/3 − y + z) + δ(H − x) + Fˣ, τẏ = (x − by + a)/c + εH + Fʸ.
    Quadruped,
    /// Eq. A.11–A.12: τẋ = c(x − x³/3 − y + z) + δH + Fˣ, τẏ = (x − by + a)/c + ε(H + x) + Fʸ.
    Swimmer,
}

/// The bare BVP field τ·(ẋ, ẏ) with no sensor, decay or coupling term, in centred coordinates.
#[inline]
pub fn bare_rhs(x_c: f64, y_c: f64, z: f64) -> (f64, f64) {
    let x = x_c + X_BAR;
    let y = y_c + Y_BAR;
    (C * (x - x * x * x / 3.0 - y + z), (x - B * y + A) / C)
}

/// τ·(ẋ', ẏ') of one oscillator in the given form.
///
/// `h` is the adapted sensor value H(s), `f_x`, `f_y` the learned couplings Fˣ, Fʸ.
#[inline]
pub fn rhs(form: BvpForm, x_c: f64, y_c: f64, z: f64, h: f64, f_x: f64, f_y: f64) -> (f64, f64) {
    let (bx, by) = bare_rhs(x_c, y_c, z);
    let x = x_c + X_BAR;
    match form {
        BvpForm::Quadruped => (bx + DELTA * (h - x) + f_x, by + EPSILON * h + f_y),
        BvpForm::Swimmer => (bx + DELTA * h + f_x, by + EPSILON * (h + x) + f_y),
    }
}

/// Lower Hopf point of the bare BVP: the z at which the trace of the Jacobian at the rest state
/// vanishes on the branch x < 0 (paper: z_c = 0.38247).
pub fn hopf_z_lower() -> f64 {
    let x = -(1.0 - B / (C * C)).sqrt();
    -x + x * x * x / 3.0 + (x + A) / B
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Integrates the field with RK4 and returns the mean period (in τ) and the cycle average
    /// (uncentred) measured over whole periods after a transient.
    fn period_and_mean(field: impl Fn(f64, f64) -> (f64, f64), dt: f64) -> (f64, f64, f64) {
        let (mut x, mut y) = (1.0_f64, 0.0_f64);
        let step = |x: f64, y: f64| {
            let (k1x, k1y) = field(x, y);
            let (k2x, k2y) = field(x + 0.5 * dt * k1x, y + 0.5 * dt * k1y);
            let (k3x, k3y) = field(x + 0.5 * dt * k2x, y + 0.5 * dt * k2y);
            let (k4x, k4y) = field(x + dt * k3x, y + dt * k3y);
            (
                x + dt / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x),
                y + dt / 6.0 * (k1y + 2.0 * k2y + 2.0 * k3y + k4y),
            )
        };
        for _ in 0..(100.0 / dt) as usize {
            (x, y) = step(x, y);
        }
        let mut crossings = Vec::new();
        let (mut sx, mut sy, mut n) = (0.0, 0.0, 0usize);
        let mut t = 0.0;
        while crossings.len() < 11 {
            let (nx, ny) = step(x, y);
            if x < 0.0 && nx >= 0.0 {
                crossings.push(t + dt * (-x / (nx - x)));
            }
            if !crossings.is_empty() && crossings.len() < 11 {
                sx += x;
                sy += y;
                n += 1;
            }
            (x, y) = (nx, ny);
            t += dt;
        }
        let period = (crossings[10] - crossings[0]) / 10.0;
        (period, sx / n as f64 + X_BAR, sy / n as f64 + Y_BAR)
    }

    #[test]
    fn period_without_decay_is_8_1343_tau() {
        let (t, _, _) = period_and_mean(|x, y| bare_rhs(x, y, Z2), 0.0025);
        assert!((t / 8.1343 - 1.0).abs() < 0.005, "T/τ = {t}");
    }

    #[test]
    fn period_and_cycle_average_with_decay_term() {
        let (t, xm, ym) = period_and_mean(
            |x, y| rhs(BvpForm::Quadruped, x, y, Z2, 0.0, 0.0, 0.0),
            0.0025,
        );
        assert!((t / 8.1128 - 1.0).abs() < 0.005, "T/τ = {t}");
        assert!((xm - (-0.21387)).abs() < 2e-3, "x̄ = {xm}");
        assert!((ym - 0.72019).abs() < 2e-3, "ȳ = {ym}");
    }

    #[test]
    fn hopf_point_matches_paper() {
        assert!(
            (hopf_z_lower() - 0.38247).abs() < 1e-5,
            "{}",
            hopf_z_lower()
        );
    }

    /// Amplitude of x' after a long run from the running cycle at z2, at a new z.
    fn late_amplitude(z: f64) -> f64 {
        let dt = 0.0025;
        let (mut x, mut y) = (1.5_f64, 0.0_f64);
        let mut amp = 0.0_f64;
        for i in 0..(600.0 / dt) as usize {
            let zz = if i < (50.0 / dt) as usize { Z2 } else { z };
            let (dx, dy) = bare_rhs(x, y, zz);
            // Semi-implicit Euler is enough to tell a living cycle from a dead one.
            x += dt * dx;
            y += dt * dy;
            if i > (550.0 / dt) as usize {
                amp = amp.max(x.abs());
            }
        }
        amp
    }

    #[test]
    fn subcritical_hopf_cycle_survives_above_and_dies_below() {
        // Above the Hopf point the cycle lives; well below 0.37389 it dies into the rest state.
        assert!(late_amplitude(0.40) > 1.0);
        assert!(late_amplitude(0.36) < 0.9, "rest state x' ≈ −0.67 expected");
    }
}
