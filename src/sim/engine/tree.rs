//! The step of the reduced-coordinate engine on any [`Model`]: poses by a pass down the tree,
//! the mass matrix by the composite-rigid-body algorithm (dense: the trees here have tens of links),
//! the generalised force of gravity, the loads, the velocity-product terms (gyroscopic ones
//! included), the passive hinge springs and the fluid's strip drag; then its LᵀDL factor (no fill-in on a tree), and
//! velocity-level rows for the hinge stops and floor contacts solved by projected Gauss–Seidel.
//!
//! Scheme, per sub-step of `h = dt / substeps` (loads held over the step, as rapier holds user
//! forces): semi-implicit Euler on M(q) u̇ = f − c(q, u), with the linear spring and damper of a
//! sprung hinge implicit (M + h c + h² k on its diagonal); then the rows on the result. A contact
//! is a point of a link's shape within `CONTACT_MARGIN_M` of the floor z = 0 (normal impulse ≥ 0,
//! Coulomb friction on the disc |λ_t| ≤ μ λ_n, no restitution), a stop row a hinge within
//! `LIMIT_MARGIN_RAD` of a stop. Both are speculative: a row with a gap g ≥ 0 lets the body close
//! it within the sub-step and no more (an inelastic impact at the instant of touching); a row past
//! its bound (g < 0, from linearising rotations) is pushed back at `ERP`·|g|/h. Positions follow
//! the new velocities, the root's orientation through the exact rotation of ω h.
//!
//! A shape's contact points: a ball's lowest point, a capsule's two end spheres, and for boxes,
//! cylinders and hulls the vertices of parry3d's support feature toward the floor (a face, an edge
//! or a vertex; a cylinder's side as its lowest line, a cap as a square on its rim).

// Index loops over matrix, Jacobian and coordinate entries read as the linear algebra they are.
#![allow(clippy::needless_range_loop)]

use glam::{DMat3, DQuat, DVec3, Vec3};
use rapier3d::parry::shape::{PolygonalFeature, PolygonalFeatureMap};

use super::model::{ContactShape, Hinge, Model};

/// A shape point within this height (m) of the floor gets a (speculative) contact. [choice] 1 cm,
/// as the quadruped's engine: more than a foot falling at 4 m/s moves in one 2.5 ms step.
pub const CONTACT_MARGIN_M: f64 = 0.01;
/// A hinge within this angle (rad) of a stop gets a (speculative) stop row. [choice]
pub const LIMIT_MARGIN_RAD: f64 = 0.05;
/// Fraction of a penetration (contact or stop) removed per sub-step. [choice]
pub const ERP: f64 = 0.2;
/// Contact points per shape at most.
const POINTS_PER_SHAPE: usize = 4;

/// The mutable part of a simulation: the root's pose and velocity and the hinges' angles and
/// rates (indexed by link − 1).
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    /// The root frame's origin (m, world).
    pub base_m: DVec3,
    /// The root frame's orientation.
    pub base_rot: DQuat,
    /// Velocity of the root origin (m/s, world).
    pub base_vel_m_s: DVec3,
    /// Angular velocity of the root (rad/s, world).
    pub base_angvel_rad_s: DVec3,
    /// Hinge angles (rad), link i's at i − 1.
    pub theta_rad: Vec<f64>,
    /// Hinge rates (rad/s).
    pub theta_dot_rad_s: Vec<f64>,
}

impl State {
    /// At rest: the root at `base_m` turned by `base_rot`, hinges at `theta_rad`.
    pub fn at_rest(base_m: DVec3, base_rot: DQuat, theta_rad: Vec<f64>) -> Self {
        let n = theta_rad.len();
        Self {
            base_m,
            base_rot,
            base_vel_m_s: DVec3::ZERO,
            base_angvel_rad_s: DVec3::ZERO,
            theta_rad,
            theta_dot_rad_s: vec![0.0; n],
        }
    }
}

/// Loads held over a step: per link a force through its centre of mass and a torque (world);
/// per hinge a torque about its axis (a muscle pair's, equal and opposite on the link and its
/// parent) with its stiffness K = −∂τ/∂θ and damping C = −∂τ/∂θ̇ at the step's start, which the
/// step integrates implicitly: within the step the torque is τ − K(θ − θ₀) − C(θ̇ − θ̇₀) at the
/// end of each sub-step (backward Euler on its linear part), so a stiff, damped muscle on a light
/// link stays stable at any step.
#[derive(Debug, Clone, PartialEq)]
pub struct Loads {
    /// Force on each link (N).
    pub force_n: Vec<DVec3>,
    /// Torque on each link (Nm).
    pub torque_nm: Vec<DVec3>,
    /// Torque about each hinge (Nm), hinge of link i at i − 1.
    pub hinge_torque_nm: Vec<f64>,
    /// Its stiffness K ≥ 0 (Nm/rad).
    pub hinge_stiffness_nm_per_rad: Vec<f64>,
    /// Its damping C ≥ 0 (Nms/rad).
    pub hinge_damping_nms: Vec<f64>,
}

impl Loads {
    /// No loads on `n` links.
    pub fn zero(n: usize) -> Self {
        let h = n.saturating_sub(1);
        Self {
            force_n: vec![DVec3::ZERO; n],
            torque_nm: vec![DVec3::ZERO; n],
            hinge_torque_nm: vec![0.0; h],
            hinge_stiffness_nm_per_rad: vec![0.0; h],
            hinge_damping_nms: vec![0.0; h],
        }
    }

    /// Clears every load.
    pub fn clear(&mut self) {
        self.force_n.fill(DVec3::ZERO);
        self.torque_nm.fill(DVec3::ZERO);
        self.hinge_torque_nm.fill(0.0);
        self.hinge_stiffness_nm_per_rad.fill(0.0);
        self.hinge_damping_nms.fill(0.0);
    }
}

