//! The quadruped's dynamics in reduced coordinates: a floating base (the torso's origin, its
//! orientation and their velocities, 6 degrees of freedom) plus one angle per hinge, so every
//! hinge holds exactly and only the ground contacts and the hard joint stops are solved. The
//! body is a tree of nine rigid bodies: per step one 14 × 14 mass matrix (summed over the bodies'
//! Jacobians), its Cholesky factor, and a small complementarity problem for the contacts and stops,
//! solved by projected Gauss–Seidel on the generalised velocities.
//!
//! Scheme, per sub-step of `h = dt / substeps` (loads held over the control step, as rapier holds
//! user forces): semi-implicit Euler on the full rigid-body equations M(q) u̇ = f − c(q, u) (gravity,
//! the loads, and the velocity-product terms, gyroscopic ones included), then velocity-level
//! constraints on the result — a contact per capsule end-sphere within `CONTACT_MARGIN_M` of the
//! floor z = 0 (normal impulse ≥ 0, Coulomb friction on the disc |λ_t| ≤ μ λ_n, no restitution) and
//! a one-sided row per hinge near its stop. Both are speculative: a row with a gap g ≥ 0 lets the
//! body close it within the step and no more (an inelastic impact at the instant of touching); a
//! row already past its bound (g < 0, only from the rotation's linearisation) is pushed back at
//! `ERP` · |g| / h. Positions then follow the new velocities; the base orientation through the exact
//! rotation of ω h.
//!
//! Every transcendental goes through `libm`, so native and wasm trajectories are bit-identical.
//! Plain `f64` arithmetic on glam's double types; it knows nothing of rapier: [`super::quadruped`]
//! feeds it the loads and mirrors its poses into the rapier bodies the rest of the lab reads.

// Index loops over matrix, Jacobian and coordinate entries read as the linear algebra they are.
#![allow(clippy::needless_range_loop)]

use glam::{DMat3, DQuat, DVec3};

use super::linalg::{cholesky_factor, cholesky_solve};

/// Bodies in the tree: the torso (0), then per leg its upper (1 + 2k) and lower (2 + 2k) segment.
pub const N_BODIES: usize = 9;
/// Hinges: body i > 0 hangs on hinge i − 1.
pub const N_HINGES: usize = N_BODIES - 1;
/// Generalised velocities: base linear (3), base angular (3), hinge rates.
pub const N_DOF: usize = 6 + N_HINGES;
const N_SPHERES: usize = 2 * N_BODIES;
const MAX_ROWS: usize = 3 * N_SPHERES + 2 * N_HINGES;
// The speculative margins, the penetration correction, the solve's report and its one error
// are the one engine's ([`crate::sim::engine`]): this tree solves its rows the same way.
use crate::sim::engine::{hinge_quat, speculative_bound};
pub use crate::sim::engine::{
    SingularMassMatrix, SolveReport, CONTACT_MARGIN_M, ERP, LIMIT_MARGIN_RAD,
};
/// One body of the tree, described in its parent's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TreeLink {
    /// Parent body (ignored for body 0, the floating base).
    pub parent: usize,
    /// Hinge point in the parent's frame (m): the child frame's origin.
    pub anchor_m: DVec3,
    /// Hinge axis in the parent's frame (unit); a positive angle turns the child about it.
    pub axis: DVec3,
    /// The child's frame in the parent's frame at hinge angle 0.
    pub rest: DQuat,
    /// Mass (kg).
    pub mass_kg: f64,
    /// Centre of mass in the body's frame (m).
    pub com_m: DVec3,
    /// Inertia about the centre of mass, in the body's frame (kg m²).
    pub inertia_kg_m2: DMat3,
    /// Centres of the two contact spheres (a capsule's segment ends) in the body's frame (m).
    pub sphere_m: [DVec3; 2],
    /// Their radius (m).
    pub radius_m: f64,
}

/// The settings of a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TreeSettings {
    /// Gravity along −z (m/s²).
    pub gravity_m_s2: f64,
    /// Coulomb friction coefficient with the floor.
    pub friction: f64,
    /// Hinge j's hard stop at ±this (rad); infinite for none.
    pub limit_rad: [f64; N_HINGES],
    /// Sub-steps per step.
    pub substeps: usize,
    /// Gauss–Seidel sweeps at most per sub-step.
    pub contact_iterations: usize,
    /// The sweep stops when no row's velocity changes by more than this (m/s, rad/s).
    pub contact_tolerance_m_s: f64,
}

/// The tree's coordinates and velocities.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TreeState {
    /// The base (torso) frame's origin (m, world).
    pub base_m: DVec3,
    /// The base frame's orientation.
    pub base_rot: DQuat,
    /// Velocity of the base origin (m/s, world).
    pub base_vel_m_s: DVec3,
    /// Angular velocity of the base (rad/s, world).
    pub base_angvel_rad_s: DVec3,
    /// Hinge angles (rad).
    pub theta_rad: [f64; N_HINGES],
    /// Hinge rates (rad/s).
    pub theta_dot_rad_s: [f64; N_HINGES],
}

