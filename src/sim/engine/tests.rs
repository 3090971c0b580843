//! Dynamics facts of the engine on hand-built models: the mass matrix against the kinetic
//! energy, conservation in free flight (free and planar roots), free fall, standing, Coulomb
//! sliding, stops, the sprung hinge's period, boxes and cylinders on the floor, fluid drag.

use std::f64::consts::{FRAC_PI_2, PI};

use glam::{DMat3, DQuat, DVec3};
use rapier3d::parry::shape::{Cuboid, Cylinder};

use super::*;

fn rod(m: f64, len: f64, r: f64) -> (f64, DVec3, DMat3) {
    let ix = 0.5 * m * r * r;
    let iy = m * (3.0 * r * r + len * len) / 12.0;
    (
        m,
        DVec3::new(0.5 * len, 0.0, 0.0),
        DMat3::from_diagonal(DVec3::new(ix, iy, iy)),
    )
}

fn capsule(len: f64, r: f64, along: f64) -> PlacedShape {
    PlacedShape {
        shape: ContactShape::Capsule {
            a_m: DVec3::X * -0.5 * len,
            b_m: DVec3::X * 0.5 * len,
            radius_m: r,
        },
        centre_m: DVec3::X * along,
        rotation: DQuat::IDENTITY,
    }
}

fn link(parent: usize, anchor: DVec3, axis: DVec3, rest: DQuat, hinge: Hinge) -> Link {
    let (m, com, inertia) = rod(1.44, 0.3, 0.05);
    Link {
        parent,
        anchor_m: anchor,
        axis,
        rest,
        hinge,
        mass_kg: m,
        com_m: com,
        inertia_kg_m2: inertia,
        shapes: vec![capsule(0.3, 0.05, 0.15)],
        strips: Vec::new(),
    }
}

/// The quadruped's tree: a capsule torso and four two-segment legs.
fn quadruped(limit: Option<f64>) -> Model {
    let hinge = match limit {
        Some(l) => Hinge::Limited {
            lower_rad: -l,
            upper_rad: l,
        },
        None => Hinge::Continuous,
    };
    let mut links = vec![Link {
        parent: 0,
        anchor_m: DVec3::ZERO,
        axis: DVec3::Z,
        rest: DQuat::IDENTITY,
        hinge: Hinge::Continuous,
        mass_kg: 7.6,
        com_m: DVec3::ZERO,
        inertia_kg_m2: DMat3::from_diagonal(DVec3::new(0.01, 0.5, 0.5)),
        shapes: vec![capsule(0.8, 0.05, 0.0)],
        strips: Vec::new(),
    }];
    for leg in 0..4 {
        let (front, left) = (leg < 2, leg % 2 == 0);
        let yaw = DQuat::from_rotation_z(if left { 1.0 } else { -1.0 } * FRAC_PI_2);
        let hip = DVec3::new(if front { 0.35 } else { -0.35 }, 0.0, 0.0) + yaw * DVec3::X * 0.05;
        links.push(link(0, hip, DVec3::Z, yaw, hinge));
        let upper = links.len() - 1;
        links.push(link(
            upper,
            DVec3::X * 0.3,
            -DVec3::Y,
            DQuat::from_rotation_y(FRAC_PI_2),
            hinge,
        ));
    }
    Model {
        links,
        root: RootKind::Free,
        gravity_m_s2: 9.81,
        floor: true,
        friction: 1.0,
        substeps: 1,
        contact_iterations: 50,
        contact_tolerance_m_s: 1e-9,
    }
}

fn standing(model: &Model) -> State {
    State::at_rest(
        DVec3::new(0.0, 0.0, 0.35),
        DQuat::IDENTITY,
        vec![0.0; model.n_hinges()],
    )
}

fn tumbling(model: &Model) -> State {
    let mut s = standing(model);
    s.base_m.z = 5.0;
    s.base_rot = DQuat::from_euler(glam::EulerRot::XYZ, 0.3, -0.2, 0.7);
    s.base_vel_m_s = DVec3::new(0.3, -0.2, 0.1);
    s.base_angvel_rad_s = DVec3::new(1.1, -0.7, 2.3);
    for j in 0..model.n_hinges() {
        s.theta_rad[j] = 0.3 * ((j as f64) * 1.7).sin();
        s.theta_dot_rad_s[j] = 2.0 * ((j as f64) * 0.9 + 0.4).cos();
    }
    s
}

