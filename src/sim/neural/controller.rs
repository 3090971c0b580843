//! The whole neural controller of one robot: N motor units (M = 2N oscillators), one SAM per
//! oscillator's sensor, the evaluation/bifurcation loop and oscillator learning, advanced together
//! by one RK4 step with the sensor values and the body velocity held over the step (SPEC §2).
//!
//! All variables live in one flat `Vec<f64>` so that RK4 is a few vector sweeps; [`Layout`] gives
//! the offsets. Oscillator i = 2m + side belongs to unit m (side 0 = l, 1 = r); the l oscillator
//! carries z1 = z2 − μ, the r oscillator z2.

use rand_core::RngCore;

use super::bvp::{self, BvpForm};
use super::evaluation::{g_sigmoid, mu_effective, performance_ratio};
use super::learning;
use super::params::{ControllerParams, MuZeroRule};
use super::sam::{self, SamState, SAM_STATE_LEN};

/// Offsets of each block in the controller state vector.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layout {
    /// Number of oscillators M.
    pub n_osc: usize,
    /// Start of the SAM block (7 per oscillator sensor).
    pub sam: usize,
    /// Start of the evaluation block: v̄x, v̄y, E_d, μ.
    pub eval: usize,
    /// Start of the learning block: η, then v̄ (2M), then p ((2M)²).
    pub learn: usize,
    /// Total length.
    pub len: usize,
}

impl Layout {
    fn new(n_osc: usize) -> Self {
        let nv = 2 * n_osc;
        let sam = nv;
        let eval = sam + SAM_STATE_LEN * n_osc;
        let learn = eval + 4;
        let len = learn + 1 + nv + nv * nv;
        Self {
            n_osc,
            sam,
            eval,
            learn,
            len,
        }
    }
    /// Number of neural variables (x', y' of every oscillator).
    pub fn n_vars(&self) -> usize {
        2 * self.n_osc
    }
}

/// Time constants in seconds and gains derived from [`ControllerParams`].
#[derive(Debug, Clone, Copy)]
struct Derived {
    tau_s: f64,
    tau_e_s: f64,
    tau_d_s: f64,
    tau_mu_s: f64,
    tau_h_s: f64,
    tau_eta_s: f64,
    alpha: f64,
}

/// What the body gives the controller for one step.
#[derive(Debug, Clone, Copy)]
pub struct ControllerInputs<'a> {
    /// Raw sensor s of every oscillator (length M).
    pub sensors: &'a [f64],
    /// Centre-of-mass velocity in the plane of travel (m/s).
    pub velocity_mps: [f64; 2],
}

/// The neural controller: parameters, state and scratch space.
#[derive(Debug, Clone)]
pub struct Controller {
    params: ControllerParams,
    form: BvpForm,
    layout: Layout,
    derived: Derived,
    state: Vec<f64>,
    k: [Vec<f64>; 4],
    tmp: Vec<f64>,
    f_buf: Vec<f64>,
    pz_buf: Vec<f64>,
    /// p_stage·dev beside `pz_buf` when both are made in one pass.
    pz2_buf: Vec<f64>,
    /// Per RK4 stage: r = γ·(dev − p·dev), so that that stage's dp/dt = r ⊗ dev (masked).
    r_stage: [Vec<f64>; 4],
    /// Per RK4 stage: dev = v − v̄.
    dev_stage: [Vec<f64>; 4],
    /// Per RK4 stage: whether γ ≠ 0 (p moves).
    p_moves: [bool; 4],
    /// Every oscillator's x' before the last step, for outputs between updates
    /// ([`Self::x_out_between`]).
    x_before: Vec<f64>,
}

impl Controller {
    /// A controller of `n_units` motor units whose oscillators start uniform in
    /// ±`initial_state_range`, drawn from `rng`.
    pub fn new(
        params: &ControllerParams,
        form: BvpForm,
        n_units: usize,
        rng: &mut impl RngCore,
    ) -> Self {
        let layout = Layout::new(2 * n_units);
        let mut state = vec![0.0; layout.len];
        for v in state.iter_mut().take(layout.n_vars()) {
            // 53 random bits → uniform in [0, 1).
            let u = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
            *v = params.initial_state_range * (2.0 * u - 1.0);
        }
        state[layout.eval + 2] = params.e_d_initial_mps.max(params.e_d_floor_mps);
        state[layout.eval + 3] = if params.search { 0.0 } else { params.mu_fixed };
        state[layout.learn] = 1.0;
        let nv = layout.n_vars();
        let mut c = Self {
            params: params.clone(),
            form,
            layout,
            derived: Self::derive(params),
            state,
            k: std::array::from_fn(|_| vec![0.0; layout.len]),
            tmp: vec![0.0; layout.len],
            f_buf: vec![0.0; nv],
            pz_buf: vec![0.0; nv],
            pz2_buf: vec![0.0; nv],
            r_stage: std::array::from_fn(|_| vec![0.0; nv]),
            dev_stage: std::array::from_fn(|_| vec![0.0; nv]),
            p_moves: [false; 4],
            x_before: vec![0.0; 2 * n_units],
        };
        c.remember_outputs();
        c.derived = Self::derive(&c.params);
        c
    }

    fn derive(p: &ControllerParams) -> Derived {
        let t = p.cycle_s();
        Derived {
            tau_s: p.tau_s,
            tau_e_s: p.tau_e_cycles * t,
            tau_d_s: p.tau_d_cycles * t,
            tau_mu_s: p.tau_mu_cycles * t,
            tau_h_s: p.tau_h_cycles * t,
            tau_eta_s: p.tau_eta_cycles * t,
            alpha: learning::alpha_gain(),
        }
    }

