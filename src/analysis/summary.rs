//! What a run did, measured as a scientist would: when μ settled, and how far and how fast the
//! robot moved, from the centre of mass sampled once per whole oscillator cycle (sampling within a
//! cycle would count swaying in place as motion).

use serde::{Deserialize, Serialize};

/// Cycles μ must stay at zero to count as settled.
pub const SETTLE_CYCLES: f64 = 100.0;

/// Accumulates per-step observations of a run.
#[derive(Debug, Clone, Default)]
pub struct RunTracker {
    zero_since: Option<f64>,
    settled_cycle: Option<f64>,
    com_per_cycle: Vec<[f64; 2]>,
    start: Option<[f64; 2]>,
    last: [f64; 2],
    last_cycle: f64,
    mu_zero_steps: u64,
    /// Longest stretch of μ = 0 so far (cycles).
    longest_zero: f64,
    steps: u64,
    last_theta: [f64; 4],
    /// Upward zero crossings of each joint angle (cycle), the last [`KEEP_CROSSINGS`] kept.
    crossings: [Vec<f64>; 4],
    heading_per_cycle: Vec<f64>,
    last_heading: f64,
    /// Per whole cycle: half the peak-to-peak joint angle of each limb (rad).
    amp_per_cycle: Vec<[f64; 4]>,
    theta_min: [f64; 4],
    theta_max: [f64; 4],
}

/// Upward zero crossings kept per joint for the phase estimate.
pub const KEEP_CROSSINGS: usize = 12;

/// The summary of a run (written to `summary.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunSummary {
    /// Scenario name.
    pub scenario: String,
    /// RNG seed.
    pub seed: u64,
    /// Cycles simulated.
    pub cycles: f64,
    /// Steps simulated.
    pub steps: u64,
    /// First cycle from which μ stayed 0 for 100 cycles, or null.
    pub settled_cycle: Option<f64>,
    /// Mean speed of the settled gait over those 100 cycles (m/s), or null.
    pub settled_speed_mps: Option<f64>,
    /// Cycles after the first settle during which the gait kept ≥ 50 % of its settled speed
    /// (10-cycle windows), or null if it never settled.
    pub hold_cycles: Option<f64>,
    /// True when the run ended while the gait still held (so `hold_cycles` is a lower bound).
    pub hold_censored: bool,
    /// Mean speed over the last 100 whole cycles, from the net COM displacement within each
    /// cycle (m/s).
    pub mean_speed_last100: f64,
    /// Straight-line speed over the last 100 whole cycles (m/s): below `mean_speed_last100` when
    /// the robot circles.
    pub net_speed_last100: f64,
    /// Net COM displacement over the last 100 whole cycles, per cycle, in body lengths.
    pub body_lengths_per_cycle_last100: f64,
    /// Net COM displacement, start to end (m).
    pub displacement_m: f64,
    /// Fraction of steps with μ below the threshold.
    pub mu_zero_fraction: f64,
    /// Longest stretch during which μ stayed 0 (cycles): how long the steadiest gait of the run
    /// kept the search off, settled or not.
    #[serde(default)]
    pub longest_mu_zero_cycles: f64,
    /// Final performance E (m/s).
    pub final_e: f64,
    /// Final E_d (m/s).
    pub final_e_d: f64,
    /// Hex SHA-256 of the final full state.
    pub digest: String,
    /// Phase differences of arms 1–2, 1–3, 1–4 over the last crossings, in units of π (0…2),
    /// from upward zero crossings of the joint angles; null where an arm does not oscillate.
    pub phase_diffs_pi: [Option<f64>; 3],
    /// Mean turning of the heading per cycle over the last 100 cycles (degrees).
    pub turn_deg_per_cycle_last100: f64,
    /// Mean per-cycle amplitude of limbs 1–4 over the last 100 cycles (half peak-to-peak, rad).
    #[serde(default)]
    pub amplitude_rad_last100: [f64; 4],
    /// The swimmer's behaviour class over the last 100 cycles (ST, STC, R, PL, VB, BA or
    /// unsettled; see `analysis::classify`), null for the quadruped.
    #[serde(default)]
    pub behaviour: Option<String>,
    /// Set when the run stopped early on a non-finite value.
    pub error: Option<String>,
}

