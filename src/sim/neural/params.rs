//! Every parameter of the neural controller, in one serde struct with units and the paper's
//! defaults, and its validation.
//!
//! Time constants of the slow dynamics are given in oscillator cycles, as the paper writes them
//! (T = 8.13 τ): `tau_e_cycles = 5` means τ_E = 5T. Values the paper leaves open are marked
//! [choice] here and in ARCHITECTURE.md.

use serde::{Deserialize, Serialize};

use crate::sim::error::ConfigError;

use super::bvp::{self, BvpForm};

/// How the paper's "μ was set to zero when it fell below a small threshold (≈ 0.0001), which also
/// allows some margin for the system to stay in the stable regime despite the small oscillation
/// of E/E_d near unity" is read ([choice]; both are offered, for both robots).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MuZeroRule {
    /// Only μ's *effect* is zeroed: the oscillators and η see 0 while μ < threshold, and the state
    /// μ keeps relaxing toward μ_c·G(E/E_d). Since μ_c·G(1⁻) ≈ 1.1e−4, any E < E_d lasting a few
    /// cycles lifts μ over 1e−4.
    Effect,
    /// The state itself is set to 0 after every step in which it is below the threshold. μ can
    /// then only leave 0 when one step's increment dt·μ_c·G(E/E_d)/τ_μ exceeds the threshold
    /// (E/E_d below ≈ 0.43 for the swimmer, ≈ 0.52 for the quadruped at dt = 2.5 ms): a settled
    /// gait is sticky. Note that this margin depends on dt.
    Reset,
}

/// Parameters of the neural controller (motor units, SAM, evaluation, learning).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerParams {
    /// Oscillator time constant τ (s). Swimmer 0.8, quadruped 0.4.
    pub tau_s: f64,
    /// Maximum chaoticity μ_c (dimensionless). Swimmer 0.35, quadruped 0.32; at most
    /// [`bvp::mu_c_max`] of the robot's form.
    pub mu_c: f64,
    /// Evaluation time constant τ_E in cycles (paper: 5).
    pub tau_e_cycles: f64,
    /// Desired-performance time constant τ_d in cycles (paper: 25).
    pub tau_d_cycles: f64,
    /// Feedback-bifurcation time constant τ_μ in cycles (paper: 1).
    pub tau_mu_cycles: f64,
    /// SAM time constant τ_h in cycles (paper: τ_h = τ_E = 5).
    pub tau_h_cycles: f64,
    /// Learning switch time constant τ_η in cycles. [choice] The paper gives none; 1 cycle.
    pub tau_eta_cycles: f64,
    /// μ below this counts as zero for the oscillators and η (paper: "≈0.0001, which also allows
    /// some margin for the system to stay in the stable regime (μ = 0) despite the small
    /// oscillation of E/E_d near unity"). [choice] per robot. μ relaxes toward μ_c·G(E/E_d) and
    /// μ_c·G(1⁻) is already 1.17e−4 (swimmer) and 1.07e−4 (quadruped), so at 1e−4 there is no
    /// margin: any E < E_d that lasts a few cycles ends μ = 0. The swimmer keeps 1e−4 (all its
    /// experiments were measured so). The quadruped uses 3e−4 = μ_c·G(0.936): μ stays zero
    /// while E ≥ 0.936·E_d, so the few-per-cent dips of E below E_d that its gaits show every
    /// few tens of cycles do not end a gait (measured: README, "The quadruped and Fig. 15").
    pub mu_threshold: f64,
    /// How μ is zeroed below `mu_threshold`: `effect` or `reset` ([`MuZeroRule`]). [choice]
    pub mu_zero_rule: MuZeroRule,
    /// Initial desired performance E_d(0) (m/s). [choice] Above what a robot reaches at first,
    /// so that the search starts.
    pub e_d_initial_mps: f64,
    /// Floor under E_d (m/s). [choice] Keeps E/E_d meaningful when the robot does not move
    /// (the deep-path trap: without it E_d decays to 0 in bound antiphase).
    pub e_d_floor_mps: f64,
    /// Chaotic search on (μ driven by performance); off holds μ at `mu_fixed`.
    pub search: bool,
    /// μ when the search is off.
    pub mu_fixed: f64,
    /// Sensor adaptation on; off uses the fixed gain H(s) = `fixed_sensor_gain`·s.
    pub sam: bool,
    /// Gain k of the fixed sensor map H(s) = k·s when SAM is off (paper Fig. 10: 7.4).
    pub fixed_sensor_gain: f64,
    /// Oscillator learning on.
    pub learning: bool,
    /// Initial x', y' are uniform in ±this (paper: 1).
    pub initial_state_range: f64,
    /// The body's start, drawn after the neural states from the same seeded RNG: every hinge
    /// (motor joints and passive fins) starts at its rest angle plus a uniform draw in ±this
    /// (rad), kept 0.01 rad inside its stops. [choice] 0 (the paper's start: the body at rest,
    /// only the neurons' states various); in water only. Issue 33's "various initial states".
    pub initial_joint_range_rad: f64,
    /// Every hinge's initial rate is uniform in ±this (rad/s); 0 by default, in water only.
    pub initial_joint_rate_range_rad_s: f64,
    /// Physics steps per controller update, k. [choice] The paper advances the controller one
    /// RK4 step per physics step (k = 1, the default). With k > 1 the controller takes one RK4
    /// step of k·dt every k physics steps, the sensors and the body velocity sampled at its
    /// start; in between, the muscles see the joints every physics step and the oscillator
    /// outputs interpolated linearly across the update (k = 1 is exactly the paper's scheme).
    /// Chosen per robot by a closed-loop convergence test (EXPERIMENTS.md, Stage 0Q5).
    pub update_every_steps: u32,
    /// The start ramp (cycles). [choice] The muscles receive the oscillators' outputs times a
    /// drive that rises smoothly (3u² − 2u³, u = t / this) from 0 at the start to 1 after this
    /// many cycles: until then a robot stands on its muscles' springs (β(σ_l + σ_r + γ)θ, with
    /// γ = 20 always stiff) in its start pose while the oscillators leave their random initial
    /// states, instead of being knocked over by their first swing. 0 (the paper's start, full
    /// drive from t = 0) for the paper's robots; ground robot files that run as is take
    /// `lab::FILE_START_RAMP_CYCLES`.
    pub start_ramp_cycles: f64,
}