/// Loads held over a step, as rapier keeps user loads: per body a force through its centre of
/// mass and a torque (world frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TreeLoads {
    /// Force on each body (N).
    pub force_n: [DVec3; N_BODIES],
    /// Torque on each body (Nm).
    pub torque_nm: [DVec3; N_BODIES],
}

impl Default for TreeLoads {
    fn default() -> Self {
        Self {
            force_n: [DVec3::ZERO; N_BODIES],
            torque_nm: [DVec3::ZERO; N_BODIES],
        }
    }
}

/// Every body's pose and velocity in the world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TreePoses {
    /// Orientation of each body's frame.
    pub rot: [DQuat; N_BODIES],
    /// The same as matrices.
    pub rmat: [DMat3; N_BODIES],
    /// Each body frame's origin (its hinge point; the base's origin) (m).
    pub origin_m: [DVec3; N_BODIES],
    /// Each body's centre of mass (m).
    pub com_m: [DVec3; N_BODIES],
    /// Body i's hinge axis in the world (unit; unused for the base).
    pub axis: [DVec3; N_BODIES],
    /// Angular velocity of each body (rad/s).
    pub angvel_rad_s: [DVec3; N_BODIES],
    /// Velocity of each body frame's origin (m/s).
    pub origin_vel_m_s: [DVec3; N_BODIES],
    /// Velocity of each body's centre of mass (m/s).
    pub com_vel_m_s: [DVec3; N_BODIES],
}

/// Impulses of the last sub-step, the next one's starting guess: per contact sphere (normal,
/// tangent x, tangent y) and per hinge stop (upper, lower); and the rows' storage, kept between
/// sub-steps so that a step does not clear it.
#[derive(Debug, Clone, PartialEq)]
pub struct WarmStart {
    contact: [[f64; 3]; N_SPHERES],
    limit: [[f64; 2]; N_HINGES],
    rows: [Row; MAX_ROWS],
    columns: [[f64; MAX_ROWS]; N_DOF],
}

impl Default for WarmStart {
    fn default() -> Self {
        Self {
            contact: [[0.0; 3]; N_SPHERES],
            limit: [[0.0; 2]; N_HINGES],
            rows: [Row::ZERO; MAX_ROWS],
            columns: [[0.0; MAX_ROWS]; N_DOF],
        }
    }
}

/// The bodies from a body up to the base, excluding the base (at most `N_BODIES - 1`), as a
/// fixed array and its length: the hinges whose motion moves that body.
type Chain = ([usize; N_BODIES], usize);

/// Every body's [`chain`], by body (once per sub-step: the tree does not change within one).
fn chains(links: &[TreeLink; N_BODIES]) -> [Chain; N_BODIES] {
    std::array::from_fn(|i| chain(links, i))
}

/// Body `i`'s [`Chain`].
#[inline(always)]
fn chain(links: &[TreeLink; N_BODIES], i: usize) -> Chain {
    let mut out = [0usize; N_BODIES];
    let mut n = 0;
    let mut b = i;
    while b != 0 && n < N_BODIES {
        out[n] = b;
        n += 1;
        b = links[b].parent;
    }
    (out, n)
}

/// Poses and velocities of every body in state `s`. Parents come before children in `links`.
pub fn poses(links: &[TreeLink; N_BODIES], s: &TreeState) -> TreePoses {
    let mut p = TreePoses {
        rot: [DQuat::IDENTITY; N_BODIES],
        rmat: [DMat3::IDENTITY; N_BODIES],
        origin_m: [DVec3::ZERO; N_BODIES],
        com_m: [DVec3::ZERO; N_BODIES],
        axis: [DVec3::ZERO; N_BODIES],
        angvel_rad_s: [DVec3::ZERO; N_BODIES],
        origin_vel_m_s: [DVec3::ZERO; N_BODIES],
        com_vel_m_s: [DVec3::ZERO; N_BODIES],
    };
    poses_into(links, s, &mut p);
    p
}

/// [`poses`] written over `p` in place (every entry is set; the base's axis stays as it was,
/// zero, and is never read).
fn poses_into(links: &[TreeLink; N_BODIES], s: &TreeState, p: &mut TreePoses) {
    for i in 0..N_BODIES {
        let l = &links[i];
        if i == 0 {
            p.rot[0] = s.base_rot;
            p.origin_m[0] = s.base_m;
            p.angvel_rad_s[0] = s.base_angvel_rad_s;
            p.origin_vel_m_s[0] = s.base_vel_m_s;
        } else {
            let (pr, j) = (l.parent, i - 1);
            let axis = p.rmat[pr] * l.axis;
            p.axis[i] = axis;
            p.rot[i] = p.rot[pr] * hinge_quat(l.axis, s.theta_rad[j]) * l.rest;
            let r = p.rmat[pr] * l.anchor_m;
            p.origin_m[i] = p.origin_m[pr] + r;
            p.origin_vel_m_s[i] = p.origin_vel_m_s[pr] + p.angvel_rad_s[pr].cross(r);
            p.angvel_rad_s[i] = p.angvel_rad_s[pr] + axis * s.theta_dot_rad_s[j];
        }
        p.rmat[i] = DMat3::from_quat(p.rot[i]);
        let rc = p.rmat[i] * l.com_m;
        p.com_m[i] = p.origin_m[i] + rc;
        p.com_vel_m_s[i] = p.origin_vel_m_s[i] + p.angvel_rad_s[i].cross(rc);
    }
}