    /// Replaces the parameters (live change from the UI or a scenario event). The state is kept;
    /// a μ held fixed follows `mu_fixed` at once.
    pub fn set_params(&mut self, params: &ControllerParams) {
        self.params = params.clone();
        self.derived = Self::derive(params);
        if !params.search {
            self.state[self.layout.eval + 3] = params.mu_fixed;
        }
    }

    /// Sets E_d to the current performance E (the "reset E_d" control).
    pub fn reset_e_d(&mut self) {
        self.state[self.layout.eval + 2] = self.e().max(self.params.e_d_floor_mps);
    }

    /// The parameters in use.
    pub fn params(&self) -> &ControllerParams {
        &self.params
    }
    /// The state layout.
    pub fn layout(&self) -> Layout {
        self.layout
    }
    /// The full state vector (for digests and snapshots).
    pub fn state(&self) -> &[f64] {
        &self.state
    }
    /// Number of oscillators M.
    pub fn n_osc(&self) -> usize {
        self.layout.n_osc
    }
    /// Centred output x' of oscillator `i`.
    pub fn x_out(&self, i: usize) -> f64 {
        self.state[2 * i]
    }
    /// Oscillator `i`'s x' a fraction `w` of the way through the last step, interpolated
    /// linearly from its value before it; `w` ≥ 1 gives [`Self::x_out`] exactly.
    pub fn x_out_between(&self, i: usize, w: f64) -> f64 {
        let x = self.state[2 * i];
        if w >= 1.0 {
            x
        } else {
            let before = self.x_before[i];
            before + w * (x - before)
        }
    }
    /// Keeps every x' as the start of the next step's interpolation.
    fn remember_outputs(&mut self) {
        for (i, x) in self.x_before.iter_mut().enumerate() {
            *x = self.state[2 * i];
        }
    }
    /// Centred y' of oscillator `i`.
    pub fn y_out(&self, i: usize) -> f64 {
        self.state[2 * i + 1]
    }
    /// Performance E = |v̄| (m/s).
    pub fn e(&self) -> f64 {
        let o = self.layout.eval;
        libm::hypot(self.state[o], self.state[o + 1])
    }
    /// Desired performance E_d (m/s).
    pub fn e_d(&self) -> f64 {
        self.state[self.layout.eval + 2]
    }
    /// Bifurcation parameter μ (the state, before thresholding).
    pub fn mu(&self) -> f64 {
        self.state[self.layout.eval + 3]
    }
    /// μ as the oscillators see it (0 below the threshold).
    pub fn mu_eff(&self) -> f64 {
        mu_effective(self.mu(), self.params.mu_threshold)
    }
    /// Learning switch η (1: learning, couplings off; 0: couplings on, p frozen).
    pub fn eta(&self) -> f64 {
        if self.params.learning {
            self.state[self.layout.learn]
        } else {
            1.0
        }
    }
    /// SAM log gain A of oscillator `i`'s sensor.
    pub fn sam_a(&self, i: usize) -> f64 {
        self.state[self.layout.sam + SAM_STATE_LEN * i + SamState::A]
    }
    /// SAM offset B of oscillator `i`'s sensor.
    pub fn sam_b(&self, i: usize) -> f64 {
        self.state[self.layout.sam + SAM_STATE_LEN * i + SamState::B]
    }
    /// The phase-lock matrix p, row-major (2M)×(2M).
    pub fn p(&self) -> &[f64] {
        let nv = self.layout.n_vars();
        let o = self.layout.learn + 1 + nv;
        &self.state[o..o + nv * nv]
    }

    /// The name and value of the first variable that is not finite, if any.
    pub fn first_non_finite(&self) -> Option<(String, f64)> {
        let l = self.layout;
        // v·0 is ±0 for every finite v and NaN for NaN or ±inf, so the sum of v·0 is zero exactly
        // when all are finite (and cannot overflow), in any order: one vectorisable pass in the
        // common case, with sixteen independent sums so that the adds' latency overlaps.
        let mut acc = [0.0f64; 16];
        let chunks = self.state.chunks_exact(16);
        let tail: f64 = chunks.remainder().iter().map(|v| v * 0.0).sum();
        for c in chunks {
            for k in 0..16 {
                acc[k] += c[k] * 0.0;
            }
        }
        if acc.iter().sum::<f64>() + tail == 0.0 {
            return None;
        }
        let idx = self.state.iter().position(|v| !v.is_finite())?;
        let name = if idx < l.sam {
            let i = idx / 2;
            format!(
                "{}[unit {} {}]",
                if idx % 2 == 0 { "x" } else { "y" },
                i / 2 + 1,
                if i % 2 == 0 { "l" } else { "r" }
            )
        } else if idx < l.eval {
            let i = (idx - l.sam) / SAM_STATE_LEN;
            let names = ["A", "B", "s_bar", "n_bar", "h_bar", "n_ms", "h_ms"];
            format!(
                "sam.{}[oscillator {}]",
                names[(idx - l.sam) % SAM_STATE_LEN],
                i + 1
            )
        } else if idx < l.learn {
            ["v_bar_x", "v_bar_y", "e_d", "mu"][idx - l.eval].to_string()
        } else if idx == l.learn {
            "eta".to_string()
        } else if idx < l.learn + 1 + l.n_vars() {
            format!("learning.v_bar[{}]", idx - l.learn - 1)
        } else {
            format!("p[{}]", idx - l.learn - 1 - l.n_vars())
        };
        Some((name, self.state[idx]))
    }

