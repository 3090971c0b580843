//! The validation table: the allowed range, unit and reason of every numeric parameter of a
//! scenario, in one place. [`check`] walks every numeric field of a scenario (through its serde
//! form, so a field added to a parameter struct without a row here is refused, and a test fails);
//! [`markdown_table`] renders the README's parameter reference from the same rows. Ranges that
//! depend on other fields (μ_c's cap by the oscillator form, the torso's length against its radius,
//! damage targets, events before the run's end, the run's total steps) are checked beside it, by
//! `ControllerParams::validate` and the scenario's `validate`.

use crate::sim::error::ConfigError;

/// One end of a range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum End {
    /// The value itself is allowed.
    In(f64),
    /// Only values strictly beyond it are allowed.
    Ex(f64),
}

/// The allowed range of one numeric key.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limit {
    /// Dotted key, as in a scenario file (`swimmer.muscle.alpha_nm`).
    pub key: &'static str,
    /// Lower end.
    pub lo: End,
    /// Upper end.
    pub hi: End,
    /// Unit, or "" for a pure number / count.
    pub unit: &'static str,
    /// Why this range.
    pub why: &'static str,
}

impl Limit {
    /// Whether `v` is finite and inside the range.
    pub fn contains(&self, v: f64) -> bool {
        let lo = match self.lo {
            End::In(a) => v >= a,
            End::Ex(a) => v > a,
        };
        let hi = match self.hi {
            End::In(b) => v <= b,
            End::Ex(b) => v < b,
        };
        v.is_finite() && lo && hi
    }

    /// The range in words, e.g. `0 < value ≤ 100 Nm`.
    pub fn allowed(&self) -> String {
        let (lo, lo_op) = match self.lo {
            End::In(a) => (a, "≤"),
            End::Ex(a) => (a, "<"),
        };
        let (hi, hi_op) = match self.hi {
            End::In(b) => (b, "≤"),
            End::Ex(b) => (b, "<"),
        };
        let unit = if self.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", self.unit)
        };
        format!("{} {lo_op} value {hi_op} {}{unit}", number(lo), number(hi))
    }
}

