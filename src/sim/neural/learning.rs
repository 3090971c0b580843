//! Oscillator learning (eq. 3.11–3.14, A.1–A.6): the phase-lock matrix p and the learned couplings.
//!
//! The 2M neural variables are numbered a = 2i + j (oscillator i, j = 0 for x', 1 for y').
//! Fᵃ = g Σ_b p_ab v_b over the variables b of the *other* oscillators, and
//! dp_ab/dt = γ [(v_a − v̄_a) − Σ_c p_ac (v_c − v̄_c)] (v_b − v̄_b): each row of p is a running
//! least-squares prediction of one variable from all the others, so once learning stops and the
//! coupling switches on, each oscillator is pulled toward the pattern that was current while it
//! learned. g = α(1 − η), γ = β·η; the switch η follows τ_η dη/dt = −η + D(μ − μ_threshold).
//! Entries of p inside one oscillator's own 2×2 block stay zero.

/// α = sqrt(δ² + ε²): the full-on coupling gain.
pub fn alpha_gain() -> f64 {
    (super::bvp::DELTA * super::bvp::DELTA + super::bvp::EPSILON * super::bvp::EPSILON).sqrt()
}

/// The four partial sums of one row through memory as two 16-byte halves (`black_box`), the way
/// the products' loop holds them: otherwise the vectoriser pairs the same lane of two rows to make
/// the final folds vertical and pays shuffles on every load of the loop, or folds from a load that
/// straddles two stores, which cannot be forwarded and stalls. The values are unchanged.
#[inline(always)]
fn halves(acc: [f64; 4]) -> [f64; 4] {
    let [a0, a1] = std::hint::black_box([acc[0], acc[1]]);
    let [a2, a3] = std::hint::black_box([acc[2], acc[3]]);
    [a0, a1, a2, a3]
}

/// Dot product with four running partial sums (a fixed order, so still deterministic), which lets
/// the compiler use SIMD where a single running sum would force strictly sequential adds.
#[inline]
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0f64; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            acc[k] += x[k] * y[k];
        }
    }
    let mut tail = 0.0;
    for (x, y) in ra.iter().zip(rb.iter()) {
        tail += x * y;
    }
    let acc = halves(acc);
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// p·v into `out` for row-major n×n `p` (n = `v.len()`), four rows at a time. Each row's sum is
/// formed in exactly [`dot`]'s order, so every entry is bit-identical to `dot(row, v)`; the four
/// rows' sixteen independent partial sums only let the CPU overlap what one row would do in
/// sequence (the product is latency-bound row by row).
#[inline]
pub fn mat_vec(p: &[f64], v: &[f64], out: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: the CPU has AVX (checked just above).
        #[allow(unsafe_code)]
        unsafe {
            avx::mat_vec(p, v, out)
        };
        return;
    }
    mat_vec_any(p, v, out);
}