    /// Advances every controller ODE by one RK4 step of `dt_s`, inputs held over the step.
    pub fn step(&mut self, dt_s: f64, inputs: &ControllerInputs<'_>) {
        debug_assert_eq!(inputs.sensors.len(), self.layout.n_osc);
        self.remember_outputs();
        let mut k = std::mem::take(&mut self.k);
        let mut tmp = std::mem::take(&mut self.tmp);
        let mut state = std::mem::take(&mut self.state);
        // The phase-lock matrix p is advanced by the same RK4 step, but without materialising its
        // stage values: each stage's dp/dt is the masked outer product r ⊗ dev, so a stage value
        // p + h·(r ⊗ dev) acts on a vector z as p·z + h·r·(dev·z) (own blocks excluded).
        let fast = self.layout.learn + 1 + self.layout.n_vars();
        let (state_fast, p_base) = state.split_at_mut(fast);
        self.rhs(state_fast, p_base, 0, 0.0, inputs, &mut k[0][..fast]);
        for stage in 1..4 {
            let h = if stage == 3 { dt_s } else { 0.5 * dt_s };
            let (done, rest) = k.split_at_mut(stage);
            for ((t, s), d) in tmp[..fast]
                .iter_mut()
                .zip(state_fast.iter())
                .zip(done[stage - 1][..fast].iter())
            {
                *t = s + h * d;
            }
            self.rhs(&tmp[..fast], p_base, stage, h, inputs, &mut rest[0][..fast]);
        }
        let w = dt_s / 6.0;
        let [k0, k1, k2, k3] = &k;
        for ((((s, a), b), c), d) in state_fast
            .iter_mut()
            .zip(k0.iter())
            .zip(k1.iter())
            .zip(k2.iter())
            .zip(k3.iter())
        {
            *s += w * (a + 2.0 * (b + c) + d);
        }
        if self.p_moves.iter().any(|&m| m) {
            let nv = self.layout.n_vars();
            let weights = [w, 2.0 * w, 2.0 * w, w];
            let all_move = self.p_moves.iter().all(|&m| m);
            if all_move {
                // One pass over p, the four stages added to each entry in stage order (the same
                // sums as the loop below).
                let r: [&[f64]; 4] = std::array::from_fn(|st| &self.r_stage[st][..]);
                let dev: [&[f64]; 4] = std::array::from_fn(|st| &self.dev_stage[st][..]);
                learning::add_rank_one_stages(&mut p_base[..nv * nv], nv, weights, r, dev);
            }
            for a in 0..nv {
                let own = 2 * (a / 2);
                let row = &mut p_base[a * nv..(a + 1) * nv];
                if !all_move {
                    for (st, weight) in weights.iter().enumerate() {
                        if !self.p_moves[st] {
                            continue;
                        }
                        let ra = weight * self.r_stage[st][a];
                        for (pb, db) in row.iter_mut().zip(self.dev_stage[st].iter()) {
                            *pb += ra * db;
                        }
                    }
                }
                // Entries inside the oscillator's own block stay exactly zero.
                row[own] = 0.0;
                row[own + 1] = 0.0;
            }
        }
        self.state = state;
        self.k = k;
        self.tmp = tmp;
        let l = self.layout;
        let p = &self.params;
        self.state[l.eval + 2] = self.state[l.eval + 2].max(p.e_d_floor_mps);
        self.state[l.eval + 3] = if p.search {
            let mu = self.state[l.eval + 3].clamp(0.0, p.mu_c);
            // The literal reading of "μ was set to zero when it fell below a small threshold".
            if p.mu_zero_rule == MuZeroRule::Reset && mu < p.mu_threshold {
                0.0
            } else {
                mu
            }
        } else {
            p.mu_fixed
        };
        // η and μ decay exponentially toward 0 while a gait holds; below these floors they are
        // set to exactly 0 so that the arithmetic never enters the (very slow) subnormal range.
        // The effect on the coupling gain g = α(1 − η) is below 1e−12.
        let eta = self.state[l.learn].clamp(0.0, 1.0);
        self.state[l.learn] = if eta < 1e-12 { 0.0 } else { eta };
        if self.state[l.eval + 3] < 1e-30 {
            self.state[l.eval + 3] = 0.0;
        }
    }

    /// p_stage·z into `self.pz_buf`, where p_stage = p + h·(r ⊗ dev) of stage `stage − 1` (masked).
    fn p_stage_times(&mut self, p_base: &[f64], stage: usize, h: f64, z: &[f64]) {
        learning::mat_vec(p_base, z, &mut self.pz_buf);
        self.p_stage_correct(stage, h, z, false);
    }

    /// [`Self::p_stage_times`] of `z` into `self.pz_buf` and of `z2` into `self.pz2_buf`, with
    /// one pass over p (the same sums, bit for bit).
    fn p_stage_times2(&mut self, p_base: &[f64], stage: usize, h: f64, z: &[f64], z2: &[f64]) {
        learning::mat_vec2(p_base, z, z2, &mut self.pz_buf, &mut self.pz2_buf);
        self.p_stage_correct(stage, h, z, false);
        self.p_stage_correct(stage, h, z2, true);
    }