impl RunTracker {
    /// Records the step `world` just took: limb angles, heading, μ, centre of mass.
    pub fn observe(&mut self, world: &crate::sim::world::World) {
        let cycle = world.cycle();
        self.record_body(cycle, world.limb_angles(), world.body().heading_rad());
        self.record(
            cycle,
            world.controller().mu_eff() == 0.0,
            world.body().com().0,
        );
    }

    /// Records one step: the cycle count after it, whether μ_eff was zero, and the COM.
    pub fn record(&mut self, cycle: f64, mu_is_zero: bool, com: [f64; 2]) {
        if self.start.is_none() {
            self.start = Some(com);
            self.com_per_cycle.push(com);
            self.heading_per_cycle.push(self.last_heading);
        }
        self.steps += 1;
        if mu_is_zero {
            self.mu_zero_steps += 1;
            let since = *self.zero_since.get_or_insert(cycle);
            self.longest_zero = self.longest_zero.max(cycle - since);
            if self.settled_cycle.is_none() && cycle - since >= SETTLE_CYCLES {
                self.settled_cycle = Some(since);
            }
        } else {
            self.zero_since = None;
        }
        if cycle.floor() > self.last_cycle.floor() {
            self.com_per_cycle.push(com);
            self.heading_per_cycle.push(self.last_heading);
            self.amp_per_cycle.push(std::array::from_fn(|k| {
                0.5 * (self.theta_max[k] - self.theta_min[k]).max(0.0)
            }));
            self.theta_min = self.last_theta;
            self.theta_max = self.last_theta;
        }
        self.last = com;
        self.last_cycle = cycle;
    }

    /// Records the joint angles (rad) and the unwrapped heading (rad) after a step at `cycle`.
    /// Call before [`Self::record`] for the same step.
    pub fn record_body(&mut self, cycle: f64, theta_rad: [f64; 4], heading_rad: f64) {
        for ((&a, &b), c) in self
            .last_theta
            .iter()
            .zip(theta_rad.iter())
            .zip(self.crossings.iter_mut())
        {
            if a < 0.0 && b >= 0.0 && self.steps > 0 {
                c.push(cycle);
                if c.len() > KEEP_CROSSINGS {
                    c.remove(0);
                }
            }
        }
        self.last_theta = theta_rad;
        if self.steps == 0 {
            self.theta_min = theta_rad;
            self.theta_max = theta_rad;
        }
        for ((lo, hi), &th) in self
            .theta_min
            .iter_mut()
            .zip(self.theta_max.iter_mut())
            .zip(theta_rad.iter())
        {
            *lo = lo.min(th);
            *hi = hi.max(th);
        }
        let mut d = heading_rad - self.last_heading;
        while d > std::f64::consts::PI {
            d -= std::f64::consts::TAU;
        }
        while d < -std::f64::consts::PI {
            d += std::f64::consts::TAU;
        }
        self.last_heading += d;
    }

    /// Phase of arm `k` relative to arm 1 in units of π, from the last crossings.
    pub fn phase_diff_pi(&self, k: usize) -> Option<f64> {
        let (c0, ck) = (&self.crossings[0], &self.crossings[k]);
        if c0.len() < 4 || ck.len() < 4 {
            return None;
        }
        // Mean of the unit phasors of (t_k − t_1)/period, so that 0 and 2π average correctly.
        let (mut sx, mut sy, mut n) = (0.0, 0.0, 0);
        for w in c0.windows(2) {
            let period = w[1] - w[0];
            if period <= 0.0 {
                continue;
            }
            if let Some(t) = ck.iter().find(|&&t| t >= w[0] && t < w[1]) {
                let ph = std::f64::consts::TAU * (t - w[0]) / period;
                sx += ph.cos();
                sy += ph.sin();
                n += 1;
            }
        }
        if n == 0 {
            return None;
        }
        Some(sy.atan2(sx).rem_euclid(std::f64::consts::TAU) / std::f64::consts::PI)
    }

    /// First cycle from which μ stayed zero for [`SETTLE_CYCLES`].
    pub fn settled_cycle(&self) -> Option<f64> {
        self.settled_cycle
    }