/// Adds to `f` the generalised force of force `force` at world point `x` on body `i` plus a
/// torque `torque` on it: the transposed Jacobian of that point and body applied to the wrench.
fn add_wrench(
    chains: &[Chain; N_BODIES],
    p: &TreePoses,
    i: usize,
    x: DVec3,
    force: DVec3,
    torque: DVec3,
    f: &mut [f64; N_DOF],
) {
    f[0] += force.x;
    f[1] += force.y;
    f[2] += force.z;
    let t0 = (x - p.origin_m[0]).cross(force) + torque;
    f[3] += t0.x;
    f[4] += t0.y;
    f[5] += t0.z;
    let (c, n) = &chains[i];
    for &b in &c[..*n] {
        f[6 + b - 1] += p.axis[b].dot((x - p.origin_m[b]).cross(force) + torque);
    }
}

/// The mass matrix M(q) (lower triangle filled, upper mirrored) and the generalised force
/// f − c(q, u) of gravity, the loads and the velocity-product terms.
fn dynamics(
    links: &[TreeLink; N_BODIES],
    chains: &[Chain; N_BODIES],
    settings: &TreeSettings,
    p: &TreePoses,
    s: &TreeState,
    loads: &TreeLoads,
) -> ([[f64; N_DOF]; N_DOF], [f64; N_DOF]) {
    let mut m = [[0.0f64; N_DOF]; N_DOF];
    let mut f = [0.0f64; N_DOF];
    let g = DVec3::new(0.0, 0.0, -settings.gravity_m_s2);
    // Velocity-product accelerations of each body: angular, and of its frame origin.
    let mut alpha = [DVec3::ZERO; N_BODIES];
    let mut acc_o = [DVec3::ZERO; N_BODIES];
    let e = [DVec3::X, DVec3::Y, DVec3::Z];
    // Each body's Jacobian columns at its centre of mass: (index, linear, angular), and the
    // inertia times the angular parts; only the first 6 + (hinges above it) are used.
    let mut cols = [(0usize, DVec3::ZERO, DVec3::ZERO); N_DOF];
    let mut i_jw = [DVec3::ZERO; N_DOF];
    for i in 0..N_BODIES {
        let l = &links[i];
        if i > 0 {
            let pr = l.parent;
            let w_p = p.angvel_rad_s[pr];
            let r = p.origin_m[i] - p.origin_m[pr];
            alpha[i] = alpha[pr] + w_p.cross(p.axis[i] * s.theta_dot_rad_s[i - 1]);
            acc_o[i] = acc_o[pr] + alpha[pr].cross(r) + w_p.cross(w_p.cross(r));
        }
        let w = p.angvel_rad_s[i];
        let rc = p.com_m[i] - p.origin_m[i];
        let acc_c = acc_o[i] + alpha[i].cross(rc) + w.cross(w.cross(rc));
        let rm = p.rmat[i];
        let inertia = rm * l.inertia_kg_m2 * rm.transpose();
        let iw = inertia * w;
        let force = (g - acc_c) * l.mass_kg + loads.force_n[i];
        let torque = loads.torque_nm[i] - inertia * alpha[i] - w.cross(iw);
        add_wrench(chains, p, i, p.com_m[i], force, torque, &mut f);
        let r0 = p.com_m[i] - p.origin_m[0];
        for k in 0..3 {
            cols[k] = (k, e[k], DVec3::ZERO);
            cols[3 + k] = (3 + k, e[k].cross(r0), e[k]);
        }
        let (c, n) = chains[i];
        // Ancestors first: the columns then stay in ascending index order.
        for (slot, &b) in c[..n].iter().rev().enumerate() {
            let a = p.axis[b];
            cols[6 + slot] = (6 + b - 1, a.cross(p.com_m[i] - p.origin_m[b]), a);
        }
        let nc = 6 + n;
        // Columns 0–2 (the base's translation) have J = e_k and no angular part.
        for k in 3..nc {
            i_jw[k] = inertia * cols[k].2;
        }
        for k in 0..3 {
            m[k][k] += l.mass_kg;
        }
        for a in 3..nc {
            let (ka, va, _) = cols[a];
            // Against a translation column b: m·(va · e_b) + 0 · (I w_a) is m·va[b] (the other
            // terms are ±0 for finite values), and that sum, like the +0 of two translation
            // columns against each other, is skipped or taken bit for bit as the full formula:
            // each entry starts at +0, a sum that starts at +0 is never −0, and adding ±0 to it
            // changes nothing.
            m[ka][0] += l.mass_kg * va.x;
            m[ka][1] += l.mass_kg * va.y;
            m[ka][2] += l.mass_kg * va.z;
            for b in 3..=a {
                let (kb, vb, wb) = cols[b];
                let v = l.mass_kg * va.dot(vb) + wb.dot(i_jw[a]);
                // Columns are in ascending index order, so ka ≥ kb.
                m[ka][kb] += v;
            }
        }
    }
    for i in 0..N_DOF {
        for j in 0..i {
            m[j][i] = m[i][j];
        }
    }
    (m, f)
}

