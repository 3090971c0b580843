//! Numerical convergence of the body: the quantities that decide the swimmer's closed-loop
//! results, measured at a given solver setting so that settings can be compared with a much finer
//! reference.
//!
//! Three probes: the drift of bound antiphase (BA) at μ = 0 (a gait that should not move), the
//! bending of a damaged fin at μ = 0 (its sensor is what SAM and the search see) and the distance
//! per cycle of a prescribed stroke pattern (oscillators without feedback). The first two are
//! closed-loop: the neural controller, SAM and the body run together, so solver error that feeds
//! back through the sensors shows. Pure: no clock, no I/O.

use crate::analysis::classify::{classify, Thresholds};
use crate::analysis::summary::RunTracker;
use crate::sim::engine::EngineParams;
use crate::sim::error::BlowUp;
use crate::sim::model::swimmer::{swimmer_spec, SwimmerParams, N_ARMS};
use crate::sim::robot::Body;
use crate::sim::scenario::Scenario;
use crate::sim::world::World;
use crate::sim::DT_S;

/// What a prescribed stroke pattern did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PrescribedOutcome {
    /// Net COM displacement over the last half of the cycles, per cycle (m).
    pub per_cycle_m: f64,
    /// Largest |θ| seen (rad).
    pub max_theta_rad: f64,
    /// Largest out-of-plane coordinate seen (z, or rotation about x/y as a quaternion part).
    pub max_out_of_plane: f64,
    /// Smallest per-arm stroke amplitude over the last 3 cycles (rad).
    pub min_amplitude_rad: f64,
    /// RMS fin bending φ of each arm over the last half of the cycles (rad).
    pub fin_bending_rms_rad: [f64; N_ARMS],
    /// RMS torso yaw rate over the last half of the cycles (rad/s).
    pub torso_yaw_rate_rms: f64,
}

/// Bound antiphase: phase differences 1–2, 1–3, 1–4 of π, 0, π.
pub const BOUND_ANTIPHASE: [f64; 4] = [0.0, std::f64::consts::PI, 0.0, std::f64::consts::PI];

/// Frog-like gait (phase differences 1–2, 1–3, 1–4 of −π/2, 0, π: one opposite pair in phase,
/// the other in antiphase).
pub const FROG: [f64; 4] = [
    0.0,
    std::f64::consts::FRAC_PI_2,
    0.0,
    -std::f64::consts::FRAC_PI_2,
];

/// Drives arm k with x_l = amp·sin(ωt + phase_k), x_r = −x_l (ω of one swimmer cycle,
/// T = 8.13 × 0.8 s) for `cycles` cycles through the paper's muscles; no neural feedback.
pub fn prescribed_strokes(
    params: &SwimmerParams,
    phases: [f64; N_ARMS],
    amp: f64,
    cycles: usize,
) -> PrescribedOutcome {
    prescribed_strokes_with_fin(params, phases, amp, cycles, 1.0)
}

/// As [`prescribed_strokes`], with the fin of arm 4 at `fin4_fraction` of its length.
pub fn prescribed_strokes_with_fin(
    params: &SwimmerParams,
    phases: [f64; N_ARMS],
    amp: f64,
    cycles: usize,
    fin4_fraction: f64,
) -> PrescribedOutcome {
    let mut body = Body::new(&swimmer_spec(params), &EngineParams::default());
    prescribed_strokes_of(&mut body, phases, amp, cycles, fin4_fraction)
}