/// [`mat_vec`] for any CPU: the sums [`mat_vec`] forms, in its order, whatever the instruction
/// set compiles it (no fused multiply–add: Rust never contracts `a * b + c`).
#[inline(always)]
fn mat_vec_any(p: &[f64], v: &[f64], out: &mut [f64]) {
    let n = v.len();
    let body = n - n % 4;
    let mut a = 0;
    while a + 4 <= n.min(out.len()) {
        let rows: [&[f64]; 4] = std::array::from_fn(|r| &p[(a + r) * n..(a + r + 1) * n]);
        let mut acc = [[0.0f64; 4]; 4];
        // Fixed-size chunks: no bounds checks inside the loop, so it vectorises.
        let chunks = v
            .chunks_exact(4)
            .zip(rows[0].chunks_exact(4))
            .zip(rows[1].chunks_exact(4))
            .zip(rows[2].chunks_exact(4))
            .zip(rows[3].chunks_exact(4));
        for ((((vv, x0), x1), x2), x3) in chunks {
            for (acc, x) in acc.iter_mut().zip([x0, x1, x2, x3]) {
                for k in 0..4 {
                    acc[k] += x[k] * vv[k];
                }
            }
        }
        // Through memory once per four rows, as in `mat_vec2` (lanes k, k + 1 of one sum share a
        // register in the loop).
        let acc = acc.map(halves);
        for (r, (row, acc)) in rows.iter().zip(acc.iter()).enumerate() {
            let mut tail = 0.0;
            for (x, y) in row[body..].iter().zip(v[body..].iter()) {
                tail += x * y;
            }
            out[a + r] = (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail;
        }
        a += 4;
    }
    for (r, o) in out.iter_mut().enumerate().take(n).skip(a) {
        *o = dot(&p[r * n..(r + 1) * n], v);
    }
}

/// p·v into `out_v` and p·w into `out_w` in one pass over `p` (two rows at a time): every entry is formed in exactly [`dot`]'s order, so each is bit-identical to
/// `mat_vec`'s; reading each row once for both vectors halves the passes over p.
#[inline]
pub fn mat_vec2(p: &[f64], v: &[f64], w: &[f64], out_v: &mut [f64], out_w: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: the CPU has AVX (checked just above).
        #[allow(unsafe_code)]
        unsafe {
            avx::mat_vec2(p, v, w, out_v, out_w)
        };
        return;
    }
    mat_vec2_any(p, v, w, out_v, out_w);
}

/// [`mat_vec2`] for any CPU (see [`mat_vec_any`]).
#[inline(always)]
fn mat_vec2_any(p: &[f64], v: &[f64], w: &[f64], out_v: &mut [f64], out_w: &mut [f64]) {
    let n = v.len();
    let body = n - n % 4;
    let m = n.min(out_v.len()).min(out_w.len());
    let mut a = 0;
    // Two rows at a time: 2 rows × 2 vectors × 4 lanes of partial sums still fit the registers.
    while a + 2 <= m {
        let rows: [&[f64]; 2] = std::array::from_fn(|r| &p[(a + r) * n..(a + r + 1) * n]);
        let mut acc_v = [[0.0f64; 4]; 2];
        let mut acc_w = [[0.0f64; 4]; 2];
        let chunks = v
            .chunks_exact(4)
            .zip(w.chunks_exact(4))
            .zip(rows[0].chunks_exact(4))
            .zip(rows[1].chunks_exact(4));
        for (((vv, ww), x0), x1) in chunks {
            for ((av, aw), x) in acc_v.iter_mut().zip(acc_w.iter_mut()).zip([x0, x1]) {
                for k in 0..4 {
                    av[k] += x[k] * vv[k];
                    aw[k] += x[k] * ww[k];
                }
            }
        }
        // Through memory once per row pair: otherwise the vectoriser pairs the same lane of two
        // sums (to make the final reduction vertical) and pays shuffles on every load in the loop;
        // stored as laid out, lanes k and k + 1 of one sum share a register.
        // Through memory as the loop holds them (see `halves`).
        let acc_v = acc_v.map(halves);
        let acc_w = acc_w.map(halves);
        for (r, row) in rows.iter().enumerate() {
            let (mut tail_v, mut tail_w) = (0.0, 0.0);
            for ((x, y), z) in row[body..]
                .iter()
                .zip(v[body..].iter())
                .zip(w[body..].iter())
            {
                tail_v += x * y;
                tail_w += x * z;
            }
            let (av, aw) = (&acc_v[r], &acc_w[r]);
            out_v[a + r] = (av[0] + av[1]) + (av[2] + av[3]) + tail_v;
            out_w[a + r] = (aw[0] + aw[1]) + (aw[2] + aw[3]) + tail_w;
        }
        a += 2;
    }
    for r in a..m {
        out_v[r] = dot(&p[r * n..(r + 1) * n], v);
        out_w[r] = dot(&p[r * n..(r + 1) * n], w);
    }
}