/// The fewest controller RK4 steps per oscillator cycle that a setting may give (`tau_s`'s
/// lower limit at dt = 2.5 ms and k = 1).
pub const MIN_RK4_STEPS_PER_CYCLE: f64 = 160.0;

impl Default for ControllerParams {
    fn default() -> Self {
        Self::swimmer()
    }
}

impl ControllerParams {
    /// The swimmer's defaults (τ = 0.8 s, μ_c = 0.35).
    pub fn swimmer() -> Self {
        Self {
            tau_s: 0.8,
            mu_c: 0.35,
            tau_e_cycles: 5.0,
            tau_d_cycles: 25.0,
            tau_mu_cycles: 1.0,
            tau_h_cycles: 5.0,
            tau_eta_cycles: 1.0,
            mu_threshold: 1e-4,
            mu_zero_rule: MuZeroRule::Effect,
            e_d_initial_mps: 0.05,
            e_d_floor_mps: 0.005,
            search: true,
            mu_fixed: 0.0,
            sam: true,
            fixed_sensor_gain: 7.4,
            learning: true,
            initial_state_range: 1.0,
            initial_joint_range_rad: 0.0,
            initial_joint_rate_range_rad_s: 0.0,
            update_every_steps: 1,
            start_ramp_cycles: 0.0,
        }
    }

    /// The quadruped's defaults (τ = 0.4 s, μ_c = 0.32).
    pub fn quadruped() -> Self {
        Self {
            tau_s: 0.4,
            mu_c: 0.32,
            mu_threshold: 3e-4,
            ..Self::swimmer()
        }
    }

    /// One oscillator cycle T = 8.13 τ (s).
    pub fn cycle_s(&self) -> f64 {
        super::bvp::PERIOD_PER_TAU * self.tau_s
    }

    /// The largest `update_every_steps` that `tau_s` allows: at least
    /// [`MIN_RK4_STEPS_PER_CYCLE`] controller steps per cycle, and at most 16.
    pub fn max_update_every_steps(&self) -> u32 {
        let k = (self.cycle_s() / (MIN_RK4_STEPS_PER_CYCLE * crate::sim::DT_S)).floor();
        k.clamp(1.0, 16.0) as u32
    }

    /// The muscles' drive at time `t_s` (s) from the start: the ramp of
    /// [`Self::start_ramp_cycles`], 1 without one.
    pub fn drive_at(&self, t_s: f64) -> f64 {
        let ramp_s = self.start_ramp_cycles * self.cycle_s();
        if ramp_s <= 0.0 || t_s >= ramp_s {
            return 1.0;
        }
        let u = t_s / ramp_s;
        u * u * (3.0 - 2.0 * u)
    }

    /// The controller's own step, k·dt (s).
    pub fn update_dt_s(&self) -> f64 {
        f64::from(self.update_every_steps.max(1)) * crate::sim::DT_S
    }