/// [`prescribed_strokes_with_fin`] on any four-arm swimmer body (on any engine setting): the
/// same strokes through the body's own muscles and loads ([`Body::drive_muscles`]).
pub fn prescribed_strokes_of(
    s: &mut Body,
    phases: [f64; N_ARMS],
    amp: f64,
    cycles: usize,
    fin4_fraction: f64,
) -> PrescribedOutcome {
    let cycle_s = 8.13 * 0.8;
    if fin4_fraction != 1.0 {
        s.apply_damage(crate::sim::scenario::Damage::ShortenFin {
            arm: 4,
            fraction: fin4_fraction,
        });
    }
    let steps_per_cycle = (cycle_s / DT_S).round() as usize;
    let omega = std::f64::consts::TAU / (steps_per_cycle as f64 * DT_S);
    let mut coms = Vec::with_capacity(cycles + 1);
    let (mut max_theta, mut max_oop) = (0.0f64, 0.0f64);
    let mut amp_seen = [0.0f64; N_ARMS];
    let mut words = Vec::new();
    let (mut phi_sq, mut yaw_sq, mut n_sq) = ([0.0f64; N_ARMS], 0.0f64, 0usize);
    let mut last_heading = s.heading_rad();
    let mut torques = [0.0; N_ARMS];
    for i in 0..steps_per_cycle * cycles {
        if i % steps_per_cycle == 0 {
            coms.push(s.com().0);
        }
        let t = i as f64 * DT_S;
        let mut x = [(0.0, 0.0); N_ARMS];
        for k in 0..N_ARMS {
            let x_l = amp * (omega * t + phases[k]).sin();
            x[k] = (x_l, -x_l);
            let th = s.joint(k).0;
            max_theta = max_theta.max(th.abs());
            if i + 3 * steps_per_cycle > steps_per_cycle * cycles {
                amp_seen[k] = amp_seen[k].max(th.abs());
            }
        }
        if 2 * i >= steps_per_cycle * cycles {
            for (k, v) in phi_sq.iter_mut().enumerate() {
                let phi = s.fin_angle_rad(k).unwrap_or(0.0);
                *v += phi * phi;
            }
            let h = s.heading_rad();
            let dh = (h - last_heading + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                - std::f64::consts::PI;
            yaw_sq += (dh / DT_S) * (dh / DT_S);
            n_sq += 1;
        }
        last_heading = s.heading_rad();
        s.drive_muscles(&x, &mut torques);
        s.step_physics();
        words.clear();
        s.state_words(&mut words);
        for b in words.chunks(13) {
            max_oop = max_oop.max((b[2].abs()).max(b[3].abs()).max(b[4].abs()) as f64);
        }
    }
    coms.push(s.com().0);
    let n = (cycles / 2).max(1);
    let a = coms[coms.len() - 1 - n];
    let b = coms[coms.len() - 1];
    PrescribedOutcome {
        per_cycle_m: (b[0] - a[0]).hypot(b[1] - a[1]) / n as f64,
        max_theta_rad: max_theta,
        max_out_of_plane: max_oop,
        min_amplitude_rad: amp_seen.iter().copied().fold(f64::INFINITY, f64::min),
        fin_bending_rms_rad: phi_sq.map(|v| (v / n_sq.max(1) as f64).sqrt()),
        torso_yaw_rate_rms: (yaw_sq / n_sq.max(1) as f64).sqrt(),
    }
}

/// What a closed-loop swimmer run did over its last cycles.
#[derive(Debug, Clone, PartialEq)]
pub struct ClosedLoopOutcome {
    /// Mean path speed over the last `window` whole cycles (m/s).
    pub mean_speed_mps: f64,
    /// Phase differences 1–2, 1–3, 1–4 (units of π) from zero crossings.
    pub phase_diffs_pi: [Option<f64>; 3],
    /// Behaviour class of the last `window` cycles.
    pub behaviour: String,
    /// RMS fin bending φ of each arm over the last `window` cycles (rad).
    pub fin_bending_rms_rad: [f64; N_ARMS],
    /// Largest |θ| over the last `window` cycles (rad).
    pub max_theta_rad: f64,
    /// Mean SAM gain e^A of the l sensor of each arm at the end.
    pub sam_gain: [f64; N_ARMS],
    /// Phase-locking index of the opposite arms 1–3 and 2–4 over the last `window` cycles:
    /// |mean of e^{iΔφ}| of the per-cycle phase differences (1: locked, 0: drifting uniformly).
    pub locking_index: [f64; 2],
    /// Circular mean of the per-cycle phase difference 1–3 and 2–4 (units of π, 0…2).
    pub opposite_phase_pi: [f64; 2],
    /// The largest excess of any motor joint's |θ| over its range, over the whole run (rad, 0
    /// if none).
    pub max_limit_excess_rad: f64,
    /// Steps taken.
    pub steps: u64,
}

/// Locking index and circular mean (units of π) of phase differences given in units of π.
pub fn locking(diffs_pi: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut sx, mut sy, mut n) = (0.0, 0.0, 0usize);
    for d in diffs_pi {
        let a = d * std::f64::consts::PI;
        sx += a.cos();
        sy += a.sin();
        n += 1;
    }
    if n == 0 {
        return (0.0, 0.0);
    }
    let (mx, my) = (sx / n as f64, sy / n as f64);
    (
        mx.hypot(my),
        my.atan2(mx).rem_euclid(std::f64::consts::TAU) / std::f64::consts::PI,
    )
}