#[inline(always)]
fn axpy(y: &mut [f64; N_DOF], a: f64, x: &[f64; N_DOF]) {
    for k in 0..N_DOF {
        y[k] += a * x[k];
    }
}

/// One constraint row: its Jacobian, M⁻¹Jᵀ, 1 / (J M⁻¹ Jᵀ) and the bound on J u.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Row {
    j: [f64; N_DOF],
    w: [f64; N_DOF],
    /// J's nonzero entries in ascending order of their index (the first `nnz`), with their
    /// indices: a contact on a leg touches the six base velocities and that leg's two hinges, a
    /// stop one hinge.
    j_nz: [f64; N_DOF],
    nz: [u8; N_DOF],
    nnz: usize,
    inv_a: f64,
    bound: f64,
}

impl Row {
    const ZERO: Row = Row {
        j: [0.0; N_DOF],
        w: [0.0; N_DOF],
        j_nz: [0.0; N_DOF],
        nz: [0; N_DOF],
        nnz: 0,
        inv_a: 0.0,
        bound: 0.0,
    };
    /// Records J's nonzero entries (once J is filled).
    fn index(&mut self) {
        let mut n = 0;
        for k in 0..N_DOF {
            if self.j[k] != 0.0 {
                self.j_nz[n] = self.j[k];
                self.nz[n] = k as u8;
                n += 1;
            }
        }
        self.nnz = n;
    }
    /// 1 / (J·w), once `w` = M⁻¹Jᵀ.
    fn finish(&mut self) {
        let a = self.times(&self.w);
        self.inv_a = if a > 0.0 { 1.0 / a } else { 0.0 };
    }
    /// One Gauss–Seidel update of a one-sided row (a contact's normal, a stop): its impulse
    /// `lambda` moved to where J u reaches the bound, kept ≥ 0, and `u` updated with it. Returns
    /// the change of the row's velocity.
    #[inline(always)]
    fn project_one_sided(&self, lambda: &mut f64, u: &mut [f64; N_DOF]) -> f64 {
        let new = (*lambda - (self.times(u) - self.bound) * self.inv_a).max(0.0);
        let dl = new - *lambda;
        if dl == 0.0 {
            return 0.0;
        }
        axpy(u, dl, &self.w);
        *lambda = new;
        (dl / self.inv_a).abs()
    }
    /// J·x, summed in index order over J's nonzero entries. Bit for bit the dense sum for finite
    /// x: a skipped term is ±0, and a running sum that starts at +0 is never −0 (round to
    /// nearest gives +0 for an exact cancellation), so adding ±0 never changes it.
    #[inline(always)]
    fn times(&self, x: &[f64; N_DOF]) -> f64 {
        let mut s = 0.0;
        for (j, &k) in self.j_nz[..self.nnz].iter().zip(&self.nz[..self.nnz]) {
            s += j * x[usize::from(k)];
        }
        s
    }
}

/// Every row's w = M⁻¹Jᵀ (from the Cholesky factor `l`) and 1 / (J w): the solves of
/// [`cholesky_solve`] for all rows at once, the rows side by side in `x` (entry k of row r at
/// `x[k][r]`), so that the same operations in the same order run across rows in vector lanes —
/// each row's result is bit for bit the one-row solve's.
fn solve_rows(l: &[[f64; N_DOF]; N_DOF], rows: &mut [Row], x: &mut [[f64; MAX_ROWS]; N_DOF]) {
    let n = rows.len();
    for (r, row) in rows.iter_mut().enumerate() {
        row.index();
        for k in 0..N_DOF {
            x[k][r] = row.j[k];
        }
    }
    for i in 0..N_DOF {
        let (done, rest) = x.split_at_mut(i);
        let xi = &mut rest[0][..n];
        for k in 0..i {
            let (lik, xk) = (l[i][k], &done[k][..n]);
            for (s, b) in xi.iter_mut().zip(xk) {
                *s -= lik * b;
            }
        }
        let d = l[i][i];
        for s in xi.iter_mut() {
            *s /= d;
        }
    }
    for i in (0..N_DOF).rev() {
        let (head, tail) = x.split_at_mut(i + 1);
        let xi = &mut head[i][..n];
        for k in i + 1..N_DOF {
            let (lki, xk) = (l[k][i], &tail[k - i - 1][..n]);
            for (s, b) in xi.iter_mut().zip(xk) {
                *s -= lki * b;
            }
        }
        let d = l[i][i];
        for s in xi.iter_mut() {
            *s /= d;
        }
    }
    for (r, row) in rows.iter_mut().enumerate() {
        for k in 0..N_DOF {
            row.w[k] = x[k][r];
        }
        row.finish();
    }
}