    /// Mean speed (m/s) over the last `n` whole cycles of length `cycle_s`: the mean of the net
    /// displacement within each whole cycle, divided by the cycle. Sway inside a cycle cancels;
    /// a circling gait keeps its path speed.
    pub fn mean_speed_last(&self, n: usize, cycle_s: f64) -> f64 {
        let c = &self.com_per_cycle;
        if c.len() < 2 {
            return 0.0;
        }
        let n = n.min(c.len() - 1);
        let tail = &c[c.len() - 1 - n..];
        let path: f64 = tail
            .windows(2)
            .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
            .sum();
        path / (n as f64 * cycle_s)
    }

    /// Straight-line speed (m/s) over the last `n` whole cycles: net displacement from the first to
    /// the last of them, divided by their duration. Equal to [`Self::mean_speed_last`] for a
    /// straight gait, smaller for a circling one.
    pub fn net_speed_last(&self, n: usize, cycle_s: f64) -> f64 {
        let c = &self.com_per_cycle;
        if c.len() < 2 {
            return 0.0;
        }
        let n = n.min(c.len() - 1);
        let a = c[c.len() - 1 - n];
        let b = c[c.len() - 1];
        (b[0] - a[0]).hypot(b[1] - a[1]) / (n as f64 * cycle_s)
    }

    /// Mean speed (m/s) over whole cycles `from`..`to` (cycle indices), as in
    /// [`Self::mean_speed_last`]; `None` if those cycles have not been simulated.
    pub fn mean_speed_between(&self, from: usize, to: usize, cycle_s: f64) -> Option<f64> {
        let c = self.com_per_cycle.get(from..=to)?;
        if to <= from {
            return None;
        }
        let path: f64 = c
            .windows(2)
            .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
            .sum();
        Some(path / ((to - from) as f64 * cycle_s))
    }

    /// The longest stretch so far during which μ stayed 0 (cycles).
    pub fn longest_mu_zero_cycles(&self) -> f64 {
        self.longest_zero
    }

    /// Mean speed (m/s) of the gait the search settled on: over the 100 cycles during which μ
    /// stayed 0 that made it count as settled.
    pub fn settled_speed(&self, cycle_s: f64) -> Option<f64> {
        let s = self.settled_cycle?.ceil() as usize;
        self.mean_speed_between(s, s + SETTLE_CYCLES as usize - 1, cycle_s)
    }

    /// How many cycles after the first settle the gait kept ≥ 50 % of its settled speed (the
    /// speed over 10-cycle windows), and whether the run ended first (a censored count).
    pub fn hold_cycles(&self, cycle_s: f64) -> Option<(f64, bool)> {
        let settled = self.settled_cycle?;
        let v = self.settled_speed(cycle_s)?;
        let s = settled.ceil() as usize;
        let last = self.com_per_cycle.len().saturating_sub(1);
        for c in (s + 10)..=last {
            if let Some(w) = self.mean_speed_between(c - 10, c, cycle_s) {
                if w < 0.5 * v {
                    return Some((c as f64 - settled, false));
                }
            }
        }
        Some((last as f64 - settled, true))
    }

    /// Mean turning of the heading per cycle over the last `n` whole cycles (degrees).
    pub fn turn_deg_per_cycle_last(&self, n: usize) -> f64 {
        let h = &self.heading_per_cycle;
        let n = n.min(h.len().saturating_sub(1));
        if n == 0 {
            0.0
        } else {
            (h[h.len() - 1] - h[h.len() - 1 - n]).to_degrees() / n as f64
        }
    }

    /// Mean per-cycle amplitude (half peak-to-peak, rad) of each limb over the last `n` cycles.
    pub fn amplitude_last(&self, n: usize) -> [f64; 4] {
        let a = &self.amp_per_cycle;
        let n = n.min(a.len());
        if n == 0 {
            return [0.0; 4];
        }
        let tail = &a[a.len() - n..];
        std::array::from_fn(|k| tail.iter().map(|c| c[k]).sum::<f64>() / n as f64)
    }

    /// The cycle since which μ has been zero without a break, if it is zero now.
    pub fn zero_since(&self) -> Option<f64> {
        self.zero_since
    }

    /// The cycle reached.
    pub fn last_cycle(&self) -> f64 {
        self.last_cycle
    }

    /// Whether μ has been zero for at least the last `n` cycles.
    pub fn mu_zero_for(&self, n: f64) -> bool {
        self.zero_since
            .is_some_and(|since| self.last_cycle - since >= n)
    }