/// Every link's pose and velocity in the world.
#[derive(Debug, Clone, PartialEq)]
pub struct Poses {
    /// Orientation of each link's frame.
    pub rot: Vec<DQuat>,
    /// The same as matrices.
    pub rmat: Vec<DMat3>,
    /// Each link frame's origin (its hinge point; the root's origin) (m).
    pub origin_m: Vec<DVec3>,
    /// Each link's centre of mass (m).
    pub com_m: Vec<DVec3>,
    /// Link i's hinge axis in the world (unit; zero for the root).
    pub axis: Vec<DVec3>,
    /// Angular velocity of each link (rad/s).
    pub angvel_rad_s: Vec<DVec3>,
    /// Velocity of each link frame's origin (m/s).
    pub origin_vel_m_s: Vec<DVec3>,
    /// Velocity of each link's centre of mass (m/s).
    pub com_vel_m_s: Vec<DVec3>,
}

impl Poses {
    fn new(n: usize) -> Self {
        Self {
            rot: vec![DQuat::IDENTITY; n],
            rmat: vec![DMat3::IDENTITY; n],
            origin_m: vec![DVec3::ZERO; n],
            com_m: vec![DVec3::ZERO; n],
            axis: vec![DVec3::ZERO; n],
            angvel_rad_s: vec![DVec3::ZERO; n],
            origin_vel_m_s: vec![DVec3::ZERO; n],
            com_vel_m_s: vec![DVec3::ZERO; n],
        }
    }
}

/// The rotation of `angle_rad` about the unit `axis`.
pub(crate) fn hinge_quat(axis: DVec3, angle_rad: f64) -> DQuat {
    let (s, c) = libm::sincos(0.5 * angle_rad);
    DQuat::from_xyzw(axis.x * s, axis.y * s, axis.z * s, c)
}

/// Poses and velocities of every link of `model` in state `s`.
pub fn poses(model: &Model, s: &State) -> Poses {
    let mut p = Poses::new(model.links.len());
    poses_into(model, s, &mut p);
    p
}