/// A number as a person writes it: 0.001, 1e4, 64.
fn number(v: f64) -> String {
    if v == u64::MAX as f64 {
        "2⁶⁴ − 1".to_string()
    } else if v != 0.0 && (v.abs() >= 1e5 || v.abs() < 1e-3) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

const fn row(key: &'static str, lo: End, hi: End, unit: &'static str, why: &'static str) -> Limit {
    Limit {
        key,
        lo,
        hi,
        unit,
        why,
    }
}

use End::{Ex, In};

const LENGTH_WHY: &str = "a body from 1 mm to 10 m; outside, the fixed dt and the muscles' gains \
                          no longer fit the body";
const MASS_WHY: &str = "1 g to 1 t; lighter links are driven past any stable step by the muscles";
const SOLVER_WHY: &str =
    "at least one pass; above 64 a step costs more than the convergence study \
                          found useful";
const TAU_CYCLES_WHY: &str =
    "a time constant in oscillator cycles; above 10⁴ cycles it never acts \
                              within a run";
const MUSCLE_WHY: &str = "0 to 100× the paper's larger (quadruped) value: beyond, a limb cannot \
                          move or the explicit muscle step is unstable at dt = 2.5 ms";

/// Every numeric key of a scenario and its range. [`check`] refuses a numeric field with no row.
pub const LIMITS: &[Limit] = &[
    row("seed", In(0.0), In(u64::MAX as f64), "", "any u64"),
    row(
        "cycles",
        Ex(0.0),
        In(1e6),
        "cycles",
        "a run of at least one step (checked with τ) and at most 10⁹ steps",
    ),
    // Controller.
    row(
        "controller.tau_s",
        In(0.05),
        In(100.0),
        "s",
        "≥ 160 RK4 steps per oscillator cycle at dt = 2.5 ms; a cycle of at most 13.6 min",
    ),
    row(
        "controller.mu_c",
        In(0.0),
        In(0.403),
        "",
        "up to the form's cycle-death point (swimmer 0.403, quadruped 0.356: checked per form)",
    ),
    row("controller.tau_e_cycles", In(0.01), In(1e4), "cycles", TAU_CYCLES_WHY),
    row("controller.tau_d_cycles", In(0.01), In(1e4), "cycles", TAU_CYCLES_WHY),
    row("controller.tau_mu_cycles", In(0.01), In(1e4), "cycles", TAU_CYCLES_WHY),
    row("controller.tau_h_cycles", In(0.01), In(1e4), "cycles", TAU_CYCLES_WHY),
    row("controller.tau_eta_cycles", In(0.01), In(1e4), "cycles", TAU_CYCLES_WHY),
    row(
        "controller.mu_threshold",
        Ex(0.0),
        In(0.01),
        "",
        "a small positive threshold (paper ≈ 1e-4); under `reset` also below one step's largest μ increment",
    ),
    row(
        "controller.e_d_initial_mps",
        In(0.0),
        In(100.0),
        "m/s",
        "a desired speed a robot could have",
    ),
    row(
        "controller.e_d_floor_mps",
        Ex(0.0),
        In(100.0),
        "m/s",
        "positive, so that E/E_d stays defined when the robot stands still",
    ),
    row(
        "controller.mu_fixed",
        In(0.0),
        In(0.403),
        "",
        "as μ_c: up to the form's cycle-death point (checked per form)",
    ),
    row(
        "controller.fixed_sensor_gain",
        In(0.0),
        In(1e3),
        "",
        "H(s) = k·s with SAM off; the paper's 7.4 and SAM's e^A stay far below 1000",
    ),
    row(
        "controller.initial_state_range",
        In(0.0),
        In(3.0),
        "",
        "initial x', y' inside the BVP limit cycle's reach (paper: 1)",
    ),
    row(
        "controller.initial_joint_range_rad",
        In(0.0),
        In(3.1),
        "rad",
        "a hinge's start within a half turn of rest (and inside its stops)",
    ),
    row(
        "controller.initial_joint_rate_range_rad_s",
        In(0.0),
        In(100.0),
        "rad/s",
        "a start no faster than a hinge turns under its muscles",
    ),
    row(
        "controller.update_every_steps",
        In(1.0),
        In(16.0),
        "steps",
        "physics steps per controller RK4 step; at most 16 (40 ms), and at least 160 controller steps per oscillator cycle (checked with tau_s)",
    ),
    row(
        "controller.start_ramp_cycles",
        In(0.0),
        In(100.0),
        "cycles",
        "the muscles' drive rises from 0 to 1 over this many cycles from the start; 100 cycles is longer than any start needs",
    ),
    // Swimmer.
    row("swimmer.torso_size_m", In(1e-3), In(10.0), "m", LENGTH_WHY),
    row("swimmer.torso_mass_kg", In(1e-3), In(1e3), "kg", MASS_WHY),
    row("swimmer.arm_length_m", In(1e-3), In(10.0), "m", LENGTH_WHY),
    row("swimmer.arm_width_m", In(1e-3), In(10.0), "m", LENGTH_WHY),
    row("swimmer.arm_mass_kg", In(1e-3), In(1e3), "kg", MASS_WHY),
    row("swimmer.fin_length_m", In(1e-3), In(10.0), "m", LENGTH_WHY),
    row("swimmer.fin_depth_m", In(1e-3), In(10.0), "m", LENGTH_WHY),
    row("swimmer.fin_thickness_m", In(1e-3), In(10.0), "m", LENGTH_WHY),
    row("swimmer.fin_mass_kg", In(1e-3), In(1e3), "kg", MASS_WHY),
    row(
        "swimmer.joint_limit_rad",
        Ex(0.0),
        Ex(3.1),
        "rad",
        "a hinge range inside ±π (paper: 0.25π)",
    ),
    row(
        "swimmer.fin_stiffness_nm_per_rad",
        In(0.0),
        Ex(1e4),
        "Nm/rad",
        "a passive fin spring (paper 0.1); implicit in the step, so any size is stable",
    ),
    row(
        "swimmer.fin_cubic_nm_per_rad3",
        In(0.0),
        Ex(1e4),
        "Nm/rad³",
        "the fin spring's stiffening part",
    ),
    row(
        "swimmer.fin_damping_nms",
        In(0.0),
        Ex(1e4),
        "Nms/rad",
        "the fin hinge's damper (paper 0.045)",
    ),
    row("swimmer.muscle.alpha_nm", Ex(0.0), In(800.0), "Nm", MUSCLE_WHY),
    row("swimmer.muscle.beta_nm", Ex(0.0), In(170.0), "Nm/rad", MUSCLE_WHY),
    row("swimmer.muscle.gamma", Ex(0.0), In(2000.0), "", MUSCLE_WHY),
    row("swimmer.muscle.delta_nms", In(0.0), In(120.0), "Nms/rad", MUSCLE_WHY),
    row(
        "swimmer.muscle.k_reflex",
        In(0.0),
        In(10.0),
        "",
        "stretch-reflex gain (paper 0.1); above 10 the reflex outweighs the oscillator",
    ),
    row(
        "swimmer.hydro.density_kg_m3",
        In(1.0),
        In(1e4),
        "kg/m³",
        "from a gas to a heavy liquid (water 1000)",
    ),
    row(
        "swimmer.hydro.drag_coefficient",
        In(0.0),
        In(10.0),
        "",
        "a face's pressure-drag coefficient (flat plate 1.0–1.3)",
    ),
    row(
        "swimmer.hydro.samples_per_face",
        In(1.0),
        In(32.0),
        "",
        "strips per face; 4 are within 1 % of 32",
    ),
    // Quadruped.
    row("quadruped.torso_radius_m", In(1e-3), In(10.0), "m", LENGTH_WHY),
    row(
        "quadruped.torso_length_m",
        In(1e-3),
        In(10.0),
        "m",
        "as any length, and at least twice the torso radius (a capsule)",
    ),
    row("quadruped.torso_mass_kg", In(1e-3), In(1e3), "kg", MASS_WHY),
    row("quadruped.segment_radius_m", In(1e-3), In(10.0), "m", LENGTH_WHY),
    row("quadruped.segment_length_m", In(1e-3), In(10.0), "m", LENGTH_WHY),
    row("quadruped.segment_mass_kg", In(1e-3), In(1e3), "kg", MASS_WHY),
    row(
        "quadruped.hip_x_m",
        In(0.0),
        In(5.0),
        "m",
        "hips on the torso: at most half its length",
    ),
    row(
        "quadruped.lower_leg_splay_rad",
        In(0.0),
        Ex(1.4),
        "rad",
        "an outward tilt that still stands the robot on its feet",
    ),
    row(
        "quadruped.hip_limit_rad",
        Ex(0.0),
        Ex(3.1),
        "rad",
        "a hinge range inside ±π (paper: 0.15π)",
    ),
    row(
        "quadruped.knee_limit_rad",
        Ex(0.0),
        Ex(3.1),
        "rad",
        "a hinge range inside ±π (paper: 0.1π)",
    ),
    row(
        "quadruped.friction",
        In(0.0),
        Ex(100.0),
        "",
        "a Coulomb coefficient (paper 1.0)",
    ),
    row(
        "quadruped.gravity_m_s2",
        In(0.0),
        Ex(1000.0),
        "m/s²",
        "from none to 100 g (Earth 9.81)",
    ),
    row("quadruped.solver_iterations", In(1.0), In(64.0), "", SOLVER_WHY),
    row("quadruped.muscle.alpha_nm", Ex(0.0), In(800.0), "Nm", MUSCLE_WHY),
    row("quadruped.muscle.beta_nm", Ex(0.0), In(170.0), "Nm/rad", MUSCLE_WHY),
    row("quadruped.muscle.gamma", Ex(0.0), In(2000.0), "", MUSCLE_WHY),
    row("quadruped.muscle.delta_nms", In(0.0), In(120.0), "Nms/rad", MUSCLE_WHY),
    row(
        "quadruped.muscle.k_reflex",
        In(0.0),
        In(10.0),
        "",
        "stretch-reflex gain (paper 0.1); above 10 the reflex outweighs the oscillator",
    ),
    row(
        "engine.physics_substeps",
        In(1.0),
        In(64.0),
        "",
        "sub-steps of the one engine per 2.5 ms step",
    ),
    row(
        "engine.contact_iterations",
        In(1.0),
        In(1000.0),
        "",
        "the one engine's Gauss–Seidel sweeps at most per sub-step (it stops once converged)",
    ),
    row(
        "engine.contact_tolerance_m_s",
        Ex(0.0),
        In(1.0),
        "m/s",
        "the one engine's sweep stops once no row's velocity changes by more",
    ),
    row(
        "engine.rapier_iterations",
        In(1.0),
        In(64.0),
        "",
        "rapier's solver iterations per rapier step, fluid robots on engine.kind = \"rapier\"",
    ),
];

/// The row of `key`, if it has one.
pub fn limit(key: &str) -> Option<&'static Limit> {
    LIMITS.iter().find(|l| l.key == key)
}