    /// The behaviour features of the last `n` whole cycles, for [`crate::analysis::classify`].
    pub fn features(
        &self,
        n: usize,
        cycle_s: f64,
        body_length_m: f64,
    ) -> super::classify::Features {
        let bl_per_cycle = |speed_mps: f64| speed_mps * cycle_s / body_length_m;
        super::classify::Features {
            settled: self.mu_zero_for(n as f64),
            path_bl_per_cycle: bl_per_cycle(self.mean_speed_last(n, cycle_s)),
            net_bl_per_cycle: bl_per_cycle(self.net_speed_last(n, cycle_s)),
            turn_deg_per_cycle: self.turn_deg_per_cycle_last(n),
            amplitude_rad: self.amplitude_last(n),
            phase_diffs_pi: [
                self.phase_diff_pi(1),
                self.phase_diff_pi(2),
                self.phase_diff_pi(3),
            ],
        }
    }

    /// COM positions at each whole cycle.
    pub fn com_per_cycle(&self) -> &[[f64; 2]] {
        &self.com_per_cycle
    }

    /// Builds the summary.
    #[allow(clippy::too_many_arguments)]
    pub fn summary(
        &self,
        scenario: &str,
        seed: u64,
        cycle_s: f64,
        body_length_m: f64,
        final_e: f64,
        final_e_d: f64,
        digest: String,
        error: Option<String>,
    ) -> RunSummary {
        let speed = self.mean_speed_last(100, cycle_s);
        let start = self.start.unwrap_or(self.last);
        RunSummary {
            scenario: scenario.to_string(),
            seed,
            cycles: tidy_cycles(self.last_cycle),
            steps: self.steps,
            settled_cycle: self.settled_cycle.map(tidy_cycles),
            settled_speed_mps: self.settled_speed(cycle_s),
            hold_cycles: self.hold_cycles(cycle_s).map(|h| tidy_cycles(h.0)),
            hold_censored: self.hold_cycles(cycle_s).is_some_and(|h| h.1),
            mean_speed_last100: speed,
            net_speed_last100: self.net_speed_last(100, cycle_s),
            body_lengths_per_cycle_last100: speed * cycle_s / body_length_m,
            displacement_m: (self.last[0] - start[0]).hypot(self.last[1] - start[1]),
            mu_zero_fraction: if self.steps == 0 {
                0.0
            } else {
                self.mu_zero_steps as f64 / self.steps as f64
            },
            longest_mu_zero_cycles: tidy_cycles(self.longest_mu_zero_cycles()),
            final_e,
            final_e_d,
            digest,
            phase_diffs_pi: [
                self.phase_diff_pi(1),
                self.phase_diff_pi(2),
                self.phase_diff_pi(3),
            ],
            turn_deg_per_cycle_last100: self.turn_deg_per_cycle_last(100),
            amplitude_rad_last100: self.amplitude_last(100),
            behaviour: None,
            error,
        }
    }
}

