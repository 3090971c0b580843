//! The swimmer's behaviour classes of the paper's Table 1 — ST, STC, R, PL, VB, BA — or
//! "unsettled", decided from measured features of the last cycles by written rules (the paper
//! names the classes but gives no operational test; these rules are ours, see EXPERIMENTS.md):
//!
//! 1. **unsettled** — μ was not 0 throughout the window.
//! 2. **VB** (vibration) — every limb's amplitude is below [`Thresholds::vibration_rad`]: the
//!    arms tremble instead of stroking.
//! 3. **PL** (peg-leg) — one limb's amplitude is below [`Thresholds::peg_fraction`] of the median
//!    of the others: one arm is held still while the others stroke.
//! 4. **R** (rotation) — the heading turns by at least [`Thresholds::rotate_deg`] per cycle on a
//!    turning radius (path per cycle ÷ turn per cycle) below [`Thresholds::rotate_radius_bl`]
//!    body lengths: it spins on the spot (its centre of mass may wobble on a small circle).
//! 5. **BA** (bound antiphase) — the phases are the bound-antiphase pattern (1–3 ≈ 0,
//!    1–2 ≈ 1–4 ≈ π within [`Thresholds::phase_tol_pi`]) and the path per cycle is below
//!    [`Thresholds::ba_drift_bl`] body lengths: the strokes cancel, up to a slow drift.
//! 6. A body that strokes, does not travel and is neither R nor BA is also **VB**: it oscillates
//!    in place.
//! 7. **STC** (circling) — it travels and turns by at least [`Thresholds::circle_deg`] per cycle.
//! 8. **ST** (straight) — it travels and turns less.

use serde::{Deserialize, Serialize};

/// A behaviour class.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Behaviour {
    /// Straight swimming.
    St,
    /// Swimming in a circle.
    Stc,
    /// Rotating in place.
    R,
    /// One arm held still ("peg-leg").
    Pl,
    /// Vibrating in place.
    Vb,
    /// Bound antiphase: strokes that cancel.
    Ba,
    /// μ not settled at 0.
    Unsettled,
}

impl Behaviour {
    /// All classes, in the paper's order, then "unsettled".
    pub const ALL: [Behaviour; 7] = [
        Behaviour::St,
        Behaviour::Stc,
        Behaviour::R,
        Behaviour::Pl,
        Behaviour::Vb,
        Behaviour::Ba,
        Behaviour::Unsettled,
    ];

    /// The paper's abbreviation.
    pub fn label(self) -> &'static str {
        match self {
            Behaviour::St => "ST",
            Behaviour::Stc => "STC",
            Behaviour::R => "R",
            Behaviour::Pl => "PL",
            Behaviour::Vb => "VB",
            Behaviour::Ba => "BA",
            Behaviour::Unsettled => "unsettled",
        }
    }
}

/// What the classifier looks at, measured over the last cycles of a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Features {
    /// μ stayed 0 over the whole window.
    pub settled: bool,
    /// Mean COM path per whole cycle (body lengths; sway within a cycle cancels).
    pub path_bl_per_cycle: f64,
    /// Straight-line COM displacement per cycle over the window (body lengths).
    pub net_bl_per_cycle: f64,
    /// Mean heading change per cycle (degrees, signed).
    pub turn_deg_per_cycle: f64,
    /// Half peak-to-peak joint angle of each limb, averaged over the window's cycles (rad).
    pub amplitude_rad: [f64; 4],
    /// Phase of limbs 2, 3, 4 relative to limb 1 (units of π, 0…2), where measurable.
    pub phase_diffs_pi: [Option<f64>; 3],
}

/// The rules' thresholds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Thresholds {
    /// Below this amplitude on every limb: vibration (rad).
    pub vibration_rad: f64,
    /// A limb below this fraction of the median amplitude of the others is held still.
    pub peg_fraction: f64,
    /// Path per cycle below which the body does not travel (body lengths).
    pub travel_bl: f64,
    /// Turning per cycle from which the body may rotate (degrees).
    pub rotate_deg: f64,
    /// Turning radius below which a turning body rotates rather than circles (body lengths).
    pub rotate_radius_bl: f64,
    /// Turning per cycle from which a travelling body circles (degrees).
    pub circle_deg: f64,
    /// Tolerance on the bound-antiphase phases (units of π).
    pub phase_tol_pi: f64,
    /// Path per cycle below which a bound-antiphase-phased body counts as BA (body lengths):
    /// 0.6 of the prescribed frog-like gait's 0.17.
    pub ba_drift_bl: f64,
}

impl Default for Thresholds {
    fn default() -> Self {
        Self {
            vibration_rad: 0.08,
            peg_fraction: 0.3,
            travel_bl: 0.02,
            rotate_deg: 5.0,
            rotate_radius_bl: 0.25,
            circle_deg: 1.5,
            phase_tol_pi: 0.25,
            ba_drift_bl: 0.1,
        }
    }
}