/// Every numeric field of `value` (a scenario in its serde form) as (dotted key, value), in field
/// order (a null, which is how NaN and ±inf serialise, as NaN). Arrays (the events) are left to
/// their own checks.
pub fn numeric_fields(value: &serde_json::Value) -> Vec<(String, f64)> {
    fn walk(prefix: &str, v: &serde_json::Value, out: &mut Vec<(String, f64)>) {
        match v {
            serde_json::Value::Object(map) => {
                for (k, child) in map {
                    let key = if prefix.is_empty() {
                        k.clone()
                    } else {
                        format!("{prefix}.{k}")
                    };
                    walk(&key, child, out);
                }
            }
            serde_json::Value::Number(n) => {
                out.push((prefix.to_string(), n.as_f64().unwrap_or(f64::NAN)));
            }
            // serde_json writes NaN and ±inf as null: a numeric field that is not a number.
            serde_json::Value::Null => out.push((prefix.to_string(), f64::NAN)),
            _ => {}
        }
    }
    let mut out = Vec::new();
    walk("", value, &mut out);
    out
}

/// Checks every numeric field of `value` against its row: the first field outside its range, or
/// with no row at all, is the error. `prefix` is the key of `value` itself (`""` for a whole
/// scenario, `"controller."` for its controller section).
pub fn check(prefix: &str, value: &serde_json::Value) -> Result<(), ConfigError> {
    for (key, v) in numeric_fields(value) {
        let key = format!("{prefix}{key}");
        let Some(l) = limit(&key) else {
            return Err(ConfigError::Invalid {
                field: key,
                message: "has no range in the validation table (src/sim/limits.rs)".into(),
            });
        };
        if v.is_nan() {
            // serde_json holds NaN and ±inf alike as null: which one was given is lost here.
            return Err(ConfigError::Invalid {
                field: key,
                message: format!(
                    "is not a finite number (inf or NaN): allowed {} ({})",
                    l.allowed(),
                    l.why
                ),
            });
        }
        if !l.contains(v) {
            return Err(ConfigError::OutOfRange {
                field: key,
                value: v,
                allowed: format!("{} ({})", l.allowed(), l.why),
            });
        }
    }
    Ok(())
}

