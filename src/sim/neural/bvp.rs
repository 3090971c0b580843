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

/// Lower Hopf point of a form (H = F = 0): the z at which the trace of the Jacobian at the rest
/// state vanishes on the branch x < 0. The swimmer's +εx term in ẏ moves it from 0.3812 (the
/// quadruped's form, with its −δx decay) to 0.3321; the bare field's is [`hopf_z_lower`].
pub fn hopf_z(form: BvpForm) -> f64 {
    match form {
        BvpForm::Quadruped => {
            // trace c(1 − x²) − δ − b/c = 0; rest state on ẏ = 0: y = (x + a)/b; ẋ = 0 gives z.
            let x = -(1.0 - (DELTA + B / C) / C).sqrt();
            (x + A) / B - x + x * x * x / 3.0 + DELTA * x / C
        }
        BvpForm::Swimmer => {
            // trace c(1 − x²) − b/c = 0; ẏ = 0: y = (x(1 + cε) + a)/b.
            let x = -(1.0 - B / (C * C)).sqrt();
            (x * (1.0 + C * EPSILON) + A) / B - x + x * x * x / 3.0
        }
    }
}

/// Where a running cycle of a form dies (H = F = 0) as z is lowered slowly from z2, found by
/// integration (tested below): the Hopf is subcritical, so between this z and [`hopf_z`] the
/// rest state and the cycle coexist (an abrupt drop of z can land in the rest state's basin).
pub fn cycle_death_z(form: BvpForm) -> f64 {
    match form {
        BvpForm::Quadruped => 0.37315,
        BvpForm::Swimmer => 0.32578,
    }
}

/// Largest μ_c for a form at which the l oscillator (z1 = z2 − μ_c) keeps oscillating: 0.356
/// for the quadruped's form, 0.403 for the swimmer's (z2 minus the cycle-death point, less a
/// margin of 5e−4 against the slow decay near the saddle-node of cycles, rounded down).
pub fn mu_c_max(form: BvpForm) -> f64 {
    ((Z2 - cycle_death_z(form) - 5e-4) * 1000.0).floor() / 1000.0
}

/// The μ at which the rest state of the l oscillator turns unstable (z1 = the form's Hopf
/// point): the form's criticality, 0.349 (quadruped form) and 0.398 (swimmer form).
pub fn mu_hopf(form: BvpForm) -> f64 {
    Z2 - hopf_z(form)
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

    /// Peak-to-peak x' late in a run that starts on the cycle at z2, ramps z slowly to `z` and
    /// holds it (RK4).
    fn form_amplitude(form: BvpForm, z: f64) -> f64 {
        let dt = 0.01;
        let field = |x: f64, y: f64, z: f64| rhs(form, x, y, z, 0.0, 0.0, 0.0);
        let (mut x, mut y) = (2.0_f64, 0.0_f64);
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        let n = (1000.0 / dt) as usize;
        for i in 0..n {
            // z moves from z2 to its target slowly (as μ does, over many cycles): an abrupt switch
            // would drop the state into the rest state's basin inside the bistable band.
            let t = i as f64 * dt;
            let zz = Z2 + (z - Z2) * ((t - 50.0) / 400.0).clamp(0.0, 1.0);
            let (k1x, k1y) = field(x, y, zz);
            let (k2x, k2y) = field(x + 0.5 * dt * k1x, y + 0.5 * dt * k1y, zz);
            let (k3x, k3y) = field(x + 0.5 * dt * k2x, y + 0.5 * dt * k2y, zz);
            let (k4x, k4y) = field(x + dt * k3x, y + dt * k3y, zz);
            x += dt / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
            y += dt / 6.0 * (k1y + 2.0 * k2y + 2.0 * k3y + k4y);
            if i > n - (60.0 / dt) as usize {
                lo = lo.min(x);
                hi = hi.max(x);
            }
        }
        hi - lo
    }

    /// Largest eigenvalue real part at the rest state of a form (numerical Jacobian).
    fn rest_trace(form: BvpForm, z: f64) -> f64 {
        // Rest state by Newton on the two nullclines, from the left branch.
        let (mut x, mut y) = (-1.2_f64, 0.0_f64);
        let f = |x: f64, y: f64| rhs(form, x - X_BAR, y - Y_BAR, z, 0.0, 0.0, 0.0);
        let e = 1e-7;
        let jac = |x: f64, y: f64| {
            let (fx, fy) = f(x, y);
            let (ax, ay) = f(x + e, y);
            let (bx, by) = f(x, y + e);
            ((ax - fx) / e, (bx - fx) / e, (ay - fy) / e, (by - fy) / e)
        };
        for _ in 0..100 {
            let (fx, fy) = f(x, y);
            let (a, b, c, d) = jac(x, y);
            let det = a * d - b * c;
            x -= (d * fx - b * fy) / det;
            y -= (-c * fx + a * fy) / det;
        }
        let (a, _, _, d) = jac(x, y);
        a + d
    }

    #[test]
    fn each_form_has_its_own_hopf_and_cycle_death_point() {
        for (form, hopf, death) in [
            (BvpForm::Quadruped, 0.38124, 0.37315),
            (BvpForm::Swimmer, 0.33211, 0.32578),
        ] {
            // The analytic Hopf point is where the rest state's trace changes sign.
            let zh = hopf_z(form);
            assert!((zh - hopf).abs() < 1e-4, "{form:?}: Hopf {zh}");
            assert!(rest_trace(form, zh - 0.002) < 0.0 && rest_trace(form, zh + 0.002) > 0.0);
            // A running cycle survives just above the death point and dies just below it.
            let zd = cycle_death_z(form);
            assert!((zd - death).abs() < 1e-4);
            // (Near the saddle-node of cycles the decay is slow, so the check stands 0.003 off.)
            let (above, below) = (
                form_amplitude(form, zd + 0.003),
                form_amplitude(form, zd - 0.003),
            );
            assert!(above > 1.5, "{form:?} dies above {zd}: {above}");
            assert!(below < 0.1, "{form:?} lives below {zd}: {below}");
            // Subcritical: between death and Hopf the cycle lives though the rest is stable.
            assert!(zd < zh);
            // μ_c's cap keeps the l oscillator on its cycle.
            let at_cap = form_amplitude(form, Z2 - mu_c_max(form));
            assert!(at_cap > 1.5, "{form:?} at the cap: {at_cap}");
        }
        assert!((mu_c_max(BvpForm::Quadruped) - 0.356).abs() < 1e-12);
        assert!((mu_c_max(BvpForm::Swimmer) - 0.403).abs() < 1e-12);
        assert!((mu_hopf(BvpForm::Swimmer) - 0.3979).abs() < 1e-3);
    }
}
