//! The constant part of a simulation: the tree of links, each described in its parent's frame
//! (hinge point, axis, rest rotation, kind of hinge), its mass properties, the convex shapes it
//! touches the floor with and the strips the fluid pushes on; the root's kind; gravity, floor
//! friction and the solver's settings. Built once (by the robot layer's compiler) and never
//! changed by a step; a damage that edits the body builds a new one.

use glam::{DMat3, DQuat, DVec3};
use rapier3d::parry::shape::{ConvexPolyhedron, Cuboid, Cylinder};

/// How the root link moves against the world.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RootKind {
    /// Six degrees of freedom (a robot on the ground).
    Free,
    /// x, y and yaw about z (a swimmer in the horizontal plane).
    Planar,
    /// Welded to the world.
    Fixed,
}

impl RootKind {
    /// The root's velocity basis: each generalised root velocity as a (linear, angular) twist of
    /// the root's frame origin, in the world.
    pub fn basis(self) -> &'static [(DVec3, DVec3)] {
        const FREE: [(DVec3, DVec3); 6] = [
            (DVec3::X, DVec3::ZERO),
            (DVec3::Y, DVec3::ZERO),
            (DVec3::Z, DVec3::ZERO),
            (DVec3::ZERO, DVec3::X),
            (DVec3::ZERO, DVec3::Y),
            (DVec3::ZERO, DVec3::Z),
        ];
        const PLANAR: [(DVec3, DVec3); 3] = [
            (DVec3::X, DVec3::ZERO),
            (DVec3::Y, DVec3::ZERO),
            (DVec3::ZERO, DVec3::Z),
        ];
        match self {
            RootKind::Free => &FREE,
            RootKind::Planar => &PLANAR,
            RootKind::Fixed => &[],
        }
    }
}

/// The hinge that carries a link on its parent (angles are absolute: 0 is the rest rotation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Hinge {
    /// A hard stop at each end of [lower, upper] (rad).
    Limited {
        /// Lower stop (rad).
        lower_rad: f64,
        /// Upper stop (rad).
        upper_rad: f64,
    },
    /// No stop.
    Continuous,
    /// A passive spring and damper about `rest_rad`, τ = −k(θ−θ₀) − k₃(θ−θ₀)³ − cθ̇ (the linear
    /// terms implicit), and optionally stops.
    Sprung {
        /// Where the spring is slack (rad).
        rest_rad: f64,
        /// k (Nm/rad).
        stiffness_nm_per_rad: f64,
        /// k₃ (Nm/rad³), explicit.
        cubic_nm_per_rad3: f64,
        /// c (Nms/rad).
        damping_nms: f64,
        /// Stops (lower, upper), if any.
        stops_rad: Option<(f64, f64)>,
    },
}

impl Hinge {
    /// The stops (lower, upper), if the hinge has them.
    pub fn stops_rad(&self) -> Option<(f64, f64)> {
        match *self {
            Hinge::Limited {
                lower_rad,
                upper_rad,
            } => Some((lower_rad, upper_rad)),
            Hinge::Continuous => None,
            Hinge::Sprung { stops_rad, .. } => stops_rad,
        }
    }
}

/// A convex shape a link touches the floor with, in the link's frame.
#[derive(Debug, Clone)]
pub enum ContactShape {
    /// A sphere (m).
    Ball {
        /// Radius (m).
        radius_m: f64,
    },
    /// A segment swept by a radius.
    Capsule {
        /// One end of the segment (m, shape frame).
        a_m: DVec3,
        /// The other end (m, shape frame).
        b_m: DVec3,
        /// Radius (m).
        radius_m: f64,
    },
    /// A box (parry3d).
    Cuboid(Cuboid),
    /// A cylinder along the shape's y (parry3d's convention).
    Cylinder(Cylinder),
    /// A convex hull (parry3d).
    Hull(ConvexPolyhedron),
}

impl ContactShape {
    /// The largest distance from the shape's centre to any of its points (m): a shape whose
    /// centre is higher than this above the floor's margin cannot touch it.
    pub fn bound_m(&self) -> f64 {
        let len = |v: glam::Vec3| DVec3::new(v.x as f64, v.y as f64, v.z as f64).length();
        match self {
            ContactShape::Ball { radius_m } => *radius_m,
            ContactShape::Capsule { a_m, b_m, radius_m } => {
                a_m.length().max(b_m.length()) + radius_m
            }
            ContactShape::Cuboid(c) => len(c.half_extents),
            ContactShape::Cylinder(c) => {
                let (h, r) = (c.half_height as f64, c.radius as f64);
                (h * h + r * r).sqrt()
            }
            ContactShape::Hull(h) => h.points().iter().map(|&p| len(p)).fold(0.0, f64::max),
        }
    }
}