    /// Checks every field against its allowed range for a robot whose motor units use `form`;
    /// the error names the field (prefixed by `prefix`, e.g. `controller.`), the value and the
    /// range. μ_c and μ_fixed are capped by the form's own cycle-death point
    /// ([`bvp::mu_c_max`]: 0.356 quadruped form, 0.403 swimmer form).
    pub fn validate(&self, prefix: &str, form: BvpForm) -> Result<(), ConfigError> {
        let mu_max = bvp::mu_c_max(form);
        let mu_range = format!(
            "0 ≤ value ≤ {mu_max} (above it the l oscillator of each pair stops: the {} form's \
             subcritical Hopf, cycle death at z = {})",
            match form {
                BvpForm::Quadruped => "quadruped",
                BvpForm::Swimmer => "swimmer",
            },
            bvp::cycle_death_z(form)
        );
        let value = serde_json::to_value(self).map_err(|e| ConfigError::Invalid {
            field: prefix.trim_end_matches('.').to_string(),
            message: e.to_string(),
        })?;
        crate::sim::limits::check(prefix, &value)?;
        for (name, v) in [("mu_c", self.mu_c), ("mu_fixed", self.mu_fixed)] {
            if v > mu_max {
                return Err(ConfigError::OutOfRange {
                    field: format!("{prefix}{name}"),
                    value: v,
                    allowed: mu_range.clone(),
                });
            }
        }
        if form == BvpForm::Quadruped {
            for (name, v) in [
                ("initial_joint_range_rad", self.initial_joint_range_rad),
                (
                    "initial_joint_rate_range_rad_s",
                    self.initial_joint_rate_range_rad_s,
                ),
            ] {
                if v != 0.0 {
                    return Err(ConfigError::Invalid {
                        field: format!("{prefix}{name}"),
                        message: "a body's various start is for robots in water: on the \
                                  ground a turned joint would start a link inside the floor"
                            .into(),
                    });
                }
            }
        }
        // As `tau_s`'s own limit at k = 1: at least 160 RK4 steps per oscillator cycle.
        if self.update_every_steps > self.max_update_every_steps() {
            return Err(ConfigError::OutOfRange {
                field: format!("{prefix}update_every_steps"),
                value: f64::from(self.update_every_steps),
                allowed: format!(
                    "≤ {} with tau_s = {} s (at least {MIN_RK4_STEPS_PER_CYCLE} controller \
                     steps of k·dt per oscillator cycle of 8.13 τ)",
                    self.max_update_every_steps(),
                    self.tau_s
                ),
            });
        }
        if self.search && self.mu_zero_rule == MuZeroRule::Reset {
            // Under `reset`, μ leaves 0 only if one step's largest increment exceeds the threshold.
            let max_step = self.max_mu_step();
            if self.mu_threshold >= max_step {
                return Err(ConfigError::OutOfRange {
                    field: format!("{prefix}mu_threshold"),
                    value: self.mu_threshold,
                    allowed: format!(
                        "< {max_step:.3e} with mu_zero_rule = \"reset\" (one step's largest μ \
                         increment dt·μ_c·G(0)/τ_μ; at or above it μ could never leave 0)"
                    ),
                });
            }
        }
        Ok(())
    }

    /// The largest change of μ in one controller step from μ = 0, k·dt·μ_c·G(0)/τ_μ: under
    /// `reset`, μ leaves 0 only when k·dt·μ_c·G(E/E_d)/τ_μ exceeds `mu_threshold`.
    pub fn max_mu_step(&self) -> f64 {
        self.update_dt_s() * self.mu_c * super::evaluation::g_sigmoid(0.0)
            / (self.tau_mu_cycles * self.cycle_s())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The start ramp rises as 3u² − 2u³ over its cycles: 0 at the start, ½ halfway, 1 from its
    /// end on, never falling; no ramp is full drive from t = 0.
    #[test]
    fn the_start_ramp_rises_smoothly_from_zero_to_full_drive() {
        let mut p = ControllerParams::quadruped();
        assert_eq!(p.drive_at(0.0), 1.0);
        p.start_ramp_cycles = 2.0;
        let ramp_s = 2.0 * p.cycle_s();
        assert_eq!(p.drive_at(0.0), 0.0);
        assert!((p.drive_at(0.5 * ramp_s) - 0.5).abs() < 1e-12);
        assert!((p.drive_at(0.25 * ramp_s) - 0.15625).abs() < 1e-12);
        assert_eq!(p.drive_at(ramp_s), 1.0);
        assert_eq!(p.drive_at(10.0 * ramp_s), 1.0);
        let mut last = 0.0;
        for i in 0..=100 {
            let d = p.drive_at(i as f64 * ramp_s / 100.0);
            assert!(d >= last && d <= 1.0, "drive {d} after {last}");
            last = d;
        }
    }
}