/// p += Σ_st (w_st r_st) ⊗ dev_st for row-major nv × nv `p`, the four stages added to each entry
/// in stage order (RK4's update of p from its stage slopes, each the outer product of a row
/// factor and the deviations); the own blocks are the caller's to clear.
#[inline]
pub fn add_rank_one_stages(
    p: &mut [f64],
    nv: usize,
    weights: [f64; 4],
    r: [&[f64]; 4],
    dev: [&[f64]; 4],
) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: the CPU has AVX (checked just above).
        #[allow(unsafe_code)]
        unsafe {
            avx::add_rank_one_stages(p, nv, weights, r, dev)
        };
        return;
    }
    add_rank_one_stages_any(p, nv, weights, r, dev);
}

/// [`add_rank_one_stages`] for any CPU (see [`mat_vec_any`]).
#[inline(always)]
fn add_rank_one_stages_any(
    p: &mut [f64],
    nv: usize,
    weights: [f64; 4],
    r: [&[f64]; 4],
    dev: [&[f64]; 4],
) {
    let [d0, d1, d2, d3] = dev;
    for (a, row) in p.chunks_exact_mut(nv).enumerate() {
        let ra: [f64; 4] = std::array::from_fn(|st| weights[st] * r[st][a]);
        for ((((pb, x0), x1), x2), x3) in row
            .iter_mut()
            .zip(d0.iter())
            .zip(d1.iter())
            .zip(d2.iter())
            .zip(d3.iter())
        {
            // In a local, so the entry is stored once, not after every add.
            let mut e = *pb;
            e += ra[0] * x0;
            e += ra[1] * x1;
            e += ra[2] * x2;
            e += ra[3] * x3;
            *pb = e;
        }
    }
}

/// The products compiled for CPUs with AVX, chosen at run time: four lanes of f64 in one
/// register instead of two. Each lane's partial sum takes the same products in the same order
/// as on any other CPU, so the results are the same bits (unit-tested against [`dot`]).
#[cfg(target_arch = "x86_64")]
#[allow(unsafe_code)]
mod avx {
    use std::arch::x86_64::{
        __m256d, _mm256_add_pd, _mm256_loadu_pd, _mm256_mul_pd, _mm256_setzero_pd, _mm256_storeu_pd,
    };

    /// Row `r`'s sum from its four lane sums and the tail, in [`super::dot`]'s order.
    #[inline(always)]
    unsafe fn fold(acc: __m256d, row: &[f64], v: &[f64], body: usize) -> f64 {
        let mut a = [0.0f64; 4];
        _mm256_storeu_pd(a.as_mut_ptr(), acc);
        let mut tail = 0.0;
        for (x, y) in row[body..].iter().zip(v[body..].iter()) {
            tail += x * y;
        }
        (a[0] + a[1]) + (a[2] + a[3]) + tail
    }

    /// [`super::add_rank_one_stages`] with AVX.
    ///
    /// # Safety
    /// The CPU must have AVX.
    #[target_feature(enable = "avx")]
    pub unsafe fn add_rank_one_stages(
        p: &mut [f64],
        nv: usize,
        weights: [f64; 4],
        r: [&[f64]; 4],
        dev: [&[f64]; 4],
    ) {
        super::add_rank_one_stages_any(p, nv, weights, r, dev)
    }

    /// [`super::mat_vec`] with AVX: four rows at a time, each row's four lane sums in one register.
    ///
    /// # Safety
    /// The CPU must have AVX.
    #[target_feature(enable = "avx")]
    pub unsafe fn mat_vec(p: &[f64], v: &[f64], out: &mut [f64]) {
        let n = v.len();
        let body = n - n % 4;
        let m = n.min(out.len());
        assert!(p.len() >= m * n);
        let mut a = 0;
        while a + 4 <= m {
            let rows: [&[f64]; 4] = std::array::from_fn(|r| &p[(a + r) * n..(a + r + 1) * n]);
            let mut acc = [_mm256_setzero_pd(); 4];
            let mut k = 0;
            while k < body {
                let vv = _mm256_loadu_pd(v.as_ptr().add(k));
                for r in 0..4 {
                    let x = _mm256_loadu_pd(rows[r].as_ptr().add(k));
                    acc[r] = _mm256_add_pd(acc[r], _mm256_mul_pd(x, vv));
                }
                k += 4;
            }
            for r in 0..4 {
                out[a + r] = fold(acc[r], rows[r], v, body);
            }
            a += 4;
        }
        for r in a..m {
            out[r] = super::dot(&p[r * n..(r + 1) * n], v);
        }
    }