/// Advances `s` by one sub-step of `h_s` under `loads`; `p` must be [`poses`] of `s` on entry
/// and is those of the new `s` on return.
pub fn substep(
    links: &[TreeLink; N_BODIES],
    settings: &TreeSettings,
    loads: &TreeLoads,
    s: &mut TreeState,
    p: &mut TreePoses,
    warm: &mut WarmStart,
    h_s: f64,
) -> Result<SolveReport, SingularMassMatrix> {
    let chains = chains(links);
    let (mut m, f) = dynamics(links, &chains, settings, p, s, loads);
    if !cholesky_factor(&mut m) {
        return Err(SingularMassMatrix);
    }
    let mut acc = f;
    cholesky_solve(&m, &mut acc);
    let mut u = [0.0f64; N_DOF];
    for k in 0..3 {
        u[k] = s.base_vel_m_s[k] + h_s * acc[k];
        u[3 + k] = s.base_angvel_rad_s[k] + h_s * acc[3 + k];
    }
    for j in 0..N_HINGES {
        u[6 + j] = s.theta_dot_rad_s[j] + h_s * acc[6 + j];
    }

    // Contact rows: (sphere key, first row) and stop rows: (hinge, row, sign).
    let rows = &mut warm.rows;
    let mut contacts = [(0usize, 0usize); N_SPHERES];
    let mut limits = [(0usize, 0usize, 0usize); 2 * N_HINGES];
    let (mut nr, mut nc, mut nl) = (0usize, 0usize, 0usize);
    for i in 0..N_BODIES {
        let l = &links[i];
        for (e, c) in l.sphere_m.iter().enumerate() {
            let centre = p.origin_m[i] + p.rmat[i] * *c;
            let gap = centre.z - l.radius_m;
            if gap >= CONTACT_MARGIN_M || l.mass_kg <= 0.0 {
                continue;
            }
            let x = DVec3::new(centre.x, centre.y, centre.z - l.radius_m);
            for (d, dir) in [DVec3::Z, DVec3::X, DVec3::Y].into_iter().enumerate() {
                let r = &mut rows[nr + d];
                r.j = [0.0; N_DOF];
                add_wrench(&chains, p, i, x, dir, DVec3::ZERO, &mut r.j);
                r.bound = 0.0;
            }
            rows[nr].bound = speculative_bound(gap, h_s);
            contacts[nc] = (2 * i + e, nr);
            nc += 1;
            nr += 3;
        }
    }
    for j in 0..N_HINGES {
        let limit = settings.limit_rad[j];
        if !limit.is_finite() {
            continue;
        }
        let th = s.theta_rad[j];
        for (side, sign) in [(0usize, 1.0f64), (1, -1.0)] {
            if sign * th <= limit - LIMIT_MARGIN_RAD {
                continue;
            }
            // Separating velocity −sign·θ̇ must stay ≥ −gap/h, gap = limit − sign·θ.
            let r = &mut rows[nr];
            r.j = [0.0; N_DOF];
            r.j[6 + j] = -sign;
            r.bound = speculative_bound(limit - sign * th, h_s);
            limits[nl] = (j, nr, side);
            nl += 1;
            nr += 1;
        }
    }

    solve_rows(&m, &mut rows[..nr], &mut warm.columns);
    let mu = settings.friction;
    let (lambda, sweeps) = gauss_seidel(
        &warm.rows[..nr],
        &contacts[..nc],
        &limits[..nl],
        warm,
        &mut u,
        mu,
        settings,
    );
    warm.contact = [[0.0; 3]; N_SPHERES];
    warm.limit = [[0.0; 2]; N_HINGES];
    let mut normal = 0.0;
    for &(key, r0) in &contacts[..nc] {
        warm.contact[key] = [lambda[r0], lambda[r0 + 1], lambda[r0 + 2]];
        normal += lambda[r0];
    }
    for &(j, r, side) in &limits[..nl] {
        warm.limit[j][side] = lambda[r];
    }

    // Positions from the new velocities.
    s.base_vel_m_s = DVec3::new(u[0], u[1], u[2]);
    s.base_angvel_rad_s = DVec3::new(u[3], u[4], u[5]);
    s.base_m += s.base_vel_m_s * h_s;
    let turn = s.base_angvel_rad_s * h_s;
    let angle = turn.length();
    if angle > 0.0 {
        let (sn, cs) = libm::sincos(0.5 * angle);
        let a = turn * (sn / angle);
        s.base_rot = (DQuat::from_xyzw(a.x, a.y, a.z, cs) * s.base_rot).normalize();
    }
    s.theta_dot_rad_s.copy_from_slice(&u[6..]);
    for j in 0..N_HINGES {
        s.theta_rad[j] += h_s * u[6 + j];
    }
    poses_into(links, s, p);
    Ok(SolveReport {
        contacts: nc,
        limits: nl,
        sweeps,
        normal_impulse_n_s: normal,
    })
}