/// A count of cycles as a record shows it: rounded to a millionth of a cycle, so 300 cycles of
/// 0.0025 s steps read `300.0`, not the `299.99999999999994` that summing the steps gives.
fn tidy_cycles(cycles: f64) -> f64 {
    (cycles * 1e6).round() / 1e6
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cycle_counts_are_recorded_whole_where_they_are_whole() {
        // 300 cycles summed from 0.0025 s steps (the summary.json).
        let mut t = 0.0f64;
        for _ in 0..780_480 {
            t += 0.0025;
        }
        let cycles = t / 6.504;
        assert_ne!(cycles, 300.0, "the sum is not exact: {cycles}");
        assert_eq!(tidy_cycles(cycles), 300.0);
        // A count that is not whole keeps its digits.
        assert_eq!(tidy_cycles(3.999_846), 3.999_846);
        assert_eq!(tidy_cycles(10.0), 10.0);
    }

    #[test]
    fn settles_only_after_100_zero_cycles_and_speed_uses_whole_cycles() {
        let mut t = RunTracker::default();
        let steps_per_cycle = 10;
        for i in 0..(300 * steps_per_cycle) {
            let cycle = (i + 1) as f64 / steps_per_cycle as f64;
            // μ non-zero until cycle 50, then zero; the body sways ±1 m within each cycle but
            // advances 0.1 m per cycle.
            let sway = if i % steps_per_cycle == steps_per_cycle - 1 {
                0.0
            } else {
                1.0
            };
            t.record(cycle, cycle > 50.0, [0.1 * cycle + sway, 0.0]);
        }
        let s = t.settled_cycle().expect("settled");
        assert!((s - 50.1).abs() < 1e-9, "{s}");
        let v = t.mean_speed_last(100, 2.0);
        assert!((v - 0.05).abs() < 1e-9, "{v}");
        assert!((t.net_speed_last(100, 2.0) - 0.05).abs() < 1e-9);
        let settled = t.settled_speed(2.0).expect("settled gait measured");
        assert!((settled - 0.05).abs() < 1e-9, "{settled}");
        // A steady gait holds to the end of the run: a censored count.
        let (hold, censored) = t.hold_cycles(2.0).expect("settled");
        assert!(censored && (hold - (300.0 - 50.1)).abs() < 1.0, "{hold}");
    }

    #[test]
    fn longest_mu_zero_stretch_counts_unsettled_gaits() {
        let mut t = RunTracker::default();
        for i in 0..(200 * 10) {
            let cycle = (i + 1) as f64 / 10.0;
            // μ = 0 over cycles 10–40 and 50–120: 30 and 70 cycles, neither a settle.
            let zero = (10.0..40.0).contains(&cycle) || (50.0..120.0).contains(&cycle);
            t.record(cycle, zero, [0.0, 0.0]);
        }
        assert!(t.settled_cycle().is_none());
        let l = t.longest_mu_zero_cycles();
        assert!((l - 70.0).abs() < 0.2, "{l}");
    }

    #[test]
    fn hold_ends_when_speed_halves() {
        let mut t = RunTracker::default();
        let mut x = 0.0;
        for i in 0..(600 * 10) {
            let cycle = (i + 1) as f64 / 10.0;
            // 0.1 m per cycle until cycle 400, then 0.02.
            x += if cycle <= 400.0 { 0.01 } else { 0.002 };
            t.record(cycle, cycle > 20.0, [x, 0.0]);
        }
        let (hold, censored) = t.hold_cycles(1.0).expect("settled");
        assert!(!censored);
        // The 10-cycle window falls below half speed about 6 cycles after the drop.
        assert!((hold - (406.0 - 20.1)).abs() < 2.0, "{hold}");
    }

    #[test]
    fn circling_keeps_path_speed_but_loses_net_speed() {
        let mut t = RunTracker::default();
        // One lap of radius 1 m every 100 cycles, sampled 10 times per cycle.
        for i in 0..(200 * 10) {
            let cycle = (i + 1) as f64 / 10.0;
            let a = std::f64::consts::TAU * cycle / 100.0;
            t.record(cycle, true, [a.cos(), a.sin()]);
        }
        let path = t.mean_speed_last(100, 1.0);
        assert!(
            (path - std::f64::consts::TAU / 100.0).abs() < 1e-4,
            "{path}"
        );
        assert!(t.net_speed_last(100, 1.0) < 1e-6);
    }

    #[test]
    fn phase_differences_of_synthetic_joints() {
        let mut t = RunTracker::default();
        // Arms lag arm 1 by 0.5π, 1.0π, 1.5π; heading turns 2° per cycle.
        let lags = [0.0, 0.5, 1.0, 1.5];
        for i in 0..(120 * 100) {
            let cycle = (i + 1) as f64 / 100.0;
            let th = std::array::from_fn(|k| {
                (std::f64::consts::TAU * cycle - lags[k] * std::f64::consts::PI).sin()
            });
            t.record_body(cycle, th, (2.0 * cycle).to_radians());
            t.record(cycle, true, [0.0, 0.0]);
        }
        for (k, lag) in lags.iter().enumerate().skip(1) {
            let p = t.phase_diff_pi(k).expect("oscillating");
            assert!((p - lag).abs() < 0.02, "arm {k}: {p}");
        }
        let s = t.summary("x", 1, 1.0, 1.0, 0.0, 0.0, String::new(), None);
        assert!(
            (s.turn_deg_per_cycle_last100 - 2.0).abs() < 1e-6,
            "{}",
            s.turn_deg_per_cycle_last100
        );
    }
}