    /// [`super::mat_vec2`] with AVX: four rows at a time against both vectors.
    ///
    /// # Safety
    /// The CPU must have AVX.
    #[target_feature(enable = "avx")]
    pub unsafe fn mat_vec2(p: &[f64], v: &[f64], w: &[f64], out_v: &mut [f64], out_w: &mut [f64]) {
        let n = v.len();
        let body = n - n % 4;
        let m = n.min(out_v.len()).min(out_w.len());
        assert!(p.len() >= m * n && w.len() >= n);
        let mut a = 0;
        while a + 4 <= m {
            let rows: [&[f64]; 4] = std::array::from_fn(|r| &p[(a + r) * n..(a + r + 1) * n]);
            let mut acc_v = [_mm256_setzero_pd(); 4];
            let mut acc_w = [_mm256_setzero_pd(); 4];
            let mut k = 0;
            while k < body {
                let vv = _mm256_loadu_pd(v.as_ptr().add(k));
                let ww = _mm256_loadu_pd(w.as_ptr().add(k));
                for r in 0..4 {
                    let x = _mm256_loadu_pd(rows[r].as_ptr().add(k));
                    acc_v[r] = _mm256_add_pd(acc_v[r], _mm256_mul_pd(x, vv));
                    acc_w[r] = _mm256_add_pd(acc_w[r], _mm256_mul_pd(x, ww));
                }
                k += 4;
            }
            for r in 0..4 {
                out_v[a + r] = fold(acc_v[r], rows[r], v, body);
                out_w[a + r] = fold(acc_w[r], rows[r], w, body);
            }
            a += 4;
        }
        for r in a..m {
            out_v[r] = super::dot(&p[r * n..(r + 1) * n], v);
            out_w[r] = super::dot(&p[r * n..(r + 1) * n], w);
        }
    }
}

/// Writes the learned couplings F = g·p·v into `f_out` (`p` is row-major n×n, n = `v.len()`).
#[inline]
pub fn couplings(p: &[f64], v: &[f64], g: f64, f_out: &mut [f64]) {
    let n = v.len();
    for (a, f) in f_out.iter_mut().enumerate().take(n) {
        *f = g * dot(&p[a * n..(a + 1) * n], v);
    }
}