/// Projected Gauss–Seidel on `u` from last sub-step's impulses (warm start), contact by contact
/// (normal, then the friction pair projected on its disc), then the stops; it stops when a sweep
/// changes no row's velocity by more than the settings' tolerance, or after their sweep cap.
/// Returns the impulses and the sweeps taken.
fn gauss_seidel(
    rows: &[Row],
    contacts: &[(usize, usize)],
    limits: &[(usize, usize, usize)],
    warm: &WarmStart,
    u: &mut [f64; N_DOF],
    mu: f64,
    settings: &TreeSettings,
) -> ([f64; MAX_ROWS], usize) {
    let (nc, nl) = (contacts.len(), limits.len());
    let mut lambda = [0.0f64; MAX_ROWS];
    for &(key, r0) in &contacts[..nc] {
        let w = warm.contact[key];
        for d in 0..3 {
            lambda[r0 + d] = w[d];
            axpy(u, w[d], &rows[r0 + d].w);
        }
    }
    for &(j, r, side) in &limits[..nl] {
        let w = warm.limit[j][side];
        lambda[r] = w;
        axpy(u, w, &rows[r].w);
    }
    let mut sweeps = 0;
    for _ in 0..settings.contact_iterations.max(1) {
        sweeps += 1;
        let mut change = 0.0f64;
        for &(_, r0) in &contacts[..nc] {
            change = change.max(rows[r0].project_one_sided(&mut lambda[r0], u));
            let (r1, r2) = (&rows[r0 + 1], &rows[r0 + 2]);
            let mut t1 = lambda[r0 + 1] - r1.times(u) * r1.inv_a;
            let mut t2 = lambda[r0 + 2] - r2.times(u) * r2.inv_a;
            let cap = mu * lambda[r0];
            let norm2 = t1 * t1 + t2 * t2;
            if norm2 > cap * cap {
                let k = if norm2 > 0.0 { cap / norm2.sqrt() } else { 0.0 };
                t1 *= k;
                t2 *= k;
            }
            let (d1, d2) = (t1 - lambda[r0 + 1], t2 - lambda[r0 + 2]);
            if d1 != 0.0 {
                axpy(u, d1, &r1.w);
                change = change.max((d1 / r1.inv_a).abs());
            }
            if d2 != 0.0 {
                axpy(u, d2, &r2.w);
                change = change.max((d2 / r2.inv_a).abs());
            }
            lambda[r0 + 1] = t1;
            lambda[r0 + 2] = t2;
        }
        for &(_, r, _) in &limits[..nl] {
            change = change.max(rows[r].project_one_sided(&mut lambda[r], u));
        }
        if change <= settings.contact_tolerance_m_s {
            break;
        }
    }
    (lambda, sweeps)
}