/// `n` steps of `h` without loads; the last report.
fn run(model: &Model, s: &mut State, n: usize, h: f64) -> SolveReport {
    let mut ws = Workspace::new(model);
    let loads = Loads::zero(model.links.len());
    let mut last = SolveReport::default();
    for _ in 0..n {
        last = step(model, s, &loads, &mut ws, h).expect("step");
    }
    last
}

fn momenta(model: &Model, p: &Poses) -> (DVec3, DVec3) {
    let (mut lin, mut ang) = (DVec3::ZERO, DVec3::ZERO);
    for (i, l) in model.links.iter().enumerate() {
        let rm = p.rmat[i];
        let inertia = rm * l.inertia_kg_m2 * rm.transpose();
        lin += p.com_vel_m_s[i] * l.mass_kg;
        ang += p.com_m[i].cross(p.com_vel_m_s[i] * l.mass_kg) + inertia * p.angvel_rad_s[i];
    }
    (lin, ang)
}

#[test]
fn mass_matrix_gives_the_kinetic_energy() {
    let model = quadruped(None);
    let s = tumbling(&model);
    let mut ws = Workspace::new(&model);
    ws.sync(&model, &s);
    tree_dynamics_for_test(&model, &s, &mut ws);
    let n = model.n_dof();
    let mut u = vec![0.0; n];
    for k in 0..3 {
        u[k] = s.base_vel_m_s[k];
        u[3 + k] = s.base_angvel_rad_s[k];
    }
    u[6..].copy_from_slice(&s.theta_dot_rad_s);
    let m = ws_mass(&ws);
    let mut quad = 0.0;
    for a in 0..n {
        for b in 0..n {
            quad += u[a] * m[a * n + b] * u[b];
        }
    }
    let e = kinetic_energy_j(&model, ws.poses());
    assert!(
        (0.5 * quad - e).abs() < 1e-12 * e.max(1.0),
        "{} vs {e}",
        0.5 * quad
    );
}

fn tree_dynamics_for_test(model: &Model, s: &State, ws: &mut Workspace) {
    super::tree::test_dynamics(model, s, ws);
}

fn ws_mass(ws: &Workspace) -> Vec<f64> {
    super::tree::test_mass(ws)
}