/// Writes dp/dt into `dp_out` given the deviations `dev` = v − v̄ and the learning rate γ.
/// `bracket` is scratch of length n.
#[inline]
pub fn rhs_p(p: &[f64], dev: &[f64], gamma: f64, bracket: &mut [f64], dp_out: &mut [f64]) {
    let n = dev.len();
    for a in 0..n {
        let pred = dot(&p[a * n..(a + 1) * n], dev);
        bracket[a] = gamma * (dev[a] - pred);
    }
    for a in 0..n {
        let own = 2 * (a / 2);
        let row = &mut dp_out[a * n..(a + 1) * n];
        let ba = bracket[a];
        for (d, db) in row.iter_mut().zip(dev.iter()) {
            *d = ba * db;
        }
        row[own] = 0.0;
        row[own + 1] = 0.0;
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn mat_vec_is_bit_identical_to_row_dots() {
        // Sizes with and without a remainder, and fewer rows than four.
        for n in [1usize, 3, 4, 7, 16, 32, 33] {
            let p: Vec<f64> = (0..n * n)
                .map(|i| ((i as f64) * 0.7311).sin() * 1e3f64.powf(((i % 5) as f64) - 2.0))
                .collect();
            let v: Vec<f64> = (0..n).map(|i| ((i as f64) * 1.37).cos()).collect();
            let mut out = vec![0.0; n];
            mat_vec(&p, &v, &mut out);
            for (a, o) in out.iter().enumerate() {
                let want = dot(&p[a * n..(a + 1) * n], &v);
                assert_eq!(o.to_bits(), want.to_bits(), "n {n} row {a}");
            }
        }
    }

    #[test]
    fn mat_vec2_and_the_cpu_specific_products_are_bit_identical_to_the_portable_ones() {
        // The dispatching products (AVX where this CPU has it) against the portable code the
        // web build runs, and mat_vec2 against row dots, at sizes with and without a remainder
        // and with fewer rows than one block (72: the hexapod's 36 oscillators).
        for n in [1usize, 2, 3, 4, 5, 7, 8, 16, 33, 72] {
            let p: Vec<f64> = (0..n * n)
                .map(|i| ((i as f64) * 0.7311).sin() * 1e3f64.powf(((i % 5) as f64) - 2.0))
                .collect();
            let v: Vec<f64> = (0..n).map(|i| ((i as f64) * 1.37).cos()).collect();
            let w: Vec<f64> = (0..n).map(|i| ((i as f64) * 0.291).sin() * 1e-3).collect();
            let (mut a, mut b, mut c, mut d) =
                (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
            mat_vec(&p, &v, &mut a);
            mat_vec_any(&p, &v, &mut b);
            let bits = |x: &[f64]| x.iter().map(|e| e.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&a), bits(&b), "mat_vec n {n}");
            mat_vec2(&p, &v, &w, &mut a, &mut c);
            mat_vec2_any(&p, &v, &w, &mut b, &mut d);
            assert_eq!(bits(&a), bits(&b), "mat_vec2 (v) n {n}");
            assert_eq!(bits(&c), bits(&d), "mat_vec2 (w) n {n}");
            for r in 0..n {
                let row = &p[r * n..(r + 1) * n];
                assert_eq!(a[r].to_bits(), dot(row, &v).to_bits(), "n {n} row {r}");
                assert_eq!(c[r].to_bits(), dot(row, &w).to_bits(), "n {n} row {r}");
            }
        }
    }

    #[test]
    fn the_rank_one_update_of_p_is_bit_identical_on_every_cpu() {
        for nv in [2usize, 6, 8, 72] {
            let base: Vec<f64> = (0..nv * nv).map(|i| ((i as f64) * 0.37).sin()).collect();
            let vec = |k: f64| {
                (0..nv)
                    .map(|i| ((i as f64) * k).cos() * 1e-2)
                    .collect::<Vec<f64>>()
            };
            let r = [vec(0.11), vec(0.23), vec(0.31), vec(0.47)];
            let dev = [vec(0.53), vec(0.61), vec(0.73), vec(0.89)];
            let rs: [&[f64]; 4] = std::array::from_fn(|k| &r[k][..]);
            let ds: [&[f64]; 4] = std::array::from_fn(|k| &dev[k][..]);
            let w = [0.1 / 6.0, 0.2 / 6.0, 0.2 / 6.0, 0.1 / 6.0];
            let (mut a, mut b) = (base.clone(), base.clone());
            add_rank_one_stages(&mut a, nv, w, rs, ds);
            add_rank_one_stages_any(&mut b, nv, w, rs, ds);
            for (i, (x, y)) in a.iter().zip(&b).enumerate() {
                // Against the entry summed by hand, stage by stage.
                let (row, col) = (i / nv, i % nv);
                let mut e = base[i];
                for st in 0..4 {
                    e += (w[st] * r[st][row]) * dev[st][col];
                }
                assert_eq!(x.to_bits(), y.to_bits(), "nv {nv} entry {i}");
                assert_eq!(x.to_bits(), e.to_bits(), "nv {nv} entry {i}");
            }
        }
    }

    use super::super::bvp::{bare_rhs, PERIOD_PER_TAU};
    use super::*;

    /// Phase of oscillator 1 relative to 0, in cycles, from the last upward zero crossings of x'.
    fn phase_lag(xs: &[(f64, f64)], dt: f64) -> f64 {
        let cross = |k: usize| -> Vec<f64> {
            let mut c = Vec::new();
            for w in 1..xs.len() {
                let (a, b) = if k == 0 {
                    (xs[w - 1].0, xs[w].0)
                } else {
                    (xs[w - 1].1, xs[w].1)
                };
                if a < 0.0 && b >= 0.0 {
                    c.push((w as f64 - 1.0 + -a / (b - a)) * dt);
                }
            }
            c
        };
        let (c0, c1) = (cross(0), cross(1));
        let t0 = c0[c0.len() - 2];
        let period = c0[c0.len() - 1] - t0;
        let t1 = c1.iter().copied().find(|&t| t >= t0).unwrap_or(t0);
        ((t1 - t0) / period).rem_euclid(1.0)
    }

    #[test]
    fn learned_coupling_alone_reproduces_the_taught_phase_relation() {
        let dt = 0.0025;
        let tau = 1.0;
        let period = 8.1343 * tau;
        let lag_cycles = 0.3;
        let tau_e = 5.0 * PERIOD_PER_TAU * tau;
        // One free-running limit cycle, recorded; oscillator 1 is oscillator 0 delayed by lag.
        let mut traj = Vec::new();
        let (mut x, mut y) = (1.0, 0.0);
        let steps = (260.0 * period / dt) as usize;
        for _ in 0..steps + (period / dt) as usize {
            let (dx, dy) = bare_rhs(x, y, 0.73);
            let (dx2, dy2) = bare_rhs(x + 0.5 * dt * dx / tau, y + 0.5 * dt * dy / tau, 0.73);
            x += dt * dx2 / tau;
            y += dt * dy2 / tau;
            traj.push((x, y));
        }
        let shift = (lag_cycles * period / dt) as usize;
        // Learning with η = 1 (γ = β = 1/τ_E), both oscillators driven.
        let n = 4;
        let mut p = vec![0.0; n * n];
        let mut dp = vec![0.0; n * n];
        let mut mean = [0.0; 4];
        let mut bracket = [0.0; 4];
        for k in shift..steps {
            let v = [traj[k].0, traj[k].1, traj[k - shift].0, traj[k - shift].1];
            let mut dev = [0.0; 4];
            for a in 0..n {
                mean[a] += dt / tau_e * (v[a] - mean[a]);
                dev[a] = v[a] - mean[a];
            }
            rhs_p(&p, &dev, 1.0 / tau_e, &mut bracket, &mut dp);
            for (pi, di) in p.iter_mut().zip(dp.iter()) {
                *pi += dt * di;
            }
        }
        assert_eq!(p[1], 0.0, "own block stays zero");
        // Coupling alone (η = 0, g = α), no drive, from two different starting phases.
        for start in [0.0, 0.5, 0.8] {
            let g = alpha_gain();
            let k1 = (start * period / dt) as usize + 1000;
            let mut v = [traj[1000].0, traj[1000].1, traj[k1].0, traj[k1].1];
            let mut f = [0.0; 4];
            let mut hist = Vec::new();
            for _ in 0..(400.0 * period / dt) as usize {
                couplings(&p, &v, g, &mut f);
                for i in 0..2 {
                    let (dx, dy) = bare_rhs(v[2 * i], v[2 * i + 1], 0.73);
                    v[2 * i] += dt * (dx + f[2 * i]) / tau;
                    v[2 * i + 1] += dt * (dy + f[2 * i + 1]) / tau;
                }
                hist.push((v[0], v[2]));
            }
            let lag = phase_lag(&hist[hist.len() - (3.0 * period / dt) as usize..], dt);
            let err = (lag - lag_cycles + 0.5).rem_euclid(1.0) - 0.5;
            assert!(
                err.abs() < 0.05,
                "start {start}: lag {lag} cycles, taught {lag_cycles}"
            );
        }
    }
}