/// Distance between two phases on the circle (units of π, 0…1).
fn phase_gap_pi(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(2.0);
    d.min(2.0 - d)
}

/// The class of `f` under the rules of the module documentation.
pub fn classify(f: &Features, t: &Thresholds) -> Behaviour {
    if !f.settled {
        return Behaviour::Unsettled;
    }
    let amp = f.amplitude_rad;
    if amp.iter().all(|&a| a < t.vibration_rad) {
        return Behaviour::Vb;
    }
    for k in 0..4 {
        let mut others: Vec<f64> = (0..4).filter(|&j| j != k).map(|j| amp[j]).collect();
        others.sort_by(f64::total_cmp);
        if amp[k] < t.peg_fraction * others[1] {
            return Behaviour::Pl;
        }
    }
    let travels = f.path_bl_per_cycle >= t.travel_bl;
    let turn = f.turn_deg_per_cycle.abs();
    let radius_bl = f.path_bl_per_cycle / turn.to_radians().max(1e-12);
    if turn >= t.rotate_deg && radius_bl < t.rotate_radius_bl {
        return Behaviour::R;
    }
    let near =
        |p: Option<f64>, target: f64| p.is_some_and(|p| phase_gap_pi(p, target) <= t.phase_tol_pi);
    let [p12, p13, p14] = f.phase_diffs_pi;
    if near(p12, 1.0) && near(p13, 0.0) && near(p14, 1.0) && f.path_bl_per_cycle < t.ba_drift_bl {
        return Behaviour::Ba;
    }
    if !travels {
        return Behaviour::Vb;
    }
    if turn >= t.circle_deg {
        Behaviour::Stc
    } else {
        Behaviour::St
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stroking() -> Features {
        Features {
            settled: true,
            path_bl_per_cycle: 0.2,
            net_bl_per_cycle: 0.2,
            turn_deg_per_cycle: 0.1,
            amplitude_rad: [0.6, 0.55, 0.62, 0.58],
            phase_diffs_pi: [Some(0.5), Some(1.0), Some(1.5)],
        }
    }

    #[test]
    fn each_rule_picks_its_class() {
        let t = Thresholds::default();
        let c = |f: Features| classify(&f, &t);
        assert_eq!(c(stroking()), Behaviour::St);
        assert_eq!(
            c(Features {
                turn_deg_per_cycle: -2.3,
                ..stroking()
            }),
            Behaviour::Stc
        );
        assert_eq!(
            c(Features {
                settled: false,
                ..stroking()
            }),
            Behaviour::Unsettled
        );
        let still = Features {
            path_bl_per_cycle: 0.005,
            net_bl_per_cycle: 0.001,
            ..stroking()
        };
        assert_eq!(
            c(Features {
                turn_deg_per_cycle: 20.0,
                ..still
            }),
            Behaviour::R
        );
        let spin = Features {
            path_bl_per_cycle: 0.066,
            net_bl_per_cycle: 0.014,
            ..stroking()
        };
        assert_eq!(
            c(Features {
                turn_deg_per_cycle: -46.0,
                ..spin
            }),
            Behaviour::R
        );
        assert_eq!(
            c(Features {
                turn_deg_per_cycle: -10.0,
                ..stroking()
            }),
            Behaviour::Stc,
            "radius 1.1"
        );
        assert_eq!(
            c(Features {
                turn_deg_per_cycle: 1.0,
                ..stroking()
            }),
            Behaviour::St
        );
        let ba = Features {
            phase_diffs_pi: [Some(0.95), Some(1.97), Some(1.05)],
            ..still
        };
        assert_eq!(c(ba), Behaviour::Ba);
        // A slow drift on the bound-antiphase phases (seen in the search's settled gaits).
        let drift = Features {
            path_bl_per_cycle: 0.05,
            ..ba
        };
        assert_eq!(c(drift), Behaviour::Ba);
        assert_eq!(
            c(Features {
                path_bl_per_cycle: 0.15,
                ..ba
            }),
            Behaviour::St
        );
        assert_eq!(c(still), Behaviour::Vb, "strokes in place, not BA-phased");
        assert_eq!(
            c(Features {
                amplitude_rad: [0.03, 0.02, 0.05, 0.04],
                ..stroking()
            }),
            Behaviour::Vb
        );
        assert_eq!(
            c(Features {
                amplitude_rad: [0.6, 0.05, 0.62, 0.58],
                ..stroking()
            }),
            Behaviour::Pl
        );
    }

    #[test]
    fn phases_wrap_around_the_circle() {
        assert!((phase_gap_pi(1.95, 0.0) - 0.05).abs() < 1e-12);
        assert!((phase_gap_pi(0.1, 1.9) - 0.2).abs() < 1e-12);
        assert!((phase_gap_pi(1.0, 1.0)).abs() < 1e-12);
    }
}