/// Runs a swimmer scenario to its end and measures its last `window` cycles.
pub fn closed_loop(scenario: &Scenario, window: usize) -> Result<ClosedLoopOutcome, BlowUp> {
    let mut world = World::new(scenario);
    let mut tracker = RunTracker::default();
    let cycle_s = scenario.controller.cycle_s();
    let total = (scenario.cycles * cycle_s / DT_S).round() as u64;
    let from = total.saturating_sub((window as f64 * cycle_s / DT_S).round() as u64);
    let (mut sq, mut n) = ([0.0f64; N_ARMS], 0u64);
    let mut max_theta = 0.0f64;
    let sample_every = (cycle_s / DT_S / 16.0).round().max(1.0) as u64;
    let mut thetas: Vec<[f64; 4]> = Vec::new();
    let mut excess = 0.0f64;
    for i in 0..total {
        world.step()?;
        tracker.observe(&world);
        let body = world.body();
        for j in 0..body.n_units() {
            if let Some(((lower, upper), _)) = body.joint_range_rad(j) {
                let a = body.joint(j).0;
                excess = excess.max(a - upper).max(lower - a);
            }
        }
        if i >= from {
            let body = world.body();
            if body.in_water() && body.n_units() == N_ARMS {
                for (k, v) in sq.iter_mut().enumerate() {
                    let phi = body.fin_angle_rad(k).unwrap_or(0.0);
                    *v += phi * phi;
                    max_theta = max_theta.max(body.joint(k).0.abs());
                }
                n += 1;
            }
            if (i - from) % sample_every == 0 {
                thetas.push(world.limb_angles());
            }
        }
    }
    let per_cycle = crate::analysis::phase::phase_diffs_pi_per_window(&thetas, 16);
    let (li13, m13) = locking(per_cycle.iter().map(|d| d[1]));
    let (li24, m24) = locking(per_cycle.iter().map(|d| d[2] - d[0]));
    let f = tracker.features(window, cycle_s, world.body().body_length_m());
    let c = world.controller();
    Ok(ClosedLoopOutcome {
        mean_speed_mps: tracker.mean_speed_last(window, cycle_s),
        phase_diffs_pi: [
            tracker.phase_diff_pi(1),
            tracker.phase_diff_pi(2),
            tracker.phase_diff_pi(3),
        ],
        behaviour: classify(&f, &Thresholds::default()).label().to_string(),
        fin_bending_rms_rad: sq.map(|v| (v / n.max(1) as f64).sqrt()),
        max_theta_rad: max_theta,
        sam_gain: std::array::from_fn(|k| c.sam_a(2 * k).exp()),
        locking_index: [li13, li24],
        opposite_phase_pi: [m13, m24],
        max_limit_excess_rad: excess,
        steps: world.step_index(),
    })
}

/// A relative difference |a/b − 1|, with b guarded against 0.
pub fn relative_error(a: f64, b: f64) -> f64 {
    (a / b.abs().max(1e-12) - 1.0).abs()
}

/// What a prescribed quadruped gait did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuadrupedPrescribed {
    /// Net COM displacement over the last half of the cycles, per cycle (m).
    pub per_cycle_m: f64,
    /// Largest excess of |θ| over its joint's range, any joint (rad).
    pub max_limit_excess_rad: f64,
}