/// Free flight without gravity conserves energy and both momenta to first order in h: a wrong
/// velocity-product term shows as a drift that does not shrink with h.
#[test]
fn free_flight_conserves_energy_and_momenta() {
    let mut model = quadruped(None);
    model.gravity_m_s2 = 0.0;
    model.floor = false;
    let mut drifts = Vec::new();
    for h in [1e-4, 2.5e-5] {
        let mut s = tumbling(&model);
        let p0 = poses(&model, &s);
        let (e0, (p_lin0, l0)) = (kinetic_energy_j(&model, &p0), momenta(&model, &p0));
        run(&model, &mut s, (0.2 / h) as usize, h);
        let p1 = poses(&model, &s);
        let (e1, (p_lin1, l1)) = (kinetic_energy_j(&model, &p1), momenta(&model, &p1));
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
    assert!(fine.0 < 0.4 * coarse.0 + 1e-9, "energy drift: {drifts:?}");
    assert!(
        fine.2 < 0.4 * coarse.2 + 1e-9,
        "angular momentum drift: {drifts:?}"
    );
}

/// A planar root keeps the body in its plane (z and the out-of-plane rotations stay exactly 0)
/// and, under internal torques only, its planar momentum up to the scheme's first-order drift:
/// halving h halves it.
#[test]
fn planar_root_stays_in_its_plane_and_keeps_its_momentum() {
    let mut model = quadruped(None);
    model.root = RootKind::Planar;
    model.gravity_m_s2 = 0.0;
    model.floor = false;
    for l in model.links.iter_mut().skip(1) {
        l.axis = DVec3::Z;
        l.rest = DQuat::IDENTITY;
    }
    let drift = |h: f64| {
        let mut s = standing(&model);
        s.base_m.z = 0.0;
        let mut ws = Workspace::new(&model);
        let mut loads = Loads::zero(model.links.len());
        for t in 0..((1.0 / h) as usize) {
            loads.clear();
            let tau = 2.0 * (t as f64 * h * 4.0).sin();
            loads.torque_nm[1] = DVec3::Z * tau;
            loads.torque_nm[0] = -DVec3::Z * tau;
            step(&model, &mut s, &loads, &mut ws, h).expect("step");
        }
        let p = ws.poses().clone();
        assert!(p.origin_m.iter().all(|o| o.z == 0.0));
        assert!(p.angvel_rad_s.iter().all(|w| w.x == 0.0 && w.y == 0.0));
        assert!(
            s.theta_rad.iter().any(|t| t.abs() > 0.05),
            "{:?}",
            s.theta_rad
        );
        let (lin, ang) = momenta(&model, &p);
        (lin.length(), ang.z.abs())
    };
    let (coarse, fine) = (drift(1e-3), drift(5e-4));
    assert!(
        fine.0 < 0.6 * coarse.0 && fine.1 < 0.6 * coarse.1,
        "{coarse:?} {fine:?}"
    );
    assert!(fine.0 < 0.05 && fine.1 < 0.01, "{fine:?}");
}

#[test]
fn free_fall_is_uniform() {
    let model = quadruped(None);
    let mut s = standing(&model);
    s.base_m.z = 10.0;
    run(&model, &mut s, 500, 1e-3);
    assert!(
        (s.base_vel_m_s.z + 9.81 * 0.5).abs() < 1e-9,
        "{:?}",
        s.base_vel_m_s
    );
    assert!(s.theta_rad.iter().all(|t| t.abs() < 1e-12));
}

#[test]
fn stands_on_the_floor() {
    let model = quadruped(Some(1e-3));
    let mut s = standing(&model);
    let h = 2.5e-3;
    let last = run(&model, &mut s, 400, h);
    let weight: f64 = model.links.iter().map(|b| b.mass_kg).sum::<f64>() * 9.81;
    assert_eq!(last.contacts, 4, "{last:?}");
    assert!(
        (last.normal_impulse_n_s / h / weight - 1.0).abs() < 1e-6,
        "{last:?}"
    );
    assert!((s.base_m.z - 0.35).abs() < 1e-4, "{:?}", s.base_m);
}

#[test]
fn sliding_stops_at_the_coulomb_distance() {
    let model = quadruped(Some(1e-3));
    let mut s = standing(&model);
    s.base_vel_m_s = DVec3::new(1.0, 0.0, 0.0);
    run(&model, &mut s, 4000, 2.5e-4);
    let expect = 1.0 / (2.0 * 9.81);
    assert!(s.base_vel_m_s.length() < 1e-3, "{:?}", s.base_vel_m_s);
    assert!(
        (s.base_m.x / expect - 1.0).abs() < 0.05,
        "{} vs {expect}",
        s.base_m.x
    );
}

/// A torque drives a hip into its stop. Alone (no floor, no gravity) the stop's row is the
/// only row and Gauss–Seidel solves it exactly, so the stop holds to rounding. Standing, the
/// row is solved together with the feet's friction, and the sweeps stop at the cap with a
/// residual: the hip then goes past the stop by microradians (0.6–10 µrad from 20 to 1000
/// sweeps, varying with rounding), which the ERP pushes back.
#[test]
fn stops_hold() {
    for standing_on_floor in [false, true] {
        let mut model = quadruped(Some(0.3));
        if !standing_on_floor {
            model.floor = false;
            model.gravity_m_s2 = 0.0;
        }
        let mut s = standing(&model);
        let mut ws = Workspace::new(&model);
        let mut loads = Loads::zero(model.links.len());
        loads.torque_nm[1] = DVec3::Z * 20.0;
        loads.torque_nm[0] = -DVec3::Z * 20.0;
        let mut worst = 0.0f64;
        for _ in 0..2000 {
            step(&model, &mut s, &loads, &mut ws, 2.5e-3).expect("step");
            worst = worst.max(s.theta_rad[0].abs());
        }
        assert!(s.theta_rad[0] > 0.29, "{:?}", s.theta_rad);
        let allowed = if standing_on_floor { 1e-4 } else { 1e-9 };
        assert!(worst < 0.3 + allowed, "floor {standing_on_floor}: {worst}");
    }
}

/// A single link on a sprung hinge, root fixed: its period is 2π √(I/k), also at a step close to
/// the explicit stability bound (the linear spring is implicit).
#[test]
fn sprung_hinge_rings_at_its_natural_period() {
    let (m, com, inertia) = rod(0.375, 0.2, 0.01);
    let k = 0.1;
    let root = Link {
        parent: 0,
        anchor_m: DVec3::ZERO,
        axis: DVec3::Z,
        rest: DQuat::IDENTITY,
        hinge: Hinge::Continuous,
        mass_kg: 1.0,
        com_m: DVec3::ZERO,
        inertia_kg_m2: DMat3::IDENTITY * 0.01,
        shapes: Vec::new(),
        strips: Vec::new(),
    };
    let fin = Link {
        parent: 0,
        anchor_m: DVec3::X * 0.1,
        axis: DVec3::Z,
        rest: DQuat::IDENTITY,
        hinge: Hinge::Sprung {
            rest_rad: 0.0,
            stiffness_nm_per_rad: k,
            cubic_nm_per_rad3: 0.0,
            damping_nms: 0.0,
            stops_rad: None,
        },
        mass_kg: m,
        com_m: com,
        inertia_kg_m2: inertia,
        shapes: Vec::new(),
        strips: Vec::new(),
    };
    let model = Model {
        links: vec![root, fin],
        root: RootKind::Fixed,
        gravity_m_s2: 0.0,
        floor: false,
        friction: 0.0,
        substeps: 1,
        contact_iterations: 10,
        contact_tolerance_m_s: 1e-9,
    };
    let about_hinge = inertia.z_axis.z + m * 0.1 * 0.1;
    let period = 2.0 * PI * (about_hinge / k).sqrt();
    let mut s = State::at_rest(DVec3::ZERO, DQuat::IDENTITY, vec![0.2]);
    let (mut ws, loads) = (Workspace::new(&model), Loads::zero(2));
    let h = 1e-4;
    // Time of the first two upward zero crossings.
    let mut crossings = Vec::new();
    let mut last = s.theta_rad[0];
    for t in 0..((3.0 * period / h) as usize) {
        step(&model, &mut s, &loads, &mut ws, h).expect("step");
        if last < 0.0 && s.theta_rad[0] >= 0.0 {
            crossings.push(t as f64 * h);
        }
        last = s.theta_rad[0];
    }
    assert!(crossings.len() >= 2, "{crossings:?}");
    let measured = crossings[1] - crossings[0];
    assert!(
        (measured / period - 1.0).abs() < 2e-3,
        "{measured} vs {period}"
    );
}

fn single(shape: ContactShape, rotation: DQuat, z: f64) -> (Model, State) {
    let link = Link {
        parent: 0,
        anchor_m: DVec3::ZERO,
        axis: DVec3::Z,
        rest: DQuat::IDENTITY,
        hinge: Hinge::Continuous,
        mass_kg: 2.0,
        com_m: DVec3::ZERO,
        inertia_kg_m2: DMat3::IDENTITY * 0.01,
        shapes: vec![PlacedShape {
            shape,
            centre_m: DVec3::ZERO,
            rotation,
        }],
        strips: Vec::new(),
    };
    let model = Model {
        links: vec![link],
        root: RootKind::Free,
        gravity_m_s2: 9.81,
        floor: true,
        friction: 1.0,
        substeps: 1,
        contact_iterations: 100,
        contact_tolerance_m_s: 1e-10,
    };
    let s = State::at_rest(DVec3::new(0.0, 0.0, z), DQuat::IDENTITY, Vec::new());
    (model, s)
}

/// A box resting on a face stands on its four corners, carries its weight and does not tip; a
/// cylinder on its side rests on its lowest line (two points) and does not roll.
#[test]
fn boxes_and_cylinders_rest_on_the_floor() {
    let h = 2.5e-3;
    let (model, mut s) = single(
        ContactShape::Cuboid(Cuboid::new(glam::Vec3::new(0.1, 0.05, 0.02))),
        DQuat::IDENTITY,
        0.02,
    );
    let last = run(&model, &mut s, 400, h);
    assert_eq!(last.contacts, 4, "{last:?}");
    assert!(
        (last.normal_impulse_n_s / h / (2.0 * 9.81) - 1.0).abs() < 1e-6,
        "{last:?}"
    );
    assert!((s.base_m.z - 0.02).abs() < 1e-4 && s.base_angvel_rad_s.length() < 1e-6);

    // parry's cylinder lies along its y: turned onto x.
    let (model, mut s) = single(
        ContactShape::Cylinder(Cylinder::new(0.1, 0.03)),
        DQuat::from_rotation_z(FRAC_PI_2),
        0.03,
    );
    let last = run(&model, &mut s, 400, h);
    assert_eq!(last.contacts, 2, "{last:?}");
    assert!(
        (last.normal_impulse_n_s / h / (2.0 * 9.81) - 1.0).abs() < 1e-6,
        "{last:?}"
    );
    assert!((s.base_m.z - 0.03).abs() < 1e-4, "{:?}", s.base_m);
    assert!(
        s.base_m.x.abs() < 1e-6 && s.base_m.y.abs() < 1e-6,
        "{:?}",
        s.base_m
    );
}

/// A plate moving broadside through water feels ½ρC_dAv²: its deceleration over one short step.
#[test]
fn strip_drag_decelerates_a_plate() {
    let (mut model, mut s) = single(ContactShape::Ball { radius_m: 0.1 }, DQuat::IDENTITY, 0.0);
    model.gravity_m_s2 = 0.0;
    model.floor = false;
    model.root = RootKind::Planar;
    let coeff = 0.5 * 1000.0 * 1.2 * 0.04;
    // Four strips on the +x face, their coefficients summing to the face's.
    model.links[0].strips = (0..4)
        .map(|k| FluidStrip {
            centre_m: DVec3::new(0.01, -0.075 + 0.05 * k as f64, 0.0),
            normal: DVec3::X,
            coeff_kg_m: coeff / 4.0,
        })
        .collect();
    s.base_vel_m_s = DVec3::X * 0.5;
    let h = 1e-5;
    run(&model, &mut s, 1, h);
    let decel = (0.5 - s.base_vel_m_s.x) / h;
    let expect = coeff * 0.25 / 2.0;
    assert!((decel / expect - 1.0).abs() < 1e-3, "{decel} vs {expect}");
    assert!(s.base_angvel_rad_s.length() < 1e-9);
}

/// A stiff, damped muscle on a light link, as a hinge load with its stiffness and damping: the
/// explicit step would diverge (h·C/I = 2.5, h·√(K/I) = 1.4), the implicit one settles on the
/// static angle τ₀/K.
#[test]
fn stiff_damped_hinge_loads_are_stable_at_the_full_step() {
    let (m, com, inertia) = rod(0.01, 0.1, 0.01);
    let mut model = quadruped(None);
    model.links.truncate(1);
    model.root = RootKind::Fixed;
    model.floor = false;
    model.gravity_m_s2 = 0.0;
    model.links.push(Link {
        parent: 0,
        anchor_m: DVec3::ZERO,
        axis: DVec3::Z,
        rest: DQuat::IDENTITY,
        hinge: Hinge::Continuous,
        mass_kg: m,
        com_m: com,
        inertia_kg_m2: inertia,
        shapes: Vec::new(),
        strips: Vec::new(),
    });
    let about = inertia.z_axis.z + m * com.x * com.x;
    let h = 2.5e-3;
    let (c, k, tau0) = (2.5 * about / h, (1.4 / h).powi(2) * about, 0.01);
    let mut s = State::at_rest(DVec3::ZERO, DQuat::IDENTITY, vec![0.3]);
    let mut ws = Workspace::new(&model);
    let mut loads = Loads::zero(2);
    let mut worst = 0.0f64;
    for _ in 0..400 {
        // The muscle's torque at the step's start, as the robot layer computes it.
        let (th, om) = (s.theta_rad[0], s.theta_dot_rad_s[0]);
        loads.hinge_torque_nm[0] = tau0 - k * th - c * om;
        loads.hinge_stiffness_nm_per_rad[0] = k;
        loads.hinge_damping_nms[0] = c;
        step(&model, &mut s, &loads, &mut ws, h).expect("step");
        worst = worst.max(s.theta_rad[0].abs());
    }
    assert!(worst <= 0.3 + 1e-12, "{worst}");
    assert!(
        (s.theta_rad[0] - tau0 / k).abs() < 1e-6,
        "{} vs {}",
        s.theta_rad[0],
        tau0 / k
    );
}

/// A hull resting on a face of more than four vertices (a hexagonal plate) stands on four of
/// them spanning the face, carries its weight and does not tip.
#[test]
fn a_hull_rests_on_a_wide_face() {
    let h = 2.5e-3;
    let mut pts = Vec::new();
    for k in 0..6 {
        let a = std::f32::consts::PI / 3.0 * k as f32;
        for z in [-0.02f32, 0.02] {
            pts.push(glam::Vec3::new(0.16 * a.cos(), 0.16 * a.sin(), z));
        }
    }
    let hull = rapier3d::parry::shape::ConvexPolyhedron::from_convex_hull(&pts).expect("hull");
    let (model, mut s) = single(ContactShape::Hull(hull), DQuat::IDENTITY, 0.02);
    let last = run(&model, &mut s, 400, h);
    assert_eq!(last.contacts, 4, "{last:?}");
    assert!(
        (last.normal_impulse_n_s / h / (2.0 * 9.81) - 1.0).abs() < 1e-6,
        "{last:?}"
    );
    assert!(
        (s.base_m.z - 0.02).abs() < 1e-4 && s.base_angvel_rad_s.length() < 1e-6,
        "{s:?}"
    );
}