/// Kinetic energy ½ Σ (m |v_c|² + ωᵀ I ω) of the poses (J).
pub fn kinetic_energy_j(links: &[TreeLink; N_BODIES], p: &TreePoses) -> f64 {
    let mut e = 0.0;
    for i in 0..N_BODIES {
        let rm = p.rmat[i];
        let w = p.angvel_rad_s[i];
        let inertia = rm * links[i].inertia_kg_m2 * rm.transpose();
        e += 0.5 * links[i].mass_kg * p.com_vel_m_s[i].length_squared() + 0.5 * w.dot(inertia * w);
    }
    e
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A test tree: a box-ish torso and four two-segment legs as the quadruped has them.
    fn links() -> [TreeLink; N_BODIES] {
        let rod = |m: f64, len: f64| {
            let (r, h) = (0.05f64, len);
            let ix = 0.5 * m * r * r;
            let iy = m * (3.0 * r * r + h * h) / 12.0;
            (
                m,
                DVec3::new(0.5 * len, 0.0, 0.0),
                DMat3::from_diagonal(DVec3::new(ix, iy, iy)),
            )
        };
        let mut out = [TreeLink {
            parent: 0,
            anchor_m: DVec3::ZERO,
            axis: DVec3::Z,
            rest: DQuat::IDENTITY,
            mass_kg: 7.6,
            com_m: DVec3::ZERO,
            inertia_kg_m2: DMat3::from_diagonal(DVec3::new(0.01, 0.5, 0.5)),
            sphere_m: [DVec3::new(-0.4, 0.0, 0.0), DVec3::new(0.4, 0.0, 0.0)],
            radius_m: 0.05,
        }; N_BODIES];
        for leg in 0..4 {
            let (front, left) = (leg < 2, leg % 2 == 0);
            let yaw =
                DQuat::from_rotation_z(if left { 1.0 } else { -1.0 } * std::f64::consts::FRAC_PI_2);
            let (m, com, inertia) = rod(1.44, 0.3);
            let hip =
                DVec3::new(if front { 0.35 } else { -0.35 }, 0.0, 0.0) + yaw * DVec3::X * 0.05;
            out[1 + 2 * leg] = TreeLink {
                parent: 0,
                anchor_m: hip,
                axis: DVec3::Z,
                rest: yaw,
                mass_kg: m,
                com_m: com,
                inertia_kg_m2: inertia,
                sphere_m: [DVec3::ZERO, DVec3::X * 0.3],
                radius_m: 0.05,
            };
            out[2 + 2 * leg] = TreeLink {
                parent: 1 + 2 * leg,
                anchor_m: DVec3::X * 0.3,
                axis: -DVec3::Y,
                rest: DQuat::from_rotation_y(std::f64::consts::FRAC_PI_2),
                mass_kg: m,
                com_m: com,
                inertia_kg_m2: inertia,
                sphere_m: [DVec3::ZERO, DVec3::X * 0.3],
                radius_m: 0.05,
            };
        }
        out
    }

    fn settings(gravity: f64) -> TreeSettings {
        TreeSettings {
            gravity_m_s2: gravity,
            friction: 1.0,
            limit_rad: [f64::INFINITY; N_HINGES],
            substeps: 1,
            contact_iterations: 50,
            contact_tolerance_m_s: 1e-9,
        }
    }

    /// `n` sub-steps of `h` from `s` without loads (warm start and poses kept within the call);
    /// the last sub-step's report.
    fn run(
        l: &[TreeLink; N_BODIES],
        set: &TreeSettings,
        s: &mut TreeState,
        n: usize,
        h: f64,
    ) -> SolveReport {
        let (mut warm, mut pose) = (WarmStart::default(), poses(l, s));
        let mut last = SolveReport::default();
        for _ in 0..n {
            last =
                substep(l, set, &TreeLoads::default(), s, &mut pose, &mut warm, h).expect("step");
        }
        last
    }

    fn standing() -> TreeState {
        TreeState {
            base_m: DVec3::new(0.0, 0.0, 0.35),
            base_rot: DQuat::IDENTITY,
            base_vel_m_s: DVec3::ZERO,
            base_angvel_rad_s: DVec3::ZERO,
            theta_rad: [0.0; N_HINGES],
            theta_dot_rad_s: [0.0; N_HINGES],
        }
    }

    /// A tumbling state high in the air.
    fn tumbling() -> TreeState {
        let mut s = standing();
        s.base_m.z = 5.0;
        s.base_rot = DQuat::from_euler(glam::EulerRot::XYZ, 0.3, -0.2, 0.7);
        s.base_vel_m_s = DVec3::new(0.3, -0.2, 0.1);
        s.base_angvel_rad_s = DVec3::new(1.1, -0.7, 2.3);
        for j in 0..N_HINGES {
            s.theta_rad[j] = 0.3 * ((j as f64) * 1.7).sin();
            s.theta_dot_rad_s[j] = 2.0 * ((j as f64) * 0.9 + 0.4).cos();
        }
        s
    }

    fn momenta(links: &[TreeLink; N_BODIES], p: &TreePoses) -> (DVec3, DVec3) {
        let (mut lin, mut ang) = (DVec3::ZERO, DVec3::ZERO);
        for i in 0..N_BODIES {
            let m = links[i].mass_kg;
            let rm = p.rmat[i];
            let inertia = rm * links[i].inertia_kg_m2 * rm.transpose();
            lin += p.com_vel_m_s[i] * m;
            ang += p.com_m[i].cross(p.com_vel_m_s[i] * m) + inertia * p.angvel_rad_s[i];
        }
        (lin, ang)
    }

    #[test]
    fn mass_matrix_gives_the_kinetic_energy() {
        let l = links();
        let s = tumbling();
        let p = poses(&l, &s);
        let (m, _) = dynamics(
            &l,
            &chains(&l),
            &settings(0.0),
            &p,
            &s,
            &TreeLoads::default(),
        );
        let mut u = [0.0; N_DOF];
        for k in 0..3 {
            u[k] = s.base_vel_m_s[k];
            u[3 + k] = s.base_angvel_rad_s[k];
        }
        u[6..].copy_from_slice(&s.theta_dot_rad_s);
        let mut quad = 0.0;
        for a in 0..N_DOF {
            for b in 0..N_DOF {
                quad += u[a] * m[a][b] * u[b];
            }
        }
        let e = kinetic_energy_j(&l, &p);
        assert!(
            (0.5 * quad - e).abs() < 1e-12 * e.max(1.0),
            "{} vs {e}",
            0.5 * quad
        );
    }

    /// Free flight without gravity or loads conserves energy and both momenta, to first order in
    /// h: a wrong velocity-product term shows as a drift that does not shrink with h.
    #[test]
    fn free_flight_conserves_energy_and_momenta() {
        let l = links();
        let set = settings(0.0);
        let mut drifts = Vec::new();
        for h in [1e-4, 2.5e-5] {
            let mut s = tumbling();
            let p0 = poses(&l, &s);
            let (e0, (p_lin0, l0)) = (kinetic_energy_j(&l, &p0), momenta(&l, &p0));
            run(&l, &set, &mut s, (0.2 / h) as usize, h);
            let p1 = poses(&l, &s);
            let (e1, (p_lin1, l1)) = (kinetic_energy_j(&l, &p1), momenta(&l, &p1));
            drifts.push((
                (e1 / e0 - 1.0).abs(),
                (p_lin1 - p_lin0).length() / p_lin0.length(),
                (l1 - l0).length() / l0.length(),
            ));
        }
        let (coarse, fine) = (drifts[0], drifts[1]);
        assert!(
            fine.0 < 2e-3 && fine.1 < 2e-3 && fine.2 < 2e-3,
            "{drifts:?}"
        );
        assert!(
            fine.0 < 0.4 * coarse.0 + 1e-9,
            "energy drift does not shrink: {drifts:?}"
        );
        assert!(
            fine.1 < 0.4 * coarse.1 + 1e-9,
            "momentum drift does not shrink: {drifts:?}"
        );
        assert!(
            fine.2 < 0.4 * coarse.2 + 1e-9,
            "momentum drift does not shrink: {drifts:?}"
        );
    }

    /// In free fall every body accelerates at g and the hinges do not move.
    #[test]
    fn free_fall_is_uniform() {
        let l = links();
        let mut s = standing();
        s.base_m.z = 10.0;
        run(&l, &settings(9.81), &mut s, 500, 1e-3);
        assert!(
            (s.base_vel_m_s.z + 9.81 * 0.5).abs() < 1e-9,
            "{:?}",
            s.base_vel_m_s
        );
        assert!(s.theta_rad.iter().all(|t| t.abs() < 1e-12));
        assert!(s.base_angvel_rad_s.length() < 1e-12);
    }

    /// Standing on its four feet, the robot stays put: the floor carries its weight and the
    /// centre of mass neither sinks nor slides.
    #[test]
    fn stands_on_the_floor() {
        let l = links();
        let mut s = standing();
        let h = 2.5e-3;
        let last = run(&l, &settings(9.81), &mut s, 400, h);
        let weight: f64 = l.iter().map(|b| b.mass_kg).sum::<f64>() * 9.81;
        assert_eq!(last.contacts, 4, "{last:?}");
        assert!(
            (last.normal_impulse_n_s / h / weight - 1.0).abs() < 1e-6,
            "{last:?}"
        );
        assert!((s.base_m.z - 0.35).abs() < 1e-6, "{:?}", s.base_m);
        assert!(s.base_m.x.abs() < 1e-9 && s.base_m.y.abs() < 1e-9);
    }

    /// Coulomb friction: pushed sideways at 1 m/s on its feet, the robot slides to rest in
    /// v² / (2 μ g).
    #[test]
    fn sliding_stops_at_the_coulomb_distance() {
        let l = links();
        let mut s = standing();
        s.base_vel_m_s = DVec3::new(1.0, 0.0, 0.0);
        // Stops at ±1 mrad hold the legs rigid: every body moves with the base.
        let mut set = settings(9.81);
        set.limit_rad = [1e-3; N_HINGES];
        run(&l, &set, &mut s, 4000, 2.5e-4);
        let expect = 1.0 / (2.0 * 9.81);
        assert!(s.base_vel_m_s.length() < 1e-3, "{:?}", s.base_vel_m_s);
        assert!(
            (s.base_m.x / expect - 1.0).abs() < 0.05,
            "{} vs {expect}",
            s.base_m.x
        );
    }

    /// A hinge driven into its stop stays within it, within the linearisation's error.
    #[test]
    fn stops_hold() {
        let l = links();
        let mut set = settings(9.81);
        set.limit_rad = [0.3; N_HINGES];
        let mut s = standing();
        let mut warm = WarmStart::default();
        let mut pose = poses(&l, &s);
        let mut loads = TreeLoads::default();
        // 20 Nm on hip 1 (body 1 about the torso's z), reacted on the torso.
        loads.torque_nm[1] = DVec3::Z * 20.0;
        loads.torque_nm[0] = -DVec3::Z * 20.0;
        let mut worst = 0.0f64;
        for _ in 0..2000 {
            substep(&l, &set, &loads, &mut s, &mut pose, &mut warm, 2.5e-3).expect("step");
            worst = worst.max(s.theta_rad[0].abs());
        }
        assert!(s.theta_rad[0] > 0.29, "{:?}", s.theta_rad);
        assert!(worst < 0.3 + 1e-6, "{worst}");
    }
}