/// The README's parameter reference: one row per key with its range, unit, reason and the two
/// robots' defaults (`swimmer`, `quadruped`: the serde forms of their default scenarios).
pub fn markdown_table(swimmer: &serde_json::Value, quadruped: &serde_json::Value) -> String {
    let defaults = |v: &serde_json::Value| -> Vec<(String, f64)> { numeric_fields(v) };
    let (s, q) = (defaults(swimmer), defaults(quadruped));
    let find = |list: &[(String, f64)], key: &str| {
        list.iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| number(*v))
            .unwrap_or_default()
    };
    let mut out = String::from(
        "| key | allowed | default (swimmer / quadruped) | why |\n|---|---|---|---|\n",
    );
    for l in LIMITS {
        let (ds, dq) = (find(&s, l.key), find(&q, l.key));
        let default = if l.key == "seed" || l.key == "cycles" || ds == dq {
            ds
        } else {
            format!("{ds} / {dq}")
        };
        out.push_str(&format!(
            "| `{}` | {} | {default} | {} |\n",
            l.key,
            l.allowed(),
            l.why
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ends_are_open_or_closed_as_written() {
        let l = row("k", Ex(0.0), In(1.0), "m", "");
        assert!(!l.contains(0.0) && l.contains(1e-300) && l.contains(1.0));
        assert!(!l.contains(1.0000001) && !l.contains(f64::NAN) && !l.contains(f64::INFINITY));
        assert_eq!(l.allowed(), "0 < value ≤ 1 m");
    }

    #[test]
    fn keys_are_unique_and_ranges_not_empty() {
        for (i, a) in LIMITS.iter().enumerate() {
            assert!(
                LIMITS[i + 1..].iter().all(|b| b.key != a.key),
                "duplicate row {}",
                a.key
            );
            let (End::In(lo) | End::Ex(lo), End::In(hi) | End::Ex(hi)) = (a.lo, a.hi);
            assert!(lo < hi, "{}: empty range", a.key);
            assert!(!a.why.is_empty(), "{}: no reason", a.key);
        }
    }
}