/// Drives the quadruped of `scenario` (on whichever engine it names) with its hips in a trot
/// (legs 1 and 4 in phase, 2 and 3 in antiphase) and each knee a quarter cycle later,
/// x_l = amp·sin(ωt + phase), x_r = −x_l, through its muscles, for `cycles` cycles of
/// T = 8.13 × 0.4 s; no neural feedback.
pub fn prescribed_trot(scenario: &Scenario, amp: f64, cycles: usize) -> QuadrupedPrescribed {
    use crate::sim::model::quadruped::{N_JOINTS, N_LEGS};
    let cycle_s = 8.13 * 0.4;
    let mut q = scenario.body();
    let steps_per_cycle = (cycle_s / DT_S).round() as usize;
    let omega = std::f64::consts::TAU / (steps_per_cycle as f64 * DT_S);
    let leg_phase = [0.0, std::f64::consts::PI, std::f64::consts::PI, 0.0];
    let mut coms = Vec::with_capacity(cycles + 1);
    let mut excess = 0.0f64;
    let mut torques = [0.0; N_JOINTS];
    let limits: [f64; N_JOINTS] =
        std::array::from_fn(|j| q.joint_range_rad(j).map_or(f64::INFINITY, |r| r.0 .1));
    for i in 0..steps_per_cycle * cycles {
        if i % steps_per_cycle == 0 {
            coms.push(q.com().0);
        }
        let t = i as f64 * DT_S;
        let mut x = [(0.0, 0.0); N_JOINTS];
        for (leg, phase) in leg_phase.iter().enumerate().take(N_LEGS) {
            for (j, lag) in [(2 * leg, 0.0), (2 * leg + 1, std::f64::consts::FRAC_PI_2)] {
                let x_l = amp * (omega * t + phase + lag).sin();
                x[j] = (x_l, -x_l);
                excess = excess.max(q.joint(j).0.abs() - limits[j]);
            }
        }
        q.drive_muscles(&x, &mut torques);
        q.step_physics();
    }
    coms.push(q.com().0);
    let n = (cycles / 2).max(1);
    let a = coms[coms.len() - 1 - n];
    let b = coms[coms.len() - 1];
    QuadrupedPrescribed {
        per_cycle_m: (b[0] - a[0]).hypot(b[1] - a[1]) / n as f64,
        max_limit_excess_rad: excess.max(0.0),
    }
}

/// The median of a sample (the mean of the two middle values for an even count; 0 when empty).
pub fn median(values: &[f64]) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    match v.len() {
        0 => 0.0,
        n if n % 2 == 1 => v[n / 2],
        n => 0.5 * (v[n / 2 - 1] + v[n / 2]),
    }
}

/// The two-sample Kolmogorov–Smirnov statistic D = sup |F_a − F_b| of two samples' empirical
/// distribution functions (0 when either is empty).
pub fn ks_statistic(a: &[f64], b: &[f64]) -> f64 {
    if a.is_empty() || b.is_empty() {
        return 0.0;
    }
    let mut a = a.to_vec();
    let mut b = b.to_vec();
    a.sort_by(f64::total_cmp);
    b.sort_by(f64::total_cmp);
    let (mut i, mut j, mut d) = (0usize, 0usize, 0.0f64);
    while i < a.len() && j < b.len() {
        // Step past every copy of the smaller value in both samples, then compare.
        let x = a[i].min(b[j]);
        while i < a.len() && a[i] <= x {
            i += 1;
        }
        while j < b.len() && b[j] <= x {
            j += 1;
        }
        d = d.max((i as f64 / a.len() as f64 - j as f64 / b.len() as f64).abs());
    }
    d
}

/// The two-sample KS critical value at α = 0.05 in its large-sample form, 1.358·√((n+m)/(n·m)).
pub fn ks_critical_05(n: usize, m: usize) -> f64 {
    let (n, m) = (n.max(1) as f64, m.max(1) as f64);
    1.358 * ((n + m) / (n * m)).sqrt()
}

#[cfg(test)]
mod distribution_tests {
    use super::*;

    #[test]
    fn median_of_odd_and_even_samples() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 3.0, 2.0]), 2.5);
        assert_eq!(median(&[]), 0.0);
    }

    #[test]
    fn ks_is_zero_for_equal_samples_and_one_for_disjoint() {
        let a = [0.1, 0.4, 0.2, 0.3];
        assert_eq!(ks_statistic(&a, &a), 0.0);
        assert_eq!(ks_statistic(&a, &[1.0, 2.0]), 1.0);
        // Interleaved samples: F_a − F_b peaks at 1/2 after a's first two values.
        let d = ks_statistic(&[1.0, 2.0, 5.0, 6.0], &[3.0, 4.0, 7.0, 8.0]);
        assert!((d - 0.5).abs() < 1e-12, "{d}");
        // Ties across samples are stepped together.
        assert_eq!(ks_statistic(&[1.0, 1.0, 2.0], &[1.0, 2.0, 2.0]), 1.0 / 3.0);
    }

    #[test]
    fn ks_critical_value_matches_tables() {
        // Two samples of 24: 1.358·√(48/576) = 0.392.
        assert!((ks_critical_05(24, 24) - 0.392).abs() < 1e-3);
    }
}