fn poses_into(model: &Model, s: &State, p: &mut Poses) {
    for (i, l) in model.links.iter().enumerate() {
        if i == 0 {
            p.rot[0] = s.base_rot;
            p.origin_m[0] = s.base_m;
            p.angvel_rad_s[0] = s.base_angvel_rad_s;
            p.origin_vel_m_s[0] = s.base_vel_m_s;
        } else {
            let (pr, j) = (l.parent, i - 1);
            let axis = p.rmat[pr] * l.axis;
            p.axis[i] = axis;
            // A product of unit quaternions (the root's is renormalised every sub-step): its
            // norm drifts by rounding only, about 1e-16 per level of the tree.
            p.rot[i] = p.rot[pr] * (hinge_quat(l.axis, s.theta_rad[j]) * l.rest);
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

/// Why a step could not be taken: a mass matrix that is not positive definite (a link without
/// mass or inertia on a hinge, or non-finite coordinates).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SingularMassMatrix;

/// What the row solve saw in the last sub-step (for tests and overlays).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SolveReport {
    /// Contact points in the problem.
    pub contacts: usize,
    /// Stop rows in the problem.
    pub limits: usize,
    /// Gauss–Seidel sweeps taken.
    pub sweeps: usize,
    /// Total normal impulse of the floor (N s).
    pub normal_impulse_n_s: f64,
}

/// Every buffer a step needs, sized once for a model: a step allocates nothing.
#[derive(Debug, Clone)]
pub struct Workspace {
    /// Each link's strips' moment arms (centre − centre of mass) × n̂, in the link's frame.
    strip_arms: Vec<Vec<DVec3>>,
    n: usize,
    n_root: usize,
    /// Each dof's parent dof ([`NONE`] for the first): the root's in a chain, a hinge's the
    /// parent link's hinge or the root's last.
    dof_parent: Vec<usize>,
    /// Each shape's (link, index in the link), in order; its contacts' warm-start slots follow.
    shapes: Vec<(usize, usize)>,
    /// Each shape's [`ContactShape::bound_m`] plus 1 µm (rounding), the floor test's cull.
    shape_bound: Vec<f64>,
    poses: Poses,
    m: Vec<f64>,
    f: Vec<f64>,
    u: Vec<f64>,
    alpha: Vec<DVec3>,
    acc_o: Vec<DVec3>,
    /// Each dof's motion subspace: angular velocity, velocity at the root's origin (world).
    sw: Vec<DVec3>,
    sv: Vec<DVec3>,
    /// Each link's subtree (summed on the pass up): mass, first moment m c and inertia about the
    /// root's origin; its wrench about that origin (force, torque).
    ci_m: Vec<f64>,
    ci_h: Vec<DVec3>,
    ci_i: Vec<DMat3>,
    wf: Vec<DVec3>,
    wt: Vec<DVec3>,
    /// Each link's dof chain: its hinge's dof, then every ancestor dof (the root's last).
    link_dofs: Vec<Vec<usize>>,
    /// Rows: the link whose chain J lives on, J's entries on that chain, y = L⁻ᵀJᵀ and D⁻¹y
    /// on it (n each, the chain's length used), J u_free, 1/(J M⁻¹ Jᵀ), the bound on J u.
    row_link: Vec<usize>,
    jz: Vec<f64>,
    ry: Vec<f64>,
    ryd: Vec<f64>,
    free_vel: Vec<f64>,
    inv_a: Vec<f64>,
    /// J M⁻¹ Jᵀ itself where it is positive (0 elsewhere): a row's velocity change per unit of
    /// impulse, for the sweeps' stopping test.
    diag_a: Vec<f64>,
    bound: Vec<f64>,
    /// Each contact's couplings J_t M⁻¹ J_nᵀ of its tangents to its normal.
    coupling: Vec<[f64; 2]>,
    /// D⁻¹L⁻ᵀJᵀλ: the rows' impulses in the factor's coordinates.
    zeta: Vec<f64>,
    lambda: Vec<f64>,
    /// Contacts: (warm-start key, first row); stops: (hinge, row, side).
    contacts: Vec<(usize, usize)>,
    limits: Vec<(usize, usize, usize)>,
    warm_contact: Vec<[f64; 3]>,
    warm_limit: Vec<[f64; 2]>,
    points: Vec<(DVec3, f64)>,
    scratch: Vec<(DVec3, f64)>,
    feature: PolygonalFeature,
    /// The hinges' angles and rates at the start of the step (the hinge loads' linearisation).
    theta0: Vec<f64>,
    theta_dot0: Vec<f64>,
    initialised: bool,
}

impl Workspace {
    /// Buffers for `model`.
    pub fn new(model: &Model) -> Self {
        let n = model.n_dof();
        let nl = model.links.len();
        let shapes: Vec<(usize, usize)> = model
            .links
            .iter()
            .enumerate()
            .flat_map(|(i, l)| (0..l.shapes.len()).map(move |k| (i, k)))
            .collect();
        let max_rows = 3 * POINTS_PER_SHAPE * shapes.len() + 2 * model.n_hinges();
        let parents = dof_parents(model);
        let link_dofs = (0..nl).map(|i| link_dofs(model, &parents, i)).collect();
        Self {
            strip_arms: model
                .links
                .iter()
                .map(|l| {
                    l.strips
                        .iter()
                        .map(|st| (st.centre_m - l.com_m).cross(st.normal))
                        .collect()
                })
                .collect(),
            n,
            n_root: model.root.basis().len(),
            dof_parent: parents,
            poses: Poses::new(nl),
            m: vec![0.0; n * n],
            f: vec![0.0; n],
            u: vec![0.0; n],
            alpha: vec![DVec3::ZERO; nl],
            acc_o: vec![DVec3::ZERO; nl],
            sw: vec![DVec3::ZERO; n],
            sv: vec![DVec3::ZERO; n],
            ci_m: vec![0.0; nl],
            ci_h: vec![DVec3::ZERO; nl],
            ci_i: vec![DMat3::ZERO; nl],
            wf: vec![DVec3::ZERO; nl],
            wt: vec![DVec3::ZERO; nl],
            link_dofs,
            row_link: vec![0; max_rows],
            jz: vec![0.0; max_rows * n],
            ry: vec![0.0; max_rows * n],
            ryd: vec![0.0; max_rows * n],
            free_vel: vec![0.0; max_rows],
            coupling: vec![[0.0; 2]; POINTS_PER_SHAPE * shapes.len()],
            zeta: vec![0.0; n],
            inv_a: vec![0.0; max_rows],
            diag_a: vec![0.0; max_rows],
            bound: vec![0.0; max_rows],
            lambda: vec![0.0; max_rows],
            contacts: Vec::with_capacity(POINTS_PER_SHAPE * shapes.len()),
            limits: Vec::with_capacity(2 * model.n_hinges()),
            warm_contact: vec![[0.0; 3]; POINTS_PER_SHAPE * shapes.len()],
            warm_limit: vec![[0.0; 2]; model.n_hinges()],
            points: Vec::with_capacity(POINTS_PER_SHAPE),
            scratch: Vec::with_capacity(
                model
                    .links
                    .iter()
                    .flat_map(|l| &l.shapes)
                    .map(|s| match &s.shape {
                        ContactShape::Hull(h) => h.points().len(),
                        _ => 0,
                    })
                    .max()
                    .unwrap_or(0),
            ),
            feature: PolygonalFeature::default(),
            shape_bound: shapes
                .iter()
                .map(|&(i, k)| model.links[i].shapes[k].shape.bound_m() + 1e-6)
                .collect(),
            theta0: vec![0.0; model.n_hinges()],
            theta_dot0: vec![0.0; model.n_hinges()],
            shapes,
            initialised: false,
        }
    }

    /// The poses of the state after the last step (or of the state the workspace was last
    /// [`Workspace::sync`]ed to).
    pub fn poses(&self) -> &Poses {
        &self.poses
    }

    /// Link `i`'s fluid drag at the present poses (the force the last step applied, for an
    /// overlay): the force (N, world) at its centre of mass, zero for a link with no strips.
    pub fn fluid_force_n(&self, model: &Model, i: usize) -> DVec3 {
        match model.links.get(i) {
            Some(l) if !l.strips.is_empty() => strip_drag(l, &self.strip_arms[i], &self.poses, i).0,
            _ => DVec3::ZERO,
        }
    }

    /// Computes the poses of `s` (after the state was set from outside).
    pub fn sync(&mut self, model: &Model, s: &State) {
        poses_into(model, s, &mut self.poses);
        self.initialised = true;
    }
}

/// Each dof's parent dof: the root's dofs in a chain, then each hinge under its parent link's
/// hinge (the root's last dof for a link on the root).
fn dof_parents(model: &Model) -> Vec<usize> {
    let n_root = model.root.basis().len();
    let root_last = if n_root > 0 { n_root - 1 } else { NONE };
    let mut out: Vec<usize> = (0..n_root)
        .map(|k| if k == 0 { NONE } else { k - 1 })
        .collect();
    for l in model.links.iter().skip(1) {
        out.push(if l.parent == 0 {
            root_last
        } else {
            n_root + l.parent - 1
        });
    }
    out
}

/// Link `i`'s dof chain: its hinge's dof (the root's last dof for the root), then each parent
/// dof up to the first.
fn link_dofs(model: &Model, parent: &[usize], i: usize) -> Vec<usize> {
    let n_root = model.root.basis().len();
    let mut d = if i > 0 {
        n_root + i - 1
    } else if n_root > 0 {
        n_root - 1
    } else {
        NONE
    };
    let mut out = Vec::new();
    while d != NONE {
        out.push(d);
        d = parent[d];
    }
    out
}

/// Each dof's motion subspace into `sw`, `sv`: the angular velocity of the link it moves and the
/// velocity of that link's material point at the root's origin O, per unit rate (world). A root
/// dof's is its basis twist; a hinge's (axis a through origin o) is (a, a × (O − o)).
fn motion_subspaces(basis: &[(DVec3, DVec3)], p: &Poses, sw: &mut [DVec3], sv: &mut [DVec3]) {
    let n_root = basis.len();
    for (k, (lin, ang)) in basis.iter().enumerate() {
        sw[k] = *ang;
        sv[k] = *lin;
    }
    let o = p.origin_m[0];
    for b in 1..p.axis.len() {
        let a = p.axis[b];
        sw[n_root + b - 1] = a;
        sv[n_root + b - 1] = a.cross(o - p.origin_m[b]);
    }
}

/// Link `i`'s fluid drag at poses `p`: the force (N, world) at its centre of mass and the
/// torque about it (Nm, world), summed over its strips (`arms`: each strip's (centre − centre of
/// mass) × n̂ in the link's frame). A strip moving into the fluid at normal speed v_n feels
/// −c v_n² n̂; with a = r × n̂, v_n = v_c·n̂ + ω·a and r × F = −c v_n² a.
fn strip_drag(l: &super::Link, arms: &[DVec3], p: &Poses, i: usize) -> (DVec3, DVec3) {
    let rm = p.rmat[i];
    let (v_c, w_l) = (
        rm.transpose() * p.com_vel_m_s[i],
        rm.transpose() * p.angvel_rad_s[i],
    );
    let (mut f_l, mut t_l) = (DVec3::ZERO, DVec3::ZERO);
    for (st, a) in l.strips.iter().zip(arms) {
        let vn = v_c.dot(st.normal) + w_l.dot(*a);
        if vn > 0.0 {
            let c = -st.coeff_kg_m * vn * vn;
            f_l += st.normal * c;
            t_l += *a * c;
        }
    }
    (rm * f_l, rm * t_l)
}

/// The mass matrix (its lower triangle) and the generalised force into the workspace, for
/// sub-step `h_s` (the implicit spring terms need it): each link's inertial, gravity, load and
/// fluid wrench from a pass down the tree (its acceleration at zero generalised acceleration),
/// then a pass up it summing the wrenches and the spatial inertias of each subtree about the
/// root's origin (all in the world, so a subtree's is a plain sum): a dof's generalised force is
/// its motion subspace against its subtree's wrench, and its column of M its subspace against
/// the subtree's inertia times its own (the composite-rigid-body algorithm).
fn dynamics(model: &Model, s: &State, loads: &Loads, ws: &mut Workspace, h_s: f64) {
    let n = ws.n;
    let n_root = ws.n_root;
    let basis = model.root.basis();
    ws.m.fill(0.0);
    ws.f.fill(0.0);
    let g = DVec3::new(0.0, 0.0, -model.gravity_m_s2);
    let p = &ws.poses;
    motion_subspaces(basis, p, &mut ws.sw, &mut ws.sv);
    let o = p.origin_m[0];
    for (i, l) in model.links.iter().enumerate() {
        if i == 0 {
            ws.alpha[0] = DVec3::ZERO;
            ws.acc_o[0] = DVec3::ZERO;
        } else {
            let pr = l.parent;
            let w_p = p.angvel_rad_s[pr];
            let r = p.origin_m[i] - p.origin_m[pr];
            ws.alpha[i] = ws.alpha[pr] + w_p.cross(p.axis[i] * s.theta_dot_rad_s[i - 1]);
            ws.acc_o[i] = ws.acc_o[pr] + ws.alpha[pr].cross(r) + w_p.cross(w_p.cross(r));
        }
        let w = p.angvel_rad_s[i];
        let rc = p.com_m[i] - p.origin_m[i];
        let acc_c = ws.acc_o[i] + ws.alpha[i].cross(rc) + w.cross(w.cross(rc));
        let rm = p.rmat[i];
        let inertia = rm * l.inertia_kg_m2 * rm.transpose();
        let iw = inertia * w;
        let mut force = (g - acc_c) * l.mass_kg + loads.force_n[i];
        let mut torque = loads.torque_nm[i] - inertia * ws.alpha[i] - w.cross(iw);
        // The fluid's strips: drag on each strip moving into the fluid, summed in the link's
        // frame into one force at the centre of mass and a torque about it.
        if !l.strips.is_empty() {
            let (f, t) = strip_drag(l, &ws.strip_arms[i], p, i);
            force += f;
            torque += t;
        }
        // The wrench about O, and the link's spatial inertia about O: m, h = m c and
        // I_O = I_c + m (|c|² 1 − c cᵀ), c = com − O.
        let c = p.com_m[i] - o;
        ws.wf[i] = force;
        ws.wt[i] = torque + c.cross(force);
        let mc = c * l.mass_kg;
        ws.ci_m[i] = l.mass_kg;
        ws.ci_h[i] = mc;
        ws.ci_i[i] = inertia + DMat3::from_diagonal(DVec3::splat(mc.dot(c)))
            - DMat3::from_cols(c * mc.x, c * mc.y, c * mc.z);
    }
    // Up the tree: each hinge's force and column against its subtree, then the subtree into its
    // parent's.
    for i in (1..model.links.len()).rev() {
        let d = n_root + i - 1;
        let (w_d, v_d) = (ws.sw[d], ws.sv[d]);
        ws.f[d] += w_d.dot(ws.wt[i]) + v_d.dot(ws.wf[i]);
        // The subtree's momentum moving with this dof alone: p = m v + ω × h, L = I ω + h × v.
        let (mi, hi) = (ws.ci_m[i], ws.ci_h[i]);
        let pm = v_d * mi + w_d.cross(hi);
        let lm = ws.ci_i[i] * w_d + hi.cross(v_d);
        for &j in &ws.link_dofs[i] {
            ws.m[d * n + j] += ws.sw[j].dot(lm) + ws.sv[j].dot(pm);
        }
        let pr = model.links[i].parent;
        ws.ci_m[pr] += mi;
        ws.ci_h[pr] += hi;
        let ii = ws.ci_i[i];
        ws.ci_i[pr] += ii;
        let (wf, wt) = (ws.wf[i], ws.wt[i]);
        ws.wf[pr] += wf;
        ws.wt[pr] += wt;
    }
    // The root's dofs against the whole tree.
    let (m0, h0, i0) = (ws.ci_m[0], ws.ci_h[0], ws.ci_i[0]);
    for k in 0..n_root {
        let (w_k, v_k) = (ws.sw[k], ws.sv[k]);
        ws.f[k] += w_k.dot(ws.wt[0]) + v_k.dot(ws.wf[0]);
        let pm = v_k * m0 + w_k.cross(h0);
        let lm = i0 * w_k + h0.cross(v_k);
        for j in 0..=k {
            ws.m[k * n + j] += ws.sw[j].dot(lm) + ws.sv[j].dot(pm);
        }
    }
    // Hinge loads: τ linearised about the step's start, the linear terms implicit.
    for j in 0..model.n_hinges() {
        let (k, c) = (
            loads.hinge_stiffness_nm_per_rad[j],
            loads.hinge_damping_nms[j],
        );
        let d = n_root + j;
        let (th, om) = (s.theta_rad[j], s.theta_dot_rad_s[j]);
        ws.f[d] += loads.hinge_torque_nm[j]
            - k * (th - ws.theta0[j])
            - c * (om - ws.theta_dot0[j])
            - h_s * k * om;
        ws.m[d * n + d] += h_s * c + h_s * h_s * k;
    }
    // Passive springs: the linear terms implicit.
    for (i, l) in model.links.iter().enumerate().skip(1) {
        if let Hinge::Sprung {
            rest_rad,
            stiffness_nm_per_rad: k,
            cubic_nm_per_rad3: k3,
            damping_nms: c,
            ..
        } = l.hinge
        {
            let d = n_root + i - 1;
            let (th, om) = (s.theta_rad[i - 1] - rest_rad, s.theta_dot_rad_s[i - 1]);
            ws.f[d] += -k * th - k3 * th * th * th - c * om - h_s * k * om;
            ws.m[d * n + d] += h_s * c + h_s * h_s * k;
        }
    }
}

/// Factors the tree-sparse mass matrix `a` (row-major n × n, lower triangle filled; entry (i, j)
/// nonzero only where dof j is dof i or one of its ancestors in `parent`) in place into
/// M = Lᵀ D L (Featherstone's LTDL, no fill-in): L's strict lower entries over the ancestors,
/// D on the diagonal. False if M is not positive definite.
fn ltdl_factor(a: &mut [f64], n: usize, parent: &[usize]) -> bool {
    for k in (0..n).rev() {
        // Every ancestor of k precedes it (the model lists parents first): its rows lie in
        // `above`, row k in `rest`.
        let (above, rest) = a.split_at_mut(k * n);
        let row_k = &mut rest[..n];
        let d = row_k[k];
        if d <= 0.0 || !d.is_finite() {
            return false;
        }
        let mut i = parent[k];
        while i != NONE {
            let l = row_k[i] / d;
            let row_i = &mut above[i * n..i * n + n];
            let mut j = i;
            while j != NONE {
                row_i[j] -= l * row_k[j];
                j = parent[j];
            }
            row_k[i] = l;
            i = parent[i];
        }
    }
    true
}

/// Solves M x = b in place with the factor of [`ltdl_factor`].
fn ltdl_solve(a: &[f64], n: usize, parent: &[usize], b: &mut [f64]) {
    for i in (0..n).rev() {
        let bi = b[i];
        if bi != 0.0 {
            let mut j = parent[i];
            while j != NONE {
                b[j] -= a[i * n + j] * bi;
                j = parent[j];
            }
        }
    }
    for i in 0..n {
        b[i] /= a[i * n + i];
    }
    for i in 0..n {
        let mut s = b[i];
        let mut j = parent[i];
        while j != NONE {
            s -= a[i * n + j] * b[j];
            j = parent[j];
        }
        b[i] = s;
    }
}

/// No parent (a root dof, or a hinge on a fixed root).
const NONE: usize = usize::MAX;

/// The lower bound on a row's separating velocity for gap `gap` (m or rad) over `h_s`.
pub(crate) fn speculative_bound(gap: f64, h_s: f64) -> f64 {
    if gap >= 0.0 {
        -gap / h_s
    } else {
        -ERP * gap / h_s
    }
}

/// The contact points of a shape at world pose (c, r) within the margin: (point, gap), at most
/// [`POINTS_PER_SHAPE`], into `out`; `scratch` holds a hull's candidates.
fn shape_points(
    shape: &ContactShape,
    c: DVec3,
    r: DQuat,
    feature: &mut PolygonalFeature,
    scratch: &mut Vec<(DVec3, f64)>,
    out: &mut Vec<(DVec3, f64)>,
) {
    out.clear();
    let mut push = |x: DVec3, gap: f64| {
        if gap < CONTACT_MARGIN_M {
            out.push((x, gap));
        }
    };
    match shape {
        ContactShape::Ball { radius_m } => push(c - DVec3::Z * *radius_m, c.z - radius_m),
        ContactShape::Capsule { a_m, b_m, radius_m } => {
            for end in [c + r * *a_m, c + r * *b_m] {
                push(end - DVec3::Z * *radius_m, end.z - radius_m);
            }
        }
        ContactShape::Hull(h) => {
            // Every hull vertex within the margin (parry's support face keeps only four
            // vertices of a face and need not hold the lowest one), reduced to four.
            scratch.clear();
            for v in h.points() {
                let x = c + r * DVec3::new(v.x as f64, v.y as f64, v.z as f64);
                if x.z < CONTACT_MARGIN_M {
                    scratch.push((x, x.z));
                }
            }
            reduce_to_four(scratch, out);
        }
        ContactShape::Cuboid(_) | ContactShape::Cylinder(_) => {
            let down = r.inverse() * DVec3::NEG_Z;
            let dir = Vec3::new(down.x as f32, down.y as f32, down.z as f32);
            match shape {
                ContactShape::Cuboid(b) => b.local_support_feature(dir, feature),
                ContactShape::Cylinder(b) => b.local_support_feature(dir, feature),
                _ => {}
            }
            for k in 0..feature.num_vertices.min(POINTS_PER_SHAPE) {
                let v = feature.vertices[k];
                let x = c + r * DVec3::new(v.x as f64, v.y as f64, v.z as f64);
                push(x, x.z);
            }
        }
    }
}

/// At most four of the contact points `all` into `out`, spanning their support polygon: the
/// deepest; the farthest from it in the floor's plane; then the two that make the largest
/// triangles with those on either side of their line (ties to the first, so the choice is
/// deterministic).
fn reduce_to_four(all: &[(DVec3, f64)], out: &mut Vec<(DVec3, f64)>) {
    if all.len() <= POINTS_PER_SHAPE {
        out.extend_from_slice(all);
        return;
    }
    let argmax = |f: &dyn Fn(&(DVec3, f64)) -> f64| {
        let mut best = (0, f64::NEG_INFINITY);
        for (k, p) in all.iter().enumerate() {
            let v = f(p);
            if v > best.1 {
                best = (k, v);
            }
        }
        best
    };
    let (i0, _) = argmax(&|p| -p.1);
    let p0 = all[i0].0;
    let (i1, _) = argmax(&|p| (p.0 - p0).truncate().length_squared());
    let e = (all[i1].0 - p0).truncate();
    let area = |p: &(DVec3, f64)| e.perp_dot((p.0 - p0).truncate());
    let (i2, a2) = argmax(&|p| area(p));
    let (i3, a3) = argmax(&|p| -area(p));
    out.push(all[i0]);
    if i1 != i0 {
        out.push(all[i1]);
    }
    if a2 > 0.0 {
        out.push(all[i2]);
    }
    if a3 > 0.0 {
        out.push(all[i3]);
    }
}

/// Advances `s` by one step of `dt_s` (the model's sub-steps) under `loads`. The workspace
/// holds the poses of `s` on return ([`Workspace::poses`]).
pub fn step(
    model: &Model,
    s: &mut State,
    loads: &Loads,
    ws: &mut Workspace,
    dt_s: f64,
) -> Result<SolveReport, SingularMassMatrix> {
    if !ws.initialised {
        ws.sync(model, s);
    }
    let substeps = model.substeps.max(1);
    let h_s = dt_s / substeps as f64;
    ws.theta0.copy_from_slice(&s.theta_rad);
    ws.theta_dot0.copy_from_slice(&s.theta_dot_rad_s);
    let mut report = SolveReport::default();
    for _ in 0..substeps {
        report = substep(model, s, loads, ws, h_s)?;
    }
    Ok(report)
}

/// The sub-step's rows into the workspace: per floor contact point (normal, tangent x, tangent
/// y), then per hinge near a stop; their Jacobians, bounds and links. Returns their number.
fn build_rows(model: &Model, s: &State, ws: &mut Workspace, h_s: f64) -> usize {
    let n = ws.n;
    ws.contacts.clear();
    ws.limits.clear();
    let mut nr = 0usize;
    if model.floor {
        for (g, &(i, k)) in ws.shapes.iter().enumerate() {
            let l = &model.links[i];
            let sh = &l.shapes[k];
            let p = &ws.poses;
            let c = p.origin_m[i] + p.rmat[i] * sh.centre_m;
            if c.z - ws.shape_bound[g] >= CONTACT_MARGIN_M {
                // No point of the shape is within the margin of the floor.
                continue;
            }
            let r = p.rot[i] * sh.rotation;
            shape_points(
                &sh.shape,
                c,
                r,
                &mut ws.feature,
                &mut ws.scratch,
                &mut ws.points,
            );
            let chain = &ws.link_dofs[i];
            let o = p.origin_m[0];
            for (slot, &(x, gap)) in ws.points.iter().enumerate() {
                for (d, dir) in [DVec3::Z, DVec3::X, DVec3::Y].into_iter().enumerate() {
                    // A unit force along `dir` at x: each dof's rate against it.
                    let torque = (x - o).cross(dir);
                    let row = &mut ws.jz[(nr + d) * n..(nr + d) * n + chain.len()];
                    for (jt, &k) in row.iter_mut().zip(chain) {
                        *jt = ws.sw[k].dot(torque) + ws.sv[k].dot(dir);
                    }
                    ws.bound[nr + d] = 0.0;
                    ws.row_link[nr + d] = i;
                }
                ws.bound[nr] = speculative_bound(gap, h_s);
                ws.contacts.push((g * POINTS_PER_SHAPE + slot, nr));
                nr += 3;
            }
        }
    }
    for j in 0..model.n_hinges() {
        let Some((lower, upper)) = model.links[j + 1].hinge.stops_rad() else {
            continue;
        };
        let th = s.theta_rad[j];
        // side 0: the upper stop (−θ̇ ≥ −gap/h, gap = upper − θ); side 1: the lower.
        for (side, sign, gap) in [(0usize, 1.0f64, upper - th), (1, -1.0, th - lower)] {
            if gap >= LIMIT_MARGIN_RAD {
                continue;
            }
            // The hinge's own dof is the first of its link's chain.
            let row = &mut ws.jz[nr * n..nr * n + ws.link_dofs[j + 1].len()];
            row.fill(0.0);
            row[0] = -sign;
            ws.bound[nr] = speculative_bound(gap, h_s);
            ws.row_link[nr] = j + 1;
            ws.limits.push((j, nr, side));
            nr += 1;
        }
    }
    nr
}

/// Each of the `nr` rows in the factor's coordinates: y = L⁻ᵀJᵀ on its link's dof chain (the
/// dofs that move the link: all J can touch; the chain holds every ancestor, so the backward
/// pass stays on it) and D⁻¹y, J u_free and 1 / (J M⁻¹ Jᵀ) = 1 / Σ y²/D; for each contact the
/// couplings J_t M⁻¹ J_nᵀ = y_t·D⁻¹y_n of its tangents to its normal.
fn prepare_rows(ws: &mut Workspace, nr: usize) {
    let n = ws.n;
    for r in 0..nr {
        let chain = &ws.link_dofs[ws.row_link[r]];
        let len = chain.len();
        let (y, yd) = (
            &mut ws.ry[r * n..r * n + len],
            &mut ws.ryd[r * n..r * n + len],
        );
        y.copy_from_slice(&ws.jz[r * n..r * n + len]);
        let mut b = 0.0;
        for (&yt, &d) in y.iter().zip(chain) {
            b += yt * ws.u[d];
        }
        for t in 0..len {
            let (yt, dt) = (y[t], chain[t]);
            if yt != 0.0 {
                let lrow = &ws.m[dt * n..dt * n + n];
                for (yq, &cq) in y[t + 1..].iter_mut().zip(&chain[t + 1..]) {
                    *yq -= lrow[cq] * yt;
                }
            }
        }
        let mut a = 0.0;
        for t in 0..len {
            yd[t] = y[t] / ws.m[chain[t] * n + chain[t]];
            a += y[t] * yd[t];
        }
        ws.free_vel[r] = b;
        ws.inv_a[r] = if a > 0.0 { 1.0 / a } else { 0.0 };
        ws.diag_a[r] = if a > 0.0 { a } else { 0.0 };
    }
    for c in 0..ws.contacts.len() {
        let r0 = ws.contacts[c].1;
        let len = ws.link_dofs[ws.row_link[r0]].len();
        let y = |r: usize| &ws.ry[r * n..r * n + len];
        let yd = |r: usize| &ws.ryd[r * n..r * n + len];
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        ws.coupling[c] = [dot(y(r0 + 1), yd(r0)), dot(y(r0 + 2), yd(r0))];
    }
}

fn substep(
    model: &Model,
    s: &mut State,
    loads: &Loads,
    ws: &mut Workspace,
    h_s: f64,
) -> Result<SolveReport, SingularMassMatrix> {
    let n = ws.n;
    let n_root = ws.n_root;
    let basis = model.root.basis();
    dynamics(model, s, loads, ws, h_s);
    if !ltdl_factor(&mut ws.m, n, &ws.dof_parent) {
        return Err(SingularMassMatrix);
    }
    // Unconstrained velocities.
    ws.u.copy_from_slice(&ws.f);
    ltdl_solve(&ws.m, n, &ws.dof_parent, &mut ws.u);
    for (k, (lin, ang)) in basis.iter().enumerate() {
        let u0 = lin.dot(s.base_vel_m_s) + ang.dot(s.base_angvel_rad_s);
        ws.u[k] = u0 + h_s * ws.u[k];
    }
    for j in 0..model.n_hinges() {
        ws.u[n_root + j] = s.theta_dot_rad_s[j] + h_s * ws.u[n_root + j];
    }

    let nr = build_rows(model, s, ws, h_s);
    prepare_rows(ws, nr);
    ws.zeta.fill(0.0);
    let (sweeps, normal) = gauss_seidel(model, ws);
    // u = u_free + M⁻¹Jᵀλ = u_free + L⁻¹ζ.
    if nr > 0 {
        for i in 0..n {
            let mut acc = ws.zeta[i];
            let mut j = ws.dof_parent[i];
            while j != NONE {
                acc -= ws.m[i * n + j] * ws.zeta[j];
                j = ws.dof_parent[j];
            }
            ws.zeta[i] = acc;
            ws.u[i] += acc;
        }
    }

    // Positions from the new velocities.
    let (mut v, mut w) = (DVec3::ZERO, DVec3::ZERO);
    for (k, (lin, ang)) in basis.iter().enumerate() {
        v += *lin * ws.u[k];
        w += *ang * ws.u[k];
    }
    s.base_vel_m_s = v;
    s.base_angvel_rad_s = w;
    s.base_m += v * h_s;
    let turn = w * h_s;
    let angle = turn.length();
    if angle > 0.0 {
        let (sn, cs) = libm::sincos(0.5 * angle);
        let a = turn * (sn / angle);
        s.base_rot = (DQuat::from_xyzw(a.x, a.y, a.z, cs) * s.base_rot).normalize();
    }
    for j in 0..model.n_hinges() {
        s.theta_dot_rad_s[j] = ws.u[n_root + j];
        s.theta_rad[j] += h_s * ws.u[n_root + j];
    }
    poses_into(model, s, &mut ws.poses);
    Ok(SolveReport {
        contacts: ws.contacts.len(),
        limits: ws.limits.len(),
        sweeps,
        normal_impulse_n_s: normal,
    })
}

/// J u of row `r`: its free velocity plus y·ζ over its chain.
#[inline(always)]
fn row_velocity(ws: &Workspace, r: usize) -> f64 {
    let chain = &ws.link_dofs[ws.row_link[r]];
    let y = &ws.ry[r * ws.n..r * ws.n + chain.len()];
    let mut s = ws.free_vel[r];
    for (&yt, &d) in y.iter().zip(chain) {
        s += yt * ws.zeta[d];
    }
    s
}

/// The impulse of row `r` changes by `a`: ζ += a · D⁻¹y over its chain.
#[inline(always)]
fn add_row(ws: &mut Workspace, r: usize, a: f64) {
    let chain = &ws.link_dofs[ws.row_link[r]];
    let yd = &ws.ryd[r * ws.n..r * ws.n + chain.len()];
    for (&y, &d) in yd.iter().zip(chain) {
        ws.zeta[d] += a * y;
    }
}

/// A contact's three rows (normal, tangents) of a row buffer (`ry` or `ryd`: rows of stride
/// `n` from row `r0`), each over the first `len` entries (its chain).
#[inline(always)]
fn contact_rows(rows: &[f64], n: usize, r0: usize, len: usize) -> (&[f64], &[f64], &[f64]) {
    (
        &rows[r0 * n..r0 * n + len],
        &rows[(r0 + 1) * n..(r0 + 1) * n + len],
        &rows[(r0 + 2) * n..(r0 + 2) * n + len],
    )
}

/// One Gauss–Seidel update of contact `c` (rows r0: normal, r0 + 1, r0 + 2: tangents): the
/// normal impulse moved to where its row's velocity reaches the bound (kept ≥ 0), then the
/// friction pair, from the velocities after that change, projected on the disc |λ_t| ≤ μ λ_n.
/// One pass over the chain reads the three velocities, the couplings carry the normal's change
/// to the tangents, and one pass adds the three changes. The largest change of a row's
/// velocity.
fn project_contact(ws: &mut Workspace, c: usize, mu: f64) -> f64 {
    let (n, r0) = (ws.n, ws.contacts[c].1);
    let chain = &ws.link_dofs[ws.row_link[r0]];
    let len = chain.len();
    let (y0, y1, y2) = contact_rows(&ws.ry, n, r0, len);
    let (mut v0, mut v1, mut v2) = (ws.free_vel[r0], ws.free_vel[r0 + 1], ws.free_vel[r0 + 2]);
    for (((&d, &a0), &a1), &a2) in chain.iter().zip(y0).zip(y1).zip(y2) {
        let z = ws.zeta[d];
        v0 += a0 * z;
        v1 += a1 * z;
        v2 += a2 * z;
    }
    let (inv0, inv1, inv2) = (ws.inv_a[r0], ws.inv_a[r0 + 1], ws.inv_a[r0 + 2]);
    let l0 = ws.lambda[r0];
    let new0 = (l0 - (v0 - ws.bound[r0]) * inv0).max(0.0);
    let d0 = new0 - l0;
    let mut change = 0.0f64;
    if d0 != 0.0 {
        let k = ws.coupling[c];
        v1 += d0 * k[0];
        v2 += d0 * k[1];
        change = (d0 * ws.diag_a[r0]).abs();
    }
    let (l1, l2) = (ws.lambda[r0 + 1], ws.lambda[r0 + 2]);
    let mut t1 = l1 - v1 * inv1;
    let mut t2 = l2 - v2 * inv2;
    let cap = mu * new0;
    let norm2 = t1 * t1 + t2 * t2;
    if norm2 > cap * cap {
        let k = if norm2 > 0.0 { cap / norm2.sqrt() } else { 0.0 };
        t1 *= k;
        t2 *= k;
    }
    let (d1, d2) = (t1 - l1, t2 - l2);
    // The rows' velocity changes (a multiply by J M⁻¹ Jᵀ, not a divide by its reciprocal).
    change = change
        .max((d1 * ws.diag_a[r0 + 1]).abs())
        .max((d2 * ws.diag_a[r0 + 2]).abs());
    if d0 != 0.0 || d1 != 0.0 || d2 != 0.0 {
        let (e0, e1, e2) = contact_rows(&ws.ryd, n, r0, len);
        for (((&d, &a0), &a1), &a2) in chain.iter().zip(e0).zip(e1).zip(e2) {
            ws.zeta[d] += d0 * a0 + d1 * a1 + d2 * a2;
        }
    }
    ws.lambda[r0] = new0;
    ws.lambda[r0 + 1] = t1;
    ws.lambda[r0 + 2] = t2;
    change
}

/// One Gauss–Seidel update of a one-sided row: its impulse moved to where J u reaches the bound,
/// kept ≥ 0; the change of the row's velocity.
fn project_one_sided(ws: &mut Workspace, r: usize) -> f64 {
    let new = (ws.lambda[r] - (row_velocity(ws, r) - ws.bound[r]) * ws.inv_a[r]).max(0.0);
    let dl = new - ws.lambda[r];
    if dl == 0.0 {
        return 0.0;
    }
    add_row(ws, r, dl);
    ws.lambda[r] = new;
    (dl * ws.diag_a[r]).abs()
}

/// Projected Gauss–Seidel on the workspace's velocities from last sub-step's impulses, contact
/// by contact (normal, then the friction pair projected on its disc), then the stops, until a
/// sweep changes no row's velocity by more than the tolerance or the sweep cap. Keeps the
/// impulses for the next sub-step; returns the sweeps taken and the total normal impulse.
fn gauss_seidel(model: &Model, ws: &mut Workspace) -> (usize, f64) {
    let mu = model.friction;
    let n = ws.n;
    for c in 0..ws.contacts.len() {
        let (key, r0) = ws.contacts[c];
        let wv = ws.warm_contact[key];
        ws.lambda[r0..r0 + 3].copy_from_slice(&wv);
        // The three rows' impulses into ζ in one pass over the chain, each entry's three adds
        // in row order (as three passes would make them).
        let chain = &ws.link_dofs[ws.row_link[r0]];
        let len = chain.len();
        let (e0, e1, e2) = contact_rows(&ws.ryd, n, r0, len);
        for t in 0..len {
            let z = &mut ws.zeta[chain[t]];
            *z += wv[0] * e0[t];
            *z += wv[1] * e1[t];
            *z += wv[2] * e2[t];
        }
    }
    for c in 0..ws.limits.len() {
        let (j, r, side) = ws.limits[c];
        let wv = ws.warm_limit[j][side];
        ws.lambda[r] = wv;
        add_row(ws, r, wv);
    }
    let mut sweeps = 0;
    for _ in 0..model.contact_iterations.max(1) {
        sweeps += 1;
        let mut change = 0.0f64;
        for c in 0..ws.contacts.len() {
            change = change.max(project_contact(ws, c, mu));
        }
        for c in 0..ws.limits.len() {
            let r = ws.limits[c].1;
            change = change.max(project_one_sided(ws, r));
        }
        if change <= model.contact_tolerance_m_s {
            break;
        }
    }
    ws.warm_contact.fill([0.0; 3]);
    ws.warm_limit.fill([0.0; 2]);
    let mut normal = 0.0;
    for &(key, r0) in &ws.contacts {
        ws.warm_contact[key] = [ws.lambda[r0], ws.lambda[r0 + 1], ws.lambda[r0 + 2]];
        normal += ws.lambda[r0];
    }
    for &(j, r, side) in &ws.limits {
        ws.warm_limit[j][side] = ws.lambda[r];
    }
    (sweeps, normal)
}

/// Kinetic energy ½ Σ (m |v_c|² + ωᵀ I ω) of the poses (J).
pub fn kinetic_energy_j(model: &Model, p: &Poses) -> f64 {
    let mut e = 0.0;
    for (i, l) in model.links.iter().enumerate() {
        let rm = p.rmat[i];
        let w = p.angvel_rad_s[i];
        let inertia = rm * l.inertia_kg_m2 * rm.transpose();
        e += 0.5 * l.mass_kg * p.com_vel_m_s[i].length_squared() + 0.5 * w.dot(inertia * w);
    }
    e
}

/// The mass matrix and force of `s` into `ws` (for the tests beside this module).
#[cfg(test)]
pub(super) fn test_dynamics(model: &Model, s: &State, ws: &mut Workspace) {
    dynamics(model, s, &Loads::zero(model.links.len()), ws, 0.0);
}

/// The workspace's mass matrix (row-major).
#[cfg(test)]
pub(super) fn test_mass(ws: &Workspace) -> Vec<f64> {
    let (n, mut m) = (ws.n, ws.m.clone());
    for i in 0..n {
        for j in 0..i {
            m[j * n + i] = m[i * n + j];
        }
    }
    m
}