    /// Adds stage `stage − 1`'s masked h·r·(dev·z) to p·z (in `pz2_buf` if `second`).
    fn p_stage_correct(&mut self, stage: usize, h: f64, z: &[f64], second: bool) {
        if stage > 0 && self.p_moves[stage - 1] {
            let (r, w) = (&self.r_stage[stage - 1], &self.dev_stage[stage - 1]);
            let out = if second {
                &mut self.pz2_buf
            } else {
                &mut self.pz_buf
            };
            let wz = learning::dot(w, z);
            // Both rows of an oscillator's block share its own two variables, so their masked
            // product is one number per oscillator.
            for (((pz, r), w), z) in out
                .chunks_exact_mut(2)
                .zip(r.chunks_exact(2))
                .zip(w.chunks_exact(2))
                .zip(z.chunks_exact(2))
            {
                let masked = wz - w[0] * z[0] - w[1] * z[1];
                pz[0] += h * r[0] * masked;
                pz[1] += h * r[1] * masked;
            }
        }
    }

    /// The time derivative of every block but p at `y` (stage `stage` of RK4, whose p is
    /// `p_base` plus `h` times the previous stage's slope); records this stage's slope of p.
    fn rhs(
        &mut self,
        y: &[f64],
        p_base: &[f64],
        stage: usize,
        h: f64,
        inputs: &ControllerInputs<'_>,
        out: &mut [f64],
    ) {
        let l = self.layout;
        let p = self.params.clone();
        let p = &p;
        let d = self.derived;
        let nv = l.n_vars();
        let mu = y[l.eval + 3];
        let mu_eff = mu_effective(mu, p.mu_threshold);
        let eta = y[l.learn];
        let (g, gamma) = if p.learning {
            (d.alpha * (1.0 - eta), eta / d.tau_e_s)
        } else {
            (0.0, 0.0)
        };
        let vars = &y[..nv];
        // The deviations from the running means, first: while η is between 0 and 1 both p·x
        // (the couplings) and p·dev (p's slope) are needed, and one pass over p makes both.
        let (need_f, need_r) = (p.learning && g != 0.0, p.learning && gamma != 0.0);
        let mut dev = std::mem::take(&mut self.dev_stage[stage]);
        if p.learning {
            let means = &y[l.learn + 1..l.learn + 1 + nv];
            for a in 0..nv {
                dev[a] = vars[a] - means[a];
            }
        }
        match (need_f, need_r) {
            (true, true) => self.p_stage_times2(p_base, stage, h, vars, &dev),
            (true, false) => self.p_stage_times(p_base, stage, h, vars),
            _ => {}
        }
        if need_f {
            for (f, pz) in self.f_buf.iter_mut().zip(self.pz_buf.iter()) {
                *f = g * pz;
            }
        } else {
            self.f_buf.iter_mut().for_each(|f| *f = 0.0);
        }
        // Motor units and their SAMs.
        for i in 0..l.n_osc {
            let side = i % 2;
            let partner = i ^ 1;
            let s = inputs.sensors[i];
            let sam_y = &y[l.sam + SAM_STATE_LEN * i..l.sam + SAM_STATE_LEN * (i + 1)];
            let h = if p.sam {
                sam::adapted(sam_y, s)
            } else {
                p.fixed_sensor_gain * s
            };
            let z = if side == 0 { bvp::Z2 - mu_eff } else { bvp::Z2 };
            let (dx, dy) = bvp::rhs(
                self.form,
                y[2 * i],
                y[2 * i + 1],
                z,
                h,
                self.f_buf[2 * i],
                self.f_buf[2 * i + 1],
            );
            // τ·ẋ', τ·ẏ' here; the divisions by τ follow in one pass (below).
            out[2 * i] = dx;
            out[2 * i + 1] = dy;
            let sam_out = &mut out[l.sam + SAM_STATE_LEN * i..l.sam + SAM_STATE_LEN * (i + 1)];
            if p.sam {
                let n_ref = match self.form {
                    // n_l = −n_r = x_r − x_l (A.11–A.12).
                    BvpForm::Swimmer => y[2 * partner] - y[2 * i],
                    // n_l = x_r, n_r = x_l.
                    BvpForm::Quadruped => y[2 * partner],
                };
                sam::rhs(sam_y, s, n_ref, h, sam_out);
            } else {
                sam_out.iter_mut().for_each(|v| *v = 0.0);
            }
        }
        // The divisions by the time constants as contiguous passes, which compile to two-lane
        // divides: the same quotients, half the divider's time (it dominates this function).
        for v in &mut out[..nv] {
            *v /= d.tau_s;
        }
        if p.sam {
            for v in &mut out[l.sam..l.sam + SAM_STATE_LEN * l.n_osc] {
                *v /= d.tau_h_s;
            }
        }
        // Evaluation and feedback bifurcation.
        let e = libm::hypot(y[l.eval], y[l.eval + 1]);
        let e_d = y[l.eval + 2];
        out[l.eval] = (inputs.velocity_mps[0] - y[l.eval]) / d.tau_e_s;
        out[l.eval + 1] = (inputs.velocity_mps[1] - y[l.eval + 1]) / d.tau_e_s;
        out[l.eval + 2] = (e - e_d) / d.tau_d_s;
        out[l.eval + 3] = if p.search {
            (p.mu_c * g_sigmoid(performance_ratio(e, e_d)) - mu) / d.tau_mu_s
        } else {
            0.0
        };
        // Learning: η and the running means here; p's slope r ⊗ dev is recorded for `step`.
        let learn_out = &mut out[l.learn..];
        self.p_moves[stage] = false;
        if p.learning {
            let target = if mu > p.mu_threshold { 1.0 } else { 0.0 };
            learn_out[0] = (target - eta) / d.tau_eta_s;
            for (o, dv) in learn_out[1..1 + nv].iter_mut().zip(dev.iter()) {
                *o = dv / d.tau_e_s;
            }
            if need_r {
                // p·dev: made beside p·x above, or alone here.
                let p_dev = if need_f {
                    &self.pz2_buf
                } else {
                    self.p_stage_times(p_base, stage, h, &dev);
                    &self.pz_buf
                };
                let r = &mut self.r_stage[stage];
                for a in 0..nv {
                    r[a] = gamma * (dev[a] - p_dev[a]);
                }
                self.p_moves[stage] = true;
            }
        } else {
            learn_out.iter_mut().for_each(|v| *v = 0.0);
        }
        self.dev_stage[stage] = dev;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_chacha::ChaCha8Rng;
    use rand_core::SeedableRng;

    fn controller(params: &ControllerParams) -> Controller {
        Controller::new(
            params,
            BvpForm::Swimmer,
            4,
            &mut ChaCha8Rng::seed_from_u64(1),
        )
    }

    #[test]
    fn mu_rises_below_e_d_and_returns_to_zero_at_or_above_it() {
        let p = ControllerParams {
            learning: false,
            ..ControllerParams::swimmer()
        };
        let mut c = controller(&p);
        let sensors = [0.0; 8];
        let steps_per_cycle = (p.cycle_s() / 0.0025) as usize;
        // Standing still: E = 0 < E_d, so μ climbs toward μ_c·G(0).
        for _ in 0..3 * steps_per_cycle {
            c.step(
                0.0025,
                &ControllerInputs {
                    sensors: &sensors,
                    velocity_mps: [0.0, 0.0],
                },
            );
        }
        assert!(c.mu() > 0.9 * p.mu_c * 0.99966, "μ = {}", c.mu());
        assert!(c.mu_eff() > 0.0);
        // Moving at 0.2 m/s, far above E_d: once E ≥ E_d, G = 0 and μ decays to 0.
        let mut crossed = None;
        for i in 0..40 * steps_per_cycle {
            c.step(
                0.0025,
                &ControllerInputs {
                    sensors: &sensors,
                    velocity_mps: [0.2, 0.0],
                },
            );
            if crossed.is_none() && c.e() >= c.e_d() {
                crossed = Some(i);
            }
        }
        assert!(crossed.is_some(), "E never reached E_d");
        assert!(c.e() >= c.e_d());
        assert_eq!(c.mu_eff(), 0.0, "μ = {}", c.mu());
    }

    /// Runs `c` at `speed` m/s for `cycles` cycles; returns the largest μ seen.
    fn cruise(c: &mut Controller, speed: f64, cycles: f64) -> f64 {
        let sensors = vec![0.0; c.n_osc()];
        let mut mu_max: f64 = 0.0;
        for _ in 0..(cycles * c.params().cycle_s() / 0.0025) as usize {
            c.step(
                0.0025,
                &ControllerInputs {
                    sensors: &sensors,
                    velocity_mps: [speed, 0.0],
                },
            );
            mu_max = mu_max.max(c.mu_eff());
        }
        mu_max
    }

    #[test]
    fn quadruped_threshold_tolerates_small_slowdowns_but_not_large_ones() {
        // Speed up from 0.02 to 0.03 m/s and cruise until E_d has caught up from below and
        // μ = 0, then slow down by a step.
        let settled = |p: &ControllerParams| {
            let mut c = controller(p);
            cruise(&mut c, 0.02, 100.0);
            cruise(&mut c, 0.03, 200.0);
            assert_eq!(c.mu_eff(), 0.0);
            assert!(
                (c.e_d() / c.e() - 1.0).abs() < 1e-3,
                "E_d {} E {}",
                c.e_d(),
                c.e()
            );
            c
        };
        let quad = ControllerParams {
            learning: false,
            ..ControllerParams::quadruped()
        };
        // 5 % slower: E/E_d dips to ≈ 0.95 and recovers as E_d follows; μ never counts.
        let mut c = settled(&quad);
        assert_eq!(cruise(&mut c, 0.0285, 100.0), 0.0);
        // 15 % slower: μ passes the threshold and the search restarts.
        let mut c = settled(&quad);
        assert!(cruise(&mut c, 0.0255, 100.0) > quad.mu_threshold);
        // The swimmer's 1e−4 threshold has no margin: the same 5 % ends its μ = 0.
        let swim = ControllerParams {
            learning: false,
            ..ControllerParams::swimmer()
        };
        let mut c = settled(&swim);
        assert!(cruise(&mut c, 0.0285, 100.0) > 0.0);
    }

    #[test]
    fn reset_rule_keeps_a_settled_gait_until_performance_halves() {
        // Settle at 0.03 m/s, then slow down. Under `reset` μ's state is put back to 0 after every
        // step below the threshold, so it can only leave 0 when one step's increment
        // dt·μ_c·G(E/E_d)/τ_μ exceeds 1e−4, i.e. E/E_d < ≈ 0.43 for the swimmer.
        let settled = |rule: MuZeroRule| {
            let p = ControllerParams {
                learning: false,
                mu_zero_rule: rule,
                ..ControllerParams::swimmer()
            };
            let mut c = controller(&p);
            cruise(&mut c, 0.02, 100.0);
            cruise(&mut c, 0.03, 200.0);
            assert_eq!(c.mu_eff(), 0.0);
            c
        };
        // 15 % and 40 % slower: `effect` restarts the search, `reset` holds μ at exactly 0.
        for slower in [0.0255, 0.018] {
            let mut c = settled(MuZeroRule::Effect);
            assert!(cruise(&mut c, slower, 100.0) > 0.0);
            let mut c = settled(MuZeroRule::Reset);
            assert_eq!(cruise(&mut c, slower, 100.0), 0.0, "speed {slower}");
            assert_eq!(c.mu(), 0.0);
        }
        // Stopping dead: E/E_d falls through 0.43 and `reset` restarts the search too.
        let mut c = settled(MuZeroRule::Reset);
        assert!(cruise(&mut c, 0.0, 100.0) > 0.1);
        // The rule's margin, from the formula: G(E/E_d) > τ_μ·threshold/(dt·μ_c).
        let p = ControllerParams::swimmer();
        let g_needed = p.tau_mu_cycles * p.cycle_s() * p.mu_threshold / (0.0025 * p.mu_c);
        let ratio = (8.0 + (1.0 / g_needed - 1.0).ln()) / 16.0;
        assert!((ratio - 0.434).abs() < 0.005, "{ratio}");
        // The quadruped under `reset`: at 1e−4 μ leaves 0 below E/E_d ≈ 0.52; its `effect`
        // threshold 3e−4 is above one step's largest increment (2.46e−4), so validation refuses it.
        let q = ControllerParams {
            mu_zero_rule: MuZeroRule::Reset,
            ..ControllerParams::quadruped()
        };
        assert!((q.max_mu_step() - 2.46e-4).abs() < 1e-6);
        assert!(q.validate("controller.", BvpForm::Quadruped).is_err());
        let q = ControllerParams {
            mu_threshold: 1e-4,
            ..q
        };
        assert!(q.validate("controller.", BvpForm::Quadruped).is_ok());
    }

    #[test]
    fn eta_switches_couplings_on_when_mu_is_zero() {
        let p = ControllerParams {
            search: false,
            mu_fixed: 0.0,
            ..ControllerParams::swimmer()
        };
        let mut c = controller(&p);
        assert_eq!(c.eta(), 1.0);
        let sensors = [0.0; 8];
        for _ in 0..(5.0 * p.cycle_s() / 0.0025) as usize {
            c.step(
                0.0025,
                &ControllerInputs {
                    sensors: &sensors,
                    velocity_mps: [0.0, 0.0],
                },
            );
        }
        // τ_η = 1 cycle: after 5 cycles η ≈ e^−5.
        assert!((c.eta() - (-5.0f64).exp()).abs() < 2e-3, "η = {}", c.eta());
        // p learned something while η was high, and stays inside its zero own-blocks.
        let p_mat = c.p();
        assert!(p_mat.iter().any(|v| v.abs() > 1e-3));
        assert_eq!(p_mat[1], 0.0);
        assert!(c.first_non_finite().is_none());
    }

    #[test]
    fn sam_off_holds_a_b_at_zero() {
        let p = ControllerParams {
            sam: false,
            ..ControllerParams::swimmer()
        };
        let mut c = controller(&p);
        let sensors = [0.3, -0.3, 0.1, -0.1, 0.0, 0.0, 0.2, -0.2];
        for _ in 0..4000 {
            c.step(
                0.0025,
                &ControllerInputs {
                    sensors: &sensors,
                    velocity_mps: [0.0, 0.0],
                },
            );
        }
        assert_eq!(c.sam_a(0), 0.0);
        assert_eq!(c.sam_b(7), 0.0);
    }

    /// The controller's equations written out as plainly as possible (SPEC §2), p materialised in
    /// the state, for [`reference_step`]: dS/dt at `y` with the inputs held.
    fn reference_rhs(c: &Controller, y: &[f64], inputs: &ControllerInputs<'_>, out: &mut [f64]) {
        let (l, p, d) = (c.layout, &c.params, c.derived);
        let nv = l.n_vars();
        let mu = y[l.eval + 3];
        let eta = y[l.learn];
        let v = &y[..nv];
        let means = &y[l.learn + 1..l.learn + 1 + nv];
        let pm = &y[l.learn + 1 + nv..];
        // Couplings F = g·p·v (g = α(1 − η)) and the learning rate γ = η/τ_E.
        let (g, gamma) = if p.learning {
            (d.alpha * (1.0 - eta), eta / d.tau_e_s)
        } else {
            (0.0, 0.0)
        };
        let mut f = vec![0.0; nv];
        learning::couplings(pm, v, g, &mut f);
        for i in 0..l.n_osc {
            let partner = i ^ 1;
            let s = inputs.sensors[i];
            let sam_y = &y[l.sam + SAM_STATE_LEN * i..l.sam + SAM_STATE_LEN * (i + 1)];
            let h = if p.sam {
                sam::adapted(sam_y, s)
            } else {
                p.fixed_sensor_gain * s
            };
            // z1 = z2 − μ on the l oscillator, z2 on the r one (μ below threshold counts as 0).
            let z = if i % 2 == 0 {
                bvp::Z2 - mu_effective(mu, p.mu_threshold)
            } else {
                bvp::Z2
            };
            let (dx, dy) = bvp::rhs(c.form, y[2 * i], y[2 * i + 1], z, h, f[2 * i], f[2 * i + 1]);
            out[2 * i] = dx / d.tau_s;
            out[2 * i + 1] = dy / d.tau_s;
            let sam_out = &mut out[l.sam + SAM_STATE_LEN * i..l.sam + SAM_STATE_LEN * (i + 1)];
            if p.sam {
                let n_ref = match c.form {
                    BvpForm::Swimmer => y[2 * partner] - y[2 * i],
                    BvpForm::Quadruped => y[2 * partner],
                };
                sam::rhs(sam_y, s, n_ref, h, sam_out);
                for o in sam_out.iter_mut() {
                    *o /= d.tau_h_s;
                }
            } else {
                sam_out.fill(0.0);
            }
        }
        let e = libm::hypot(y[l.eval], y[l.eval + 1]);
        let e_d = y[l.eval + 2];
        out[l.eval] = (inputs.velocity_mps[0] - y[l.eval]) / d.tau_e_s;
        out[l.eval + 1] = (inputs.velocity_mps[1] - y[l.eval + 1]) / d.tau_e_s;
        out[l.eval + 2] = (e - e_d) / d.tau_d_s;
        out[l.eval + 3] = if p.search {
            (p.mu_c * g_sigmoid(performance_ratio(e, e_d)) - mu) / d.tau_mu_s
        } else {
            0.0
        };
        let learn_out = &mut out[l.learn..];
        if p.learning {
            learn_out[0] = ((if mu > p.mu_threshold { 1.0 } else { 0.0 }) - eta) / d.tau_eta_s;
            let dev: Vec<f64> = (0..nv).map(|a| v[a] - means[a]).collect();
            for a in 0..nv {
                learn_out[1 + a] = dev[a] / d.tau_e_s;
            }
            let mut bracket = vec![0.0; nv];
            learning::rhs_p(pm, &dev, gamma, &mut bracket, &mut learn_out[1 + nv..]);
        } else {
            learn_out.fill(0.0);
        }
    }

    /// Classical RK4 on the whole state (p included), then the same bounds as `step`.
    fn reference_step(c: &mut Controller, dt: f64, inputs: &ControllerInputs<'_>) {
        let n = c.state.len();
        let y0 = c.state.clone();
        let mut k: [Vec<f64>; 4] = std::array::from_fn(|_| vec![0.0; n]);
        for stage in 0..4 {
            let h = [0.0, 0.5 * dt, 0.5 * dt, dt][stage];
            let y: Vec<f64> = if stage == 0 {
                y0.clone()
            } else {
                (0..n).map(|j| y0[j] + h * k[stage - 1][j]).collect()
            };
            let mut out = vec![0.0; n];
            reference_rhs(c, &y, inputs, &mut out);
            k[stage] = out;
        }
        for j in 0..n {
            c.state[j] = y0[j] + dt / 6.0 * (k[0][j] + 2.0 * k[1][j] + 2.0 * k[2][j] + k[3][j]);
        }
        let (l, p) = (c.layout, c.params.clone());
        let nv = l.n_vars();
        for a in 0..nv {
            let own = 2 * (a / 2);
            c.state[l.learn + 1 + nv + a * nv + own] = 0.0;
            c.state[l.learn + 1 + nv + a * nv + own + 1] = 0.0;
        }
        c.state[l.eval + 2] = c.state[l.eval + 2].max(p.e_d_floor_mps);
        c.state[l.eval + 3] = if p.search {
            let mu = c.state[l.eval + 3].clamp(0.0, p.mu_c);
            if p.mu_zero_rule == MuZeroRule::Reset && mu < p.mu_threshold {
                0.0
            } else {
                mu
            }
        } else {
            p.mu_fixed
        };
        let eta = c.state[l.learn].clamp(0.0, 1.0);
        c.state[l.learn] = if eta < 1e-12 { 0.0 } else { eta };
        if c.state[l.eval + 3] < 1e-30 {
            c.state[l.eval + 3] = 0.0;
        }
    }

    /// The optimised step (p's stages never materialised, fused sweeps) against the plain RK4 of
    /// the equations: one step from many random states of both forms with learning, coupling,
    /// SAM and search all acting (η strictly between 0 and 1), and 4000 steps of a closed loop
    /// fed by a body-like sensor signal. Differences are rounding only (summation order).
    #[test]
    fn optimised_rk4_equals_the_reference_equations_rk4() {
        let mut rng = ChaCha8Rng::seed_from_u64(42);
        let mut uniform = |lo: f64, hi: f64| {
            lo + (hi - lo) * ((rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
        };
        for (form, params, units) in [
            (BvpForm::Swimmer, ControllerParams::swimmer(), 4),
            (BvpForm::Quadruped, ControllerParams::quadruped(), 8),
        ] {
            for trial in 0..20 {
                let mut c =
                    Controller::new(&params, form, units, &mut ChaCha8Rng::seed_from_u64(trial));
                let l = c.layout;
                let nv = l.n_vars();
                for j in 0..l.len {
                    c.state[j] = uniform(-1.0, 1.0);
                }
                for i in 0..l.n_osc {
                    let b = l.sam + SAM_STATE_LEN * i;
                    c.state[b + SamState::N_MS] = uniform(0.0, 1.0);
                    c.state[b + SamState::H_MS] = uniform(0.0, 1.0);
                }
                c.state[l.eval + 2] = uniform(0.01, 0.1);
                c.state[l.eval + 3] = uniform(0.0, params.mu_c);
                c.state[l.learn] = uniform(0.05, 0.95);
                for a in 0..nv {
                    let own = 2 * (a / 2);
                    c.state[l.learn + 1 + nv + a * nv + own] = 0.0;
                    c.state[l.learn + 1 + nv + a * nv + own + 1] = 0.0;
                }
                let sensors: Vec<f64> = (0..l.n_osc).map(|_| uniform(-0.5, 0.5)).collect();
                let inputs = ControllerInputs {
                    sensors: &sensors,
                    velocity_mps: [uniform(-0.1, 0.1), uniform(-0.1, 0.1)],
                };
                let mut r = c.clone();
                c.step(0.0025, &inputs);
                reference_step(&mut r, 0.0025, &inputs);
                for j in 0..l.len {
                    let (a, b) = (c.state[j], r.state[j]);
                    assert!(
                        (a - b).abs() <= 1e-13 * (1.0 + b.abs()),
                        "{form:?} trial {trial}: state[{j}] optimised {a:e}, reference {b:e}"
                    );
                }
            }
        }
        // A closed loop: 4000 steps, learning on from the start, sensors following the
        // oscillators as a passive fin would (s = 0.3·(x_r − x_l)), body speed from their mean.
        let params = ControllerParams::swimmer();
        let mut c = Controller::new(
            &params,
            BvpForm::Swimmer,
            4,
            &mut ChaCha8Rng::seed_from_u64(7),
        );
        let mut r = c.clone();
        let mut worst: f64 = 0.0;
        for _ in 0..4000 {
            let feed = |c: &Controller| -> (Vec<f64>, [f64; 2]) {
                let s: Vec<f64> = (0..8)
                    .map(|i| 0.3 * (c.x_out(i ^ 1) - c.x_out(i)))
                    .collect();
                let v = 0.02 * (c.x_out(0) + c.x_out(2)).abs();
                (s, [v, 0.0])
            };
            let (s, v) = feed(&c);
            let (sr, vr) = feed(&r);
            c.step(
                0.0025,
                &ControllerInputs {
                    sensors: &s,
                    velocity_mps: v,
                },
            );
            reference_step(
                &mut r,
                0.0025,
                &ControllerInputs {
                    sensors: &sr,
                    velocity_mps: vr,
                },
            );
            for j in 0..c.state.len() {
                worst = worst.max((c.state[j] - r.state[j]).abs() / (1.0 + r.state[j].abs()));
            }
        }
        assert!(
            worst < 1e-9,
            "largest relative difference over 4000 steps: {worst:e}"
        );
        assert!(
            c.eta() < 1.0 && c.p().iter().any(|&x| x != 0.0),
            "learning acted"
        );
    }

    /// The controller's own RK4 at k·dt (`controller.update_every_steps`) converges on the
    /// dt solution as h⁴: over three cycles of the quadruped's oscillators with SAM, learning
    /// (η falling, so p moves and then couples) and the inputs held, the largest difference of
    /// any oscillator variable from dt's grows ≈ 2⁴× with each doubling of the step, and stays
    /// below 1e−5 at 4·dt.
    #[test]
    fn rk4_at_k_dt_converges_on_the_dt_solution() {
        let p = ControllerParams {
            search: false,
            mu_fixed: 0.0,
            tau_eta_cycles: 0.5,
            ..ControllerParams::quadruped()
        };
        let run = |k: usize| {
            let mut c =
                Controller::new(&p, BvpForm::Quadruped, 8, &mut ChaCha8Rng::seed_from_u64(3));
            let sensors: Vec<f64> = (0..16).map(|i| 0.05 * i as f64 - 0.4).collect();
            // A multiple of 8, so that every k runs to the same time.
            let steps = 8 * ((3.0 * p.cycle_s() / 0.0025) as usize / 8);
            for _ in 0..steps / k {
                c.step(
                    k as f64 * 0.0025,
                    &ControllerInputs {
                        sensors: &sensors,
                        velocity_mps: [0.01, 0.0],
                    },
                );
            }
            assert!(c.eta() < 0.01 && c.p().iter().any(|&x| x != 0.0));
            c
        };
        let fine = run(1);
        let err = |k| {
            let c = run(k);
            (0..fine.n_osc())
                .map(|i| {
                    (c.x_out(i) - fine.x_out(i))
                        .abs()
                        .max((c.y_out(i) - fine.y_out(i)).abs())
                })
                .fold(0.0f64, f64::max)
        };
        let (e2, e4, e8) = (err(2), err(4), err(8));
        // Measured: 3.4e-8, 5.4e-7, 8.5e-6 at k = 2, 4, 8 (ratios 15.6, 15.9).
        assert!(e4 < 1e-5, "k = 4: {e4:e}");
        // Fourth order: doubling the step multiplies the error by ≈ 2⁴ (15/1 against 2⁴ − 1
        // when measured from the dt solution rather than the exact one).
        let (r42, r84) = (e4 / e2, e8 / e4);
        assert!(
            (8.0..32.0).contains(&r42),
            "e2 {e2:e}, e4 {e4:e}, ratio {r42}"
        );
        assert!(
            (8.0..32.0).contains(&r84),
            "e4 {e4:e}, e8 {e8:e}, ratio {r84}"
        );
    }
}