/// One contact shape placed in its link.
#[derive(Debug, Clone)]
pub struct PlacedShape {
    /// The shape.
    pub shape: ContactShape,
    /// Its centre in the link's frame (m).
    pub centre_m: DVec3,
    /// Its rotation in the link's frame.
    pub rotation: DQuat,
}

/// A strip of a face the fluid pushes on, in the link's frame: F = −coeff·v_n²·n̂ at the centre
/// when the centre moves into the fluid (v_n = v·n̂ > 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FluidStrip {
    /// Strip centre (m, link frame).
    pub centre_m: DVec3,
    /// Outward normal (unit, link frame).
    pub normal: DVec3,
    /// ½ρ·C_d·area (kg/m).
    pub coeff_kg_m: f64,
}

/// One link of the tree, in its parent's frame.
#[derive(Debug, Clone)]
pub struct Link {
    /// Its parent (a smaller index; ignored for link 0, the root).
    pub parent: usize,
    /// The hinge point in the parent's frame (m): this link frame's origin.
    pub anchor_m: DVec3,
    /// The hinge axis in the parent's frame (unit); a positive angle turns the link about it.
    pub axis: DVec3,
    /// The link's frame in the parent's at hinge angle 0.
    pub rest: DQuat,
    /// The hinge's kind (ignored for the root).
    pub hinge: Hinge,
    /// Mass (kg).
    pub mass_kg: f64,
    /// Centre of mass in the link's frame (m).
    pub com_m: DVec3,
    /// Inertia about the centre of mass, in the link's frame (kg m²).
    pub inertia_kg_m2: DMat3,
    /// What it touches the floor with.
    pub shapes: Vec<PlacedShape>,
    /// What the fluid pushes on.
    pub strips: Vec<FluidStrip>,
}

/// A compiled body and its world: constant during a run.
#[derive(Debug, Clone)]
pub struct Model {
    /// The links, the root first, every parent before its children.
    pub links: Vec<Link>,
    /// How the root moves.
    pub root: RootKind,
    /// Gravity along −z (m/s²).
    pub gravity_m_s2: f64,
    /// Whether there is a floor (the half-space z ≤ 0).
    pub floor: bool,
    /// Coulomb friction coefficient with the floor.
    pub friction: f64,
    /// Sub-steps per step.
    pub substeps: usize,
    /// Gauss–Seidel sweeps at most per sub-step.
    pub contact_iterations: usize,
    /// The sweep stops when no row's velocity changes by more than this (m/s, rad/s).
    pub contact_tolerance_m_s: f64,
}

impl Model {
    /// Number of hinges (every link but the root has one).
    pub fn n_hinges(&self) -> usize {
        self.links.len().saturating_sub(1)
    }

    /// Number of generalised velocities: the root's, then one per hinge.
    pub fn n_dof(&self) -> usize {
        self.root.basis().len() + self.n_hinges()
    }

    /// Checks the tree's order (every parent before its child) and that masses and inertias are
    /// finite and not negative: the message names the link.
    pub fn check(&self) -> Result<(), String> {
        if self.links.is_empty() {
            return Err("the model has no links".into());
        }
        for (i, l) in self.links.iter().enumerate() {
            if i > 0 && l.parent >= i {
                return Err(format!(
                    "link {i}'s parent {} does not come before it",
                    l.parent
                ));
            }
            if !(l.mass_kg.is_finite() && l.mass_kg >= 0.0) {
                return Err(format!("link {i}'s mass {} kg", l.mass_kg));
            }
            let finite = l
                .inertia_kg_m2
                .to_cols_array()
                .iter()
                .all(|v| v.is_finite())
                && l.com_m.is_finite()
                && l.anchor_m.is_finite()
                && l.axis.is_finite();
            if !finite {
                return Err(format!(
                    "link {i} has a non-finite inertia, centre, anchor or axis"
                ));
            }
        }
        Ok(())
    }
}
