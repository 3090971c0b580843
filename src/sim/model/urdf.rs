//! URDF import and export. [`import`] compiles a URDF (its text, plus the bytes of the meshes
//! it names, handed in by the caller: the core reads no files) into a [`RobotSpec`], so a URDF
//! robot runs in the same generic articulated body as a robot file. The parser is urdf-rs as
//! rapier3d-urdf re-exports it; meshes are read by mesh-loader (STL, OBJ, DAE).
//!
//! The rules (a URDF has no muscles, limbs or damage handles; README "URDF robots"):
//! - Links joined by a `fixed` joint become one rigid body (shapes and inertias merged into the
//!   parent's frame); `revolute` joints with `<limit lower < upper>` and `continuous` joints
//!   (unless a `<chaoslab>` spring makes one a fin) are the motor joints; a `spherical` joint
//!   is three motor hinges about its frame's x, y, z ([`split_spherical`]). `prismatic`,
//!   `floating`, `planar` and `<mimic>` are refused with the joint named;
//!   `<transmission>`, `<gazebo>`, `<dynamics>`, `<safety_controller>` and `<calibration>` are
//!   ignored, each said in a note.
//! - Every motor joint gets a motor unit by the quadruped's rules: Φ = the half-width of its
//!   range (the middle of the range is its zero) where its limits stay within (−π, π), else
//!   (continuous, or limits reaching ±π) Φ = [`WIDE_JOINT_RANGE_RAD`] about its zero pose, the
//!   limits kept as stops ([`motor_range`]); α and δ are the quadruped's (Table 2) scaled by
//!   the inertia the joint turns relative to the quadruped's hip (α at least what standing
//!   needs), γ and k_m are the quadruped's, and β = 2α/(γΦ) ([`muscle_rule`]).
//! - `<inertial>` is honoured (mass, centre of mass, the tensor in its rotated frame; a tensor
//!   no body can have gives way to the link's shapes filled to its mass, as Bullet's default);
//!   a moving body must have mass. Collision geometry collides and is drawn; a link without any
//!   uses its visual geometry. A mesh becomes the convex hull of its vertices.
//! - Limbs: each subtree hanging from the root body is a limb; a robot with fewer than two (a
//!   chain such as a snake, or a single arm) has one limb per motor joint instead. Each motor
//!   joint gets a damage handle `<joint name> off` (its muscles disabled), and each limb a
//!   handle `limb k off` that removes it.
//! - The robot starts at rest, joints at zero, its lowest point on the floor (the articulated
//!   body's rule); gravity 9.81 m/s², friction 1; it moves on the one engine
//!   ([`crate::sim::engine`]), and [`URDF_SOLVER_ITERATIONS`] solver iterations are the rapier
//!   reference's (`engine.kind = "rapier"`).
//! - A `<chaoslab>` element carries what URDF cannot say: with `<fluid>` the robot is a fluid
//!   robot (the swimmer's handles, its muscles unless `<muscle>` gives them; the four-arm
//!   swimmer's tree is the paper's swimmer with the file's sizes, any other runs as it says), and
//!   `<spring>` makes a continuous joint a sprung fin.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use glam::{DMat3, DQuat, DVec3, EulerRot};
use rapier3d_urdf::urdf_rs;

use super::spec::{
    DamageSpec, Environment, InertiaSpec, JointSpec, LinkSpec, RobotError, RobotSpec, ShapeSpec,
};
use crate::sim::muscle::MuscleParams;

/// rapier solver iterations of an imported robot: at 2 the hexapod's joints overshot their stops
/// by more than the plausibility guard allows 10 s into a 100-cycle run (README "URDF robots").
pub const URDF_SOLVER_ITERATIONS: usize = 4;

/// A URDF compiled into a robot spec, with what was ignored on the way.
#[derive(Debug, Clone)]
pub struct UrdfImport {
    /// The robot.
    pub spec: RobotSpec,
    /// Elements ignored or approximated, one line each, for the user.
    pub notes: Vec<String>,
}

/// Whether a text is a URDF (an XML document whose root element is `<robot`).
pub fn looks_like_urdf(text: &str) -> bool {
    let t = text.trim_start_matches('\u{feff}').trim_start();
    (t.starts_with("<?xml") || t.starts_with("<robot") || t.starts_with("<!--"))
        && text.contains("<robot")
}

/// Deepest element nesting a URDF may have (a URDF is about five deep: robot, link, collision,
/// geometry, box): deeper is refused before any parser recurses into it (200 000 nested
/// elements once overflowed the stack after 45 s).
pub const MAX_XML_DEPTH: usize = 32;
/// Most XML elements a URDF may hold (a legged robot's has a few hundred to a few thousand).
pub const MAX_XML_ELEMENTS: usize = 200_000;
/// Most `<link>`s before fixed joints are merged (at most [`super::spec::MAX_LINKS`] moving
/// bodies remain after; 10 000 links on fixed joints once took minutes).
pub const MAX_URDF_LINKS: usize = 1024;
/// Most vertices one mesh file may give (before repeated ones are dropped): a 64 MiB binary STL
/// holds ≈ 4 million.
pub const MAX_MESH_VERTICES: usize = 1_000_000;

/// The element nesting depth and element count of `text`, read by a linear scan of its tags
/// (comments, CDATA, declarations and quoted attribute values skipped), so that a file no
/// parser should recurse into is refused first. Not a parser: it only bounds what one would see.
pub fn xml_depth_and_elements(text: &str) -> (usize, usize) {
    let b = text.as_bytes();
    let (mut depth, mut deepest, mut elements, mut i) = (0usize, 0usize, 0usize, 0usize);
    let skip_to = |from: usize, end: &str| {
        text[from..]
            .find(end)
            .map_or(b.len(), |k| from + k + end.len())
    };
    while i < b.len() {
        if b[i] != b'<' {
            i += 1;
            continue;
        }
        let rest = &text[i..];
        if rest.starts_with("<!--") {
            i = skip_to(i, "-->");
        } else if rest.starts_with("<![CDATA[") {
            i = skip_to(i, "]]>");
        } else if rest.starts_with("<?") {
            i = skip_to(i, "?>");
        } else if rest.starts_with("<!") {
            i = skip_to(i, ">");
        } else if rest.starts_with("</") {
            depth = depth.saturating_sub(1);
            i = skip_to(i, ">");
        } else {
            // An opening tag: to its `>` outside quotes; `/>` closes it at once.
            let mut k = i + 1;
            let mut quote = None;
            while k < b.len() {
                match (quote, b[k]) {
                    (None, b'"' | b'\'') => quote = Some(b[k]),
                    (Some(q), c) if c == q => quote = None,
                    (None, b'>') => break,
                    _ => {}
                }
                k += 1;
            }
            elements += 1;
            if !(k > i + 1 && b[k - 1] == b'/') {
                depth += 1;
                deepest = deepest.max(depth);
            }
            i = k + 1;
        }
    }
    (deepest, elements)
}

/// The URDF text's nesting and element count against the caps above, before any parser reads
/// it.
fn check_text_size(text: &str) -> Result<(), (String, String)> {
    let (depth, elements) = xml_depth_and_elements(text);
    if depth > MAX_XML_DEPTH {
        return Err((
            "robot".into(),
            format!("elements nest {depth} deep; at most {MAX_XML_DEPTH}"),
        ));
    }
    if elements > MAX_XML_ELEMENTS {
        return Err((
            "robot".into(),
            format!("{elements} XML elements; at most {MAX_XML_ELEMENTS}"),
        ));
    }
    Ok(())
}

/// The parsed URDF's links and each link's shapes against the caps above.
fn check_doc_size(doc: &roxmltree::Document) -> Result<(), (String, String)> {
    let links: Vec<_> = doc
        .root_element()
        .children()
        .filter(|n| n.has_tag_name("link"))
        .collect();
    if links.len() > MAX_URDF_LINKS {
        return Err((
            "link".into(),
            format!("{} links; at most {MAX_URDF_LINKS}", links.len()),
        ));
    }
    for l in links {
        for tag in ["collision", "visual"] {
            let n = l.children().filter(|c| c.has_tag_name(tag)).count();
            if n > super::spec::MAX_SHAPES_PER_LINK {
                let name = printable(l.attribute("name").unwrap_or("?"));
                return Err((
                    format!("link {name}"),
                    format!(
                        "{n} <{tag}> elements; at most {}",
                        super::spec::MAX_SHAPES_PER_LINK
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// The URDF attributes that hold numbers: (element, attribute, how many numbers; 0 for any).
const NUMERIC_ATTRIBUTES: &[(&str, &str, usize)] = &[
    ("origin", "xyz", 3),
    ("origin", "rpy", 3),
    ("axis", "xyz", 3),
    ("limit", "lower", 1),
    ("limit", "upper", 1),
    ("limit", "effort", 1),
    ("limit", "velocity", 1),
    ("mass", "value", 1),
    ("inertia", "ixx", 1),
    ("inertia", "ixy", 1),
    ("inertia", "ixz", 1),
    ("inertia", "iyy", 1),
    ("inertia", "iyz", 1),
    ("inertia", "izz", 1),
    ("box", "size", 3),
    ("cylinder", "radius", 1),
    ("cylinder", "length", 1),
    ("capsule", "radius", 1),
    ("capsule", "length", 1),
    ("sphere", "radius", 1),
    ("mesh", "scale", 3),
    ("dynamics", "damping", 1),
    ("dynamics", "friction", 1),
    ("mimic", "multiplier", 1),
    ("mimic", "offset", 1),
    ("safety_controller", "soft_lower_limit", 1),
    ("safety_controller", "soft_upper_limit", 1),
    ("safety_controller", "k_position", 1),
    ("safety_controller", "k_velocity", 1),
    ("color", "rgba", 4),
];

/// The first number of a URDF that does not read, named by its place: the link or joint that
/// holds it, the element and attribute, the text and the line (`joint knee_l <limit lower>:
/// "-1.57." is not a number, line 115`); None where every number reads, or where the text is
/// not XML that roxmltree parses (urdf-rs's own message then stands).
fn bad_number(doc: &roxmltree::Document, text: &str) -> Option<String> {
    let skipped = text.len() - doc.input_text().len();
    let lines_before = text[..skipped].matches('\n').count() as u32;
    for node in doc.descendants().filter(|n| n.is_element()) {
        let tag = node.tag_name().name();
        for &(_, attr, count) in NUMERIC_ATTRIBUTES.iter().filter(|(t, _, _)| *t == tag) {
            let Some(a) = node.attributes().find(|a| a.name() == attr) else {
                continue;
            };
            let value = a.value();
            let words: Vec<&str> = value.split_whitespace().collect();
            let numbers: Vec<Option<f64>> = words.iter().map(|w| w.parse::<f64>().ok()).collect();
            let what = if numbers.iter().any(Option::is_none) || words.is_empty() {
                if count == 1 {
                    "is not a number"
                } else {
                    "is not a list of numbers"
                }
            } else if numbers.iter().flatten().any(|v| !v.is_finite()) {
                "is not finite"
            } else if count > 1 && words.len() != count {
                match count {
                    3 => "needs three numbers",
                    _ => "needs four numbers",
                }
            } else {
                continue;
            };
            let owner = node
                .ancestors()
                .find(|n| n.has_tag_name("link") || n.has_tag_name("joint"))
                .map(|n| {
                    let name = n.attribute("name").unwrap_or("?");
                    format!("{} {} ", n.tag_name().name(), printable(name))
                })
                .unwrap_or_default();
            let line = doc.text_pos_at(a.range().start).row + lines_before;
            return Some(format!(
                "{owner}<{tag} {attr}>: \"{}\" {what}, line {line}",
                printable(value)
            ));
        }
    }
    None
}

/// A URDF's text as roxmltree reads it (a DTD allowed, as urdf-rs allows it; blank lines before
/// the `<?xml?>` declaration skipped, as urdf-rs and Bullet skip them): the one parse
/// behind the checks urdf-rs does not make (numbers by place, limitless revolute joints, the
/// `<chaoslab>` element) and the loader's test for foreign XML.
pub fn parse_xml(text: &str) -> Result<roxmltree::Document<'_>, roxmltree::Error> {
    let options = roxmltree::ParsingOptions {
        allow_dtd: true,
        ..roxmltree::ParsingOptions::default()
    };
    roxmltree::Document::parse_with_options(text.trim_start(), options)
}

/// The names of the revolute joints whose `<limit>` (or its absence) gives neither `lower` nor
/// `upper`.
fn revolutes_without_limits(doc: &roxmltree::Document) -> std::collections::BTreeSet<String> {
    doc.root_element()
        .children()
        .filter(|n| n.has_tag_name("joint") && n.attribute("type") == Some("revolute"))
        .filter(|j| {
            !j.children().any(|l| {
                l.has_tag_name("limit")
                    && (l.attribute("lower").is_some() || l.attribute("upper").is_some())
            })
        })
        .filter_map(|j| j.attribute("name").map(str::to_string))
        .collect()
}

/// `text` with control characters (a terminal's escape sequences) shown as escapes.
fn printable(text: &str) -> String {
    text.chars()
        .flat_map(|c| {
            if c.is_control() {
                c.escape_default().collect::<Vec<_>>()
            } else {
                vec![c]
            }
        })
        .collect()
}

/// A rigid pose in f64.
#[derive(Debug, Clone, Copy)]
struct Frame {
    t: DVec3,
    r: DQuat,
}

impl Frame {
    const IDENTITY: Frame = Frame {
        t: DVec3::ZERO,
        r: DQuat::IDENTITY,
    };
    fn of(p: &urdf_rs::Pose) -> Frame {
        Frame {
            t: DVec3::from_array(p.xyz.0),
            r: DQuat::from_euler(EulerRot::ZYX, p.rpy[2], p.rpy[1], p.rpy[0]),
        }
    }
    fn then(self, o: Frame) -> Frame {
        Frame {
            t: self.t + self.r * o.t,
            r: (self.r * o.r).normalize(),
        }
    }
}

/// (roll, pitch, yaw) of a rotation, the inverse of R = Rz·Ry·Rx; exact zeros kept.
fn rpy_of(r: DQuat) -> [f64; 3] {
    let (yaw, pitch, roll) = r.to_euler(EulerRot::ZYX);
    [roll, pitch, yaw].map(|v| if v.abs() < 1e-12 { 0.0 } else { v })
}

fn clean3(v: DVec3) -> [f64; 3] {
    v.to_array().map(|x| if x.abs() < 1e-12 { 0.0 } else { x })
}

/// What a URDF cannot say, from its `<chaoslab>` element (as `<gazebo>` or `<mujoco>` carry
/// their simulators' settings): `<fluid>` makes the robot a fluid robot (the strip drag's
/// `density_kg_m3`, `drag_coefficient`, `samples_per_face`), `<muscle>` sets every unit's
/// muscle (`alpha_nm`, `beta_nm`, `gamma`, `delta_nms`, `k_reflex`; without it a fluid robot
/// takes the swimmer's), and `<spring joint=…>` makes that `continuous` joint a passive sprung
/// hinge (`stiffness_nm_per_rad`, `cubic_nm_per_rad3`, `damping_nms`).
#[derive(Debug, Default)]
struct Extension {
    hydro: Option<crate::sim::hydro::HydroParams>,
    muscle: Option<MuscleParams>,
    springs: BTreeMap<String, super::spec::SpringSpec>,
    /// The hinges a spherical joint became ([`split_spherical`]).
    spherical_hinges: std::collections::BTreeSet<String>,
}

fn extension(
    text: &str,
    parsed: &Result<roxmltree::Document, roxmltree::Error>,
) -> Result<Extension, (String, String)> {
    let mut ext = Extension::default();
    // Only a URDF that has the element needs roxmltree to parse it, so the URDFs urdf-rs
    // accepts and roxmltree does not load as before.
    if !text.contains("<chaoslab") {
        return Ok(ext);
    }
    let doc = parsed
        .as_ref()
        .map_err(|e| ("robot".to_string(), format!("not well-formed XML: {e}")))?;
    let mut found = doc
        .root_element()
        .children()
        .filter(|n| n.has_tag_name("chaoslab"));
    let Some(el) = found.next() else {
        return Ok(ext);
    };
    if found.next().is_some() {
        return Err((
            "chaoslab".into(),
            "appears twice: put everything in one <chaoslab> element".into(),
        ));
    }
    let num = |n: roxmltree::Node, key: &str, default: Option<f64>| {
        let tag = n.tag_name().name().to_string();
        match (n.attribute(key), default) {
            (Some(v), _) => v
                .trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    (
                        format!("chaoslab.{tag}.{key}"),
                        format!("`{v}` is not a number"),
                    )
                }),
            (None, Some(d)) => Ok(d),
            (None, None) => Err((format!("chaoslab.{tag}.{key}"), "is missing".to_string())),
        }
    };
    for n in el.children().filter(|n| n.is_element()) {
        match n.tag_name().name() {
            "fluid" => {
                let d = crate::sim::hydro::HydroParams::default();
                let samples = num(n, "samples_per_face", Some(d.samples_per_face as f64))?;
                if samples.fract() != 0.0 || !(1.0..=64.0).contains(&samples) {
                    return Err((
                        "chaoslab.fluid.samples_per_face".into(),
                        "allowed a whole number 1 to 64".into(),
                    ));
                }
                ext.hydro = Some(crate::sim::hydro::HydroParams {
                    density_kg_m3: num(n, "density_kg_m3", Some(d.density_kg_m3))?,
                    drag_coefficient: num(n, "drag_coefficient", Some(d.drag_coefficient))?,
                    samples_per_face: samples as usize,
                });
            }
            "muscle" => {
                ext.muscle = Some(MuscleParams {
                    alpha_nm: num(n, "alpha_nm", None)?,
                    beta_nm: num(n, "beta_nm", None)?,
                    gamma: num(n, "gamma", None)?,
                    delta_nms: num(n, "delta_nms", None)?,
                    k_reflex: num(n, "k_reflex", None)?,
                })
            }
            "spring" => {
                let joint = n.attribute("joint").ok_or_else(|| {
                    (
                        "chaoslab.spring.joint".to_string(),
                        "is missing".to_string(),
                    )
                })?;
                ext.springs.insert(
                    joint.to_string(),
                    super::spec::SpringSpec {
                        stiffness_nm_per_rad: num(n, "stiffness_nm_per_rad", None)?,
                        cubic_nm_per_rad3: num(n, "cubic_nm_per_rad3", Some(0.0))?,
                        damping_nms: num(n, "damping_nms", None)?,
                    },
                );
            }
            other => {
                return Err((
                    format!("chaoslab.{other}"),
                    "unknown: <chaoslab> takes <fluid>, <muscle> and <spring>".into(),
                ))
            }
        }
    }
    Ok(ext)
}

/// Mass, centre of mass and inertia about it, in some body frame.
#[derive(Debug, Clone, Copy)]
struct Mass {
    m: f64,
    c: DVec3,
    i: DMat3,
}

impl Mass {
    fn combine(a: Mass, b: Mass) -> Mass {
        let m = a.m + b.m;
        if m <= 0.0 {
            return Mass {
                m: 0.0,
                c: DVec3::ZERO,
                i: DMat3::ZERO,
            };
        }
        let c = (a.c * a.m + b.c * b.m) / m;
        let shift = |x: &Mass| {
            let d = x.c - c;
            x.i + (DMat3::IDENTITY * d.length_squared()
                - DMat3::from_cols(d * d.x, d * d.y, d * d.z))
                * x.m
        };
        Mass {
            m,
            c,
            i: shift(&a) + shift(&b),
        }
    }
}

/// The quadruped's hip: the reference load of the muscle rule.
fn reference_inertia_kg_m2() -> f64 {
    let text = super::spec::builtin_robot("quadruped").unwrap_or_default();
    RobotSpec::parse(text, "quadruped")
        .ok()
        .and_then(|q| {
            let hip = q.link_index("upper_1")?;
            Some(super::geometry::joint_inertia_kg_m2(&q, hip))
        })
        .unwrap_or(1.0)
}

/// The muscle of a joint by the quadruped's rules. `inertia_kg_m2` is what the joint turns
/// ([`super::geometry::joint_inertia_kg_m2`]), `reference_kg_m2` the same for the
/// quadruped's hip, `support_nm` the torque the joint must hold for the robot to stand. α is
/// the hip's scaled by the inertia ratio, or the support torque where that is more (at full
/// activation the pair then holds twice the robot's standing share); Φ = `range_rad`, so
/// β = 2α/(γΦ); δ keeps the hip's damping ratio (δ ∝ √(αI)); γ and k_m are the quadruped's.
/// Two caps keep the explicit muscle stable at the step [`crate::sim::DT_S`]: the stiffness
/// frequency √(2α/(ΦI)) ≤ 0.5/dt and δ ≤ 0.5·I/dt. The quadruped's own hip gets Table 2 back.
pub fn muscle_rule(
    range_rad: f64,
    inertia_kg_m2: f64,
    reference_kg_m2: f64,
    support_nm: f64,
) -> MuscleParams {
    let q = MuscleParams::quadruped();
    let dt = crate::sim::DT_S;
    let load = inertia_kg_m2 / reference_kg_m2;
    let alpha_cap = 0.125 * range_rad * inertia_kg_m2 / (dt * dt);
    let alpha_nm = (q.alpha_nm * load).max(support_nm).min(alpha_cap);
    let delta_cap = 0.5 * inertia_kg_m2 / dt;
    MuscleParams {
        alpha_nm,
        beta_nm: 2.0 * alpha_nm / (q.gamma * range_rad),
        gamma: q.gamma,
        delta_nms: (q.delta_nms * (load * alpha_nm / q.alpha_nm).sqrt()).min(delta_cap),
        k_reflex: q.k_reflex,
    }
}

/// One rigid body of an imported URDF: a link and the links fixed to it.
struct Body {
    /// The URDF link it is named after (its first member).
    link: usize,
    /// The parent body.
    parent: Option<usize>,
    /// The URDF joint that carries it.
    joint: Option<usize>,
    /// The joint frame in the parent body.
    at: Frame,
    /// Its URDF links and their frames in the body.
    members: Vec<(usize, Frame)>,
}

/// Each body's limb (1, 2, …): the subtrees below the root, or each joint of a single chain (or
/// of a robot with fewer than two subtrees). Returns the number of subtrees below the root.
fn assign_limbs(bodies: &[Body], links: &mut [LinkSpec]) -> usize {
    let top: Vec<usize> = (1..links.len())
        .filter(|&k| bodies[k].parent == Some(0))
        .collect();
    let limb_root = |mut k: usize| {
        while bodies[k].parent != Some(0) {
            k = bodies[k].parent.unwrap_or(0);
        }
        k
    };
    let chain = bodies
        .iter()
        .enumerate()
        .all(|(k, _)| bodies.iter().filter(|b| b.parent == Some(k)).count() <= 1);
    for (k, link) in links.iter_mut().enumerate().skip(1) {
        link.limb = Some(if chain || top.len() < 2 {
            k
        } else {
            1 + top.iter().position(|&t| t == limb_root(k)).unwrap_or(0)
        });
    }
    top.len()
}

/// A ground robot's muscles (by [`muscle_rule`], unless the extension gave them), its damage
/// handles (`<joint> off` per motor joint, `limb k off` per limb) and body length, validated.
fn ground_robot(
    mut spec: RobotSpec,
    bodies: &[Body],
    joint_names: &[String],
    muscle: Option<MuscleParams>,
    subtrees: usize,
    source_name: &str,
    notes: Vec<String>,
) -> Result<UrdfImport, RobotError> {
    if let Some(m) = muscle {
        spec.muscle = m;
    }
    let reference = reference_inertia_kg_m2();
    // The weight each subtree below the root stands on: the robot's over their number.
    let weight_n =
        spec.links.iter().map(|l| l.mass_kg).sum::<f64>() * 9.81 / subtrees.max(1) as f64;
    for (k, body) in bodies.iter().enumerate().skip(1) {
        let inertia = super::geometry::joint_inertia_kg_m2(&spec, k);
        let support = super::geometry::support_moment_nm(&spec, k, weight_n);
        if let Some(j) = spec.links[k].joint.as_mut().filter(|_| muscle.is_none()) {
            j.muscle = Some(muscle_rule(j.range_rad, inertia, reference, support));
        }
        let joint_name = body
            .joint
            .map_or(String::new(), |ji| joint_names[ji].clone());
        spec.damages.push(DamageSpec::DisableJoint {
            label: format!("{joint_name} off"),
            link: spec.links[k].name.clone(),
        });
    }
    // One `limb k off` per limb, at its first link: the limb and all below it come off.
    for k in 1..=spec.limb_count() {
        if let Some(first) = spec.links.iter().find(|l| l.limb == Some(k)) {
            spec.damages.push(DamageSpec::RemoveLimb {
                label: format!("limb {k} off"),
                link: first.name.clone(),
            });
        }
    }
    spec.body_length_m = super::geometry::rest_extent_x_m(&spec).max(0.05);
    spec.validate(source_name)?;
    Ok(UrdfImport { spec, notes })
}

/// Builds the error of an invalid URDF.
fn invalid(source_name: &str, field: String, message: String) -> RobotError {
    RobotError::Invalid {
        source_name: source_name.to_string(),
        field,
        message,
    }
}

/// The URDF's tree: each link's parent joint and children, and the root link.
struct Tree {
    parent_joint: Vec<Option<usize>>,
    children: Vec<Vec<usize>>,
    root: usize,
}

/// The tree of `robot`'s joints, each joint checked (its type, `<mimic>`, its links) and the
/// ignored elements noted.
fn tree(
    robot: &urdf_rs::Robot,
    index: &BTreeMap<&str, usize>,
    ext: &Extension,
    notes: &mut Vec<String>,
    source_name: &str,
) -> Result<Tree, RobotError> {
    let bad = |field: String, message: String| invalid(source_name, field, message);
    let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    for (ji, j) in robot.joints.iter().enumerate() {
        let field = format!("joint {}", j.name);
        use urdf_rs::JointType as T;
        match j.joint_type {
            T::Revolute | T::Fixed | T::Continuous => {}
            ref other => {
                return Err(bad(
                    field,
                    format!(
                        "is {}: only revolute and fixed joints are supported",
                        format!("{other:?}").to_lowercase()
                    ),
                ))
            }
        }
        if j.mimic.is_some() {
            return Err(bad(
                field,
                "has <mimic>: coupled joints are not supported; without it the joint gets a motor \
                 unit of its own"
                    .into(),
            ));
        }
        for (what, present) in [
            (
                "dynamics",
                j.dynamics.is_some() && !ext.springs.contains_key(&j.name),
            ),
            ("safety_controller", j.safety_controller.is_some()),
            ("calibration", j.calibration.is_some()),
        ] {
            if present {
                notes.push(format!("joint `{}`: ignored <{what}>", j.name));
            }
        }
        let (Some(&p), Some(&c)) = (
            index.get(j.parent.link.as_str()),
            index.get(j.child.link.as_str()),
        ) else {
            return Err(bad(
                field,
                format!(
                    "joins `{}` to `{}`, and one of them is no <link>",
                    j.parent.link, j.child.link
                ),
            ));
        };
        if parent_joint[c].is_some() {
            return Err(bad(
                field,
                format!("link `{}` is the child of two joints", j.child.link),
            ));
        }
        parent_joint[c] = Some(ji);
        children[p].push(c);
    }
    let roots: Vec<usize> = (0..robot.links.len())
        .filter(|&i| parent_joint[i].is_none())
        .collect();
    let &[root] = roots.as_slice() else {
        return Err(bad(
            "joint".into(),
            if roots.is_empty() {
                "the joints form a loop: a robot is a tree".into()
            } else {
                let names: Vec<&str> = roots
                    .iter()
                    .map(|&i| robot.links[i].name.as_str())
                    .collect();
                format!(
                    "the links are not one tree: {} have no parent joint",
                    names.join(", ")
                )
            },
        ));
    };

    Ok(Tree {
        parent_joint,
        children,
        root,
    })
}

/// Depth first from the root: each link's body (itself after a revolute joint, its parent's
/// body after a fixed one) and its frame in that body.
fn bodies(
    robot: &urdf_rs::Robot,
    index: &BTreeMap<&str, usize>,
    t: &Tree,
    source_name: &str,
) -> Result<Vec<Body>, RobotError> {
    let bad = |field: String, message: String| invalid(source_name, field, message);
    let (parent_joint, children, root) = (&t.parent_joint, &t.children, t.root);
    let mut bodies: Vec<Body> = vec![Body {
        link: root,
        parent: None,
        joint: None,
        at: Frame::IDENTITY,
        members: vec![(root, Frame::IDENTITY)],
    }];
    let mut body_of = vec![0usize; robot.links.len()];
    let mut frame_in_body = vec![Frame::IDENTITY; robot.links.len()];
    let mut stack: Vec<usize> = children[root].iter().rev().copied().collect();
    let mut seen = 1;
    while let Some(c) = stack.pop() {
        seen += 1;
        let Some(ji) = parent_joint[c] else { continue };
        let j = &robot.joints[ji];
        let p = index[j.parent.link.as_str()];
        let at = frame_in_body[p].then(Frame::of(&j.origin));
        if j.joint_type == urdf_rs::JointType::Fixed {
            body_of[c] = body_of[p];
            frame_in_body[c] = at;
            bodies[body_of[p]].members.push((c, at));
        } else {
            body_of[c] = bodies.len();
            frame_in_body[c] = Frame::IDENTITY;
            bodies.push(Body {
                link: c,
                parent: Some(body_of[p]),
                joint: Some(ji),
                at,
                members: vec![(c, Frame::IDENTITY)],
            });
        }
        stack.extend(children[c].iter().rev());
    }
    if seen != robot.links.len() {
        return Err(bad(
            "joint".into(),
            "the joints form a loop: a robot is a tree".into(),
        ));
    }
    if bodies.len() > super::spec::MAX_LINKS {
        return Err(bad(
            "link".into(),
            format!(
                "{} moving bodies after merging fixed joints; at most {}",
                bodies.len(),
                super::spec::MAX_LINKS
            ),
        ));
    }

    Ok(bodies)
}

/// Body `b`'s shapes (its members' collision geometry, else their visual) and its mass
/// properties, in the body's frame.
fn shapes_and_mass(
    robot: &urdf_rs::Robot,
    b: &Body,
    meshes: &dyn Fn(&str) -> Result<Vec<u8>, String>,
    source_name: &str,
    notes: &mut Vec<String>,
) -> Result<(Vec<ShapeSpec>, Mass), RobotError> {
    let bad = |field: String, message: String| invalid(source_name, field, message);
    let mut shapes = Vec::new();
    let mut mass = Mass {
        m: 0.0,
        c: DVec3::ZERO,
        i: DMat3::ZERO,
    };
    for &(li, f) in &b.members {
        let l = &robot.links[li];
        let geometry: Vec<(&urdf_rs::Pose, &urdf_rs::Geometry)> = if l.collision.is_empty() {
            l.visual.iter().map(|v| (&v.origin, &v.geometry)).collect()
        } else {
            l.collision
                .iter()
                .map(|c| (&c.origin, &c.geometry))
                .collect()
        };
        let first_shape = shapes.len();
        for (origin, g) in geometry {
            if let Some(s) = shape(g, f.then(Frame::of(origin)), meshes)
                .map_err(|e| bad(format!("link {}", l.name), e))?
            {
                shapes.push(s);
            }
        }
        let inertial = &l.inertial;
        if inertial.mass.value < 0.0 || !inertial.mass.value.is_finite() {
            return Err(bad(
                format!("link {}", l.name),
                "<mass> must be finite and ≥ 0".into(),
            ));
        }
        if inertial.mass.value > 0.0 {
            let fi = f.then(Frame::of(&inertial.origin));
            let t = &inertial.inertia;
            let local = DMat3::from_cols(
                DVec3::new(t.ixx, t.ixy, t.ixz),
                DVec3::new(t.ixy, t.iyy, t.iyz),
                DVec3::new(t.ixz, t.iyz, t.izz),
            );
            let r = DMat3::from_quat(fi.r);
            let mut i = r * local * r.transpose();
            let tensor = [t.ixx, t.iyy, t.izz, t.ixy, t.ixz, t.iyz];
            let finite = tensor.iter().all(|v| v.is_finite());
            if finite && !super::spec::physical_inertia(&tensor) && shapes.len() > first_shape {
                // As Bullet does by default: a tensor no body can have (all zeros, say) gives way
                // to the link's shapes filled uniformly to its mass, about its centre of mass.
                let (_, fill) = super::geometry::uniform_fill(
                    shapes[first_shape..].iter(),
                    inertial.mass.value as f32,
                    1.0,
                );
                i = DMat3::from_cols_array(&fill.to_cols_array().map(f64::from));
                notes.push(format!(
                    "link `{}`: its <inertia> is no body's tensor (ixx {} iyy {} izz {}): \
                     taken from its shapes filled uniformly to its mass",
                    printable(&l.name),
                    t.ixx,
                    t.iyy,
                    t.izz
                ));
            }
            mass = Mass::combine(
                mass,
                Mass {
                    m: inertial.mass.value,
                    c: fi.t,
                    i,
                },
            );
        }
    }
    Ok((shapes, mass))
}

/// The joint that carries body `b`, as a [`JointSpec`]: a motor hinge over its `<limit>`, or a
/// sprung fin where the extension gives its joint a spring.
fn body_joint(
    robot: &urdf_rs::Robot,
    b: &Body,
    ext: &Extension,
    source_name: &str,
) -> Result<Option<JointSpec>, RobotError> {
    let bad = |field: String, message: String| invalid(source_name, field, message);
    let joint = b.joint.map(|ji| {
        let j = &robot.joints[ji];
        let axis = DVec3::from_array(j.axis.xyz.0).normalize_or_zero();
        (j, axis)
    });
    let joint = match joint {
        None => None,
        Some((j, axis)) => {
            let field = format!("joint {}", j.name);
            if axis == DVec3::ZERO {
                return Err(bad(field, "<axis xyz> is zero".into()));
            }
            if let Some(&spring) = ext.springs.get(&j.name) {
                if j.joint_type != urdf_rs::JointType::Continuous {
                    return Err(bad(
                        field,
                        "has a <chaoslab> spring: a sprung passive hinge is `continuous` \
                         (it has no stop)"
                            .into(),
                    ));
                }
                let mut rpy = rpy_of(b.at.r);
                rpy.iter_mut().for_each(|a| *a = wrap_pi(*a));
                Some(JointSpec {
                    anchor_m: clean3(b.at.t),
                    rpy_rad: rpy,
                    axis: clean3(axis),
                    range_rad: 0.0,
                    centre_rad: 0.0,
                    stops_rad: None,
                    continuous: false,
                    motor: false,
                    muscle: None,
                    spring: Some(spring),
                })
            } else {
                let continuous = j.joint_type == urdf_rs::JointType::Continuous;
                let (lo, hi) = (j.limit.lower, j.limit.upper);
                let limited = lo.is_finite() && hi.is_finite() && lo < hi;
                if !(continuous || limited) {
                    return Err(bad(
                        field,
                        format!("a revolute joint needs <limit lower < upper> (has {lo}, {hi})"),
                    ));
                }
                let (range, centre, stops) = if ext.spherical_hinges.contains(&j.name) {
                    (WIDE_JOINT_RANGE_RAD, 0.0, Some([lo, hi]))
                } else {
                    motor_range(continuous, lo, hi)
                        .map_err(|message| bad(field.clone(), message))?
                };
                let mut rpy = rpy_of(b.at.r);
                if ext.hydro.is_some() {
                    rpy.iter_mut().for_each(|a| *a = wrap_pi(*a));
                }
                Some(JointSpec {
                    anchor_m: clean3(b.at.t),
                    rpy_rad: rpy,
                    axis: clean3(axis),
                    range_rad: range,
                    centre_rad: centre,
                    stops_rad: stops,
                    continuous,
                    motor: true,
                    muscle: None,
                    spring: None,
                })
            }
        }
    };
    Ok(joint)
}

/// A spherical joint's hinges stop at ± this (rad): 0.45π keeps the middle hinge 0.05π from
/// the pose where the first and last axes line up (a gimbal lock: the three hinges would lose a
/// direction, and the engine's mass matrix its rank).
pub const SPHERICAL_STOP_RAD: f64 = 0.45 * std::f64::consts::PI;

/// Each spherical joint `J` (parent `P`, child `C`) as three hinges in series, the documented
/// order: `J_x` about the joint frame's x (P to a new link `C_x`), then `J_y` about y (to `C_y`),
/// then `J_z` about z (to `C`), so that C's frame is the joint frame times Rx·Ry·Rz — the zero
/// pose is the file's. The two new links are joint frames: a 5 mm ball at the joint of a
/// thousandth of C's mass (at least 1 g). Each hinge is a motor unit working over
/// ±[`WIDE_JOINT_RANGE_RAD`] with stops at ±[`SPHERICAL_STOP_RAD`]. Returns the hinges' names.
fn split_spherical(
    robot: &mut urdf_rs::Robot,
    notes: &mut Vec<String>,
) -> std::collections::BTreeSet<String> {
    let mut hinges = std::collections::BTreeSet::new();
    let spherical: Vec<usize> = (0..robot.joints.len())
        .filter(|&i| robot.joints[i].joint_type == urdf_rs::JointType::Spherical)
        .collect();
    for ji in spherical {
        let j = robot.joints[ji].clone();
        let child_mass = robot
            .links
            .iter()
            .find(|l| l.name == j.child.link)
            .map_or(1.0, |l| l.inertial.mass.value);
        let m = (1e-3 * child_mass).max(1e-3);
        let r = 0.005;
        let ball = urdf_rs::Geometry::Sphere { radius: r };
        let frame_link = |name: String| urdf_rs::Link {
            name,
            inertial: urdf_rs::Inertial {
                origin: urdf_rs::Pose::default(),
                mass: urdf_rs::Mass { value: m },
                inertia: urdf_rs::Inertia {
                    ixx: 0.4 * m * r * r,
                    iyy: 0.4 * m * r * r,
                    izz: 0.4 * m * r * r,
                    ..urdf_rs::Inertia::default()
                },
            },
            visual: Vec::new(),
            collision: vec![urdf_rs::Collision {
                name: None,
                origin: urdf_rs::Pose::default(),
                geometry: ball.clone(),
            }],
        };
        let cx = format!("{}_x", j.child.link);
        let cy = format!("{}_y", j.child.link);
        robot.links.push(frame_link(cx.clone()));
        robot.links.push(frame_link(cy.clone()));
        let hinge = |suffix: &str, parent: &str, child: &str, axis: [f64; 3], origin| {
            let mut h = j.clone();
            h.name = format!("{}_{suffix}", j.name);
            h.joint_type = urdf_rs::JointType::Revolute;
            h.origin = origin;
            h.parent = urdf_rs::LinkName {
                link: parent.to_string(),
            };
            h.child = urdf_rs::LinkName {
                link: child.to_string(),
            };
            h.axis = urdf_rs::Axis {
                xyz: urdf_rs::Vec3(axis),
            };
            h.limit = urdf_rs::JointLimit {
                lower: -SPHERICAL_STOP_RAD,
                upper: SPHERICAL_STOP_RAD,
                ..j.limit.clone()
            };
            h
        };
        let jx = hinge("x", &j.parent.link, &cx, [1.0, 0.0, 0.0], j.origin.clone());
        let jy = hinge("y", &cx, &cy, [0.0, 1.0, 0.0], urdf_rs::Pose::default());
        let jz = hinge(
            "z",
            &cy,
            &j.child.link,
            [0.0, 0.0, 1.0],
            urdf_rs::Pose::default(),
        );
        notes.push(format!(
            "joint `{}`: spherical, taken as three hinges `{}`, `{}`, `{}` (about the joint's x, \
             y, z)",
            printable(&j.name),
            printable(&jx.name),
            printable(&jy.name),
            printable(&jz.name)
        ));
        for h in [&jx, &jy, &jz] {
            hinges.insert(h.name.clone());
        }
        robot.joints[ji] = jx;
        robot.joints.push(jy);
        robot.joints.push(jz);
    }
    hinges
}

/// The half-width Φ (rad) of a wide or continuous motor joint's working range: the paper
/// quadruped's hip range, 0.15π (Table 2; its muscle's Φ = 2α/(βγ)).
pub const WIDE_JOINT_RANGE_RAD: f64 = 0.15 * std::f64::consts::PI;

/// A motor joint's working range (half-width Φ, centre) and its stops beyond it, from its URDF
/// type and limits. A joint whose limits stay within (−π, π) works over all of them (Φ half
/// their width, about their middle: the stops are centre ± Φ). A continuous joint, or one whose
/// limits reach ±π or beyond (A1's thigh −1.05…4.19, Spirit 40's ±2π), works over
/// ±[`WIDE_JOINT_RANGE_RAD`] about its zero pose — the pose its maker drew, moved inside the
/// limits where they are nearer than that — and keeps its limits (none if continuous) as stops;
/// its angle is a generalised coordinate, unwrapped.
fn motor_range(
    continuous: bool,
    lower: f64,
    upper: f64,
) -> Result<(f64, f64, Option<[f64; 2]>), String> {
    let (range, centre) = ((upper - lower) / 2.0, (upper + lower) / 2.0);
    if !continuous && centre.abs() + range < std::f64::consts::PI {
        return Ok((range, centre, None));
    }
    let phi = WIDE_JOINT_RANGE_RAD;
    if continuous {
        return Ok((phi, 0.0, None));
    }
    if upper - lower > 64.0 * std::f64::consts::PI {
        return Err(format!(
            "its limits {lower}, {upper} span more than 32 turns: make it continuous"
        ));
    }
    let phi = phi.min(range);
    let centre = 0.0f64.clamp(lower + phi, upper - phi);
    // The working range must stay within (−π, π) of the zero pose.
    if centre.abs() + phi >= std::f64::consts::PI {
        return Err(format!(
            "its limits {lower}, {upper} put its zero pose more than π − Φ from its range: \
             the working range must stay within (−π, π)"
        ));
    }
    Ok((phi, centre, Some([lower, upper])))
}

/// Body `bi` of `bodies` as a link of the spec, named `names[bi]`.
fn body_link(
    robot: &urdf_rs::Robot,
    bodies: &[Body],
    names: &[String],
    bi: usize,
    ext: &Extension,
    meshes: &dyn Fn(&str) -> Result<Vec<u8>, String>,
    source_name: &str,
) -> Result<(LinkSpec, Vec<String>), RobotError> {
    let mut notes = Vec::new();
    let bad = |field: String, message: String| invalid(source_name, field, message);
    let b = &bodies[bi];
    let name = names[bi].clone();
    let (shapes, mass) = shapes_and_mass(robot, b, meshes, source_name, &mut notes)?;
    let merged: Vec<&str> = b
        .members
        .iter()
        .map(|&(li, _)| robot.links[li].name.as_str())
        .collect();
    let what = if merged.len() > 1 {
        format!("link {name} (with {} fixed to it)", merged[1..].join(", "))
    } else {
        format!("link {name}")
    };
    if shapes.is_empty() {
        return Err(bad(
            what,
            "has no <collision> or <visual> geometry: a body needs a shape to collide and be \
             drawn"
                .into(),
        ));
    }
    if mass.m <= 0.0 {
        return Err(bad(
            what,
            "has no mass: give it an <inertial> with <mass value> > 0".into(),
        ));
    }
    let diag = [mass.i.x_axis.x, mass.i.y_axis.y, mass.i.z_axis.z];
    if diag.iter().any(|&v| !(v.is_finite() && v > 0.0)) {
        return Err(bad(what, "<inertia> needs ixx, iyy, izz > 0 kg m²".into()));
    }
    let joint = body_joint(robot, b, ext, source_name)?;
    let i = mass.i;
    let mut shapes = shapes.into_iter();
    let first = shapes
        .next()
        .ok_or_else(|| bad(what.clone(), "no shape".into()))?;
    let link = LinkSpec {
        name,
        parent: b.parent.map(|p| names[p].clone()),
        mass_kg: mass.m,
        shape: first,
        more_shapes: shapes.collect(),
        inertia: Some(InertiaSpec {
            com_m: clean3(mass.c),
            inertia_kg_m2: [
                i.x_axis.x, i.y_axis.y, i.z_axis.z, i.y_axis.x, i.z_axis.x, i.z_axis.y,
            ],
        }),
        limb: None,
        joint,
    };
    Ok((link, notes))
}

/// What a URDF cannot say but its import must know before the muscle rule sizes the muscles.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ImportOptions {
    /// The root's orientation at the start ([`RobotSpec::start_rpy_rad`]).
    pub start_rpy_rad: [f64; 3],
}

/// Compiles a URDF. `meshes` returns the bytes of a mesh file as the URDF names it
/// (`filename`, e.g. `package://robot/meshes/leg.stl`), or why it cannot.
pub fn import(
    text: &str,
    source_name: &str,
    meshes: &dyn Fn(&str) -> Result<Vec<u8>, String>,
) -> Result<UrdfImport, RobotError> {
    import_with(text, source_name, meshes, ImportOptions::default())
}

/// [`import`] with `options`.
pub fn import_with(
    text: &str,
    source_name: &str,
    meshes: &dyn Fn(&str) -> Result<Vec<u8>, String>,
    options: ImportOptions,
) -> Result<UrdfImport, RobotError> {
    let bad = |field: String, message: String| invalid(source_name, field, message);
    // One roxmltree parse for every check below that reads the XML itself; where it fails,
    // urdf-rs's own message (or the extension's) stands.
    check_text_size(text).map_err(|(field, message)| bad(field, message))?;
    let parsed = parse_xml(text);
    if let Ok(doc) = &parsed {
        check_doc_size(doc).map_err(|(field, message)| bad(field, message))?;
    }
    if let Some(message) = parsed.as_ref().ok().and_then(|d| bad_number(d, text)) {
        return Err(RobotError::Syntax {
            source_name: source_name.to_string(),
            message,
        });
    }
    let mut robot = urdf_rs::read_from_string(text).map_err(|e| RobotError::Syntax {
        source_name: source_name.to_string(),
        message: format!("not a URDF this reader understands: {e}"),
    })?;
    let mut ext = extension(text, &parsed).map_err(|(field, message)| bad(field, message))?;
    if ext.hydro.is_none() && !ext.springs.is_empty() {
        return Err(bad(
            "chaoslab.spring".into(),
            "springs are for fluid robots: add <fluid/> to <chaoslab>".into(),
        ));
    }
    let mut notes = Vec::new();
    // A revolute joint whose <limit> gives neither lower nor upper (urdf-rs reads 0, 0) has no
    // stops, as Bullet reads it: taken as continuous.
    let open_revolutes = parsed
        .as_ref()
        .map(revolutes_without_limits)
        .unwrap_or_default();
    for j in robot.joints.iter_mut() {
        if j.joint_type == urdf_rs::JointType::Revolute && open_revolutes.contains(&j.name) {
            j.joint_type = urdf_rs::JointType::Continuous;
            notes.push(format!(
                "joint `{}`: revolute without lower and upper limits: taken as continuous",
                printable(&j.name)
            ));
        }
    }
    ext.spherical_hinges = split_spherical(&mut robot, &mut notes);
    for tag in ["transmission", "gazebo"] {
        let n = text.matches(&format!("<{tag}")).count();
        if n > 0 {
            notes.push(format!(
                "ignored {n} <{tag}> element(s): chaoslab drives the joints with its own muscles"
            ));
        }
    }
    if robot.links.is_empty() {
        return Err(bad("robot".into(), "has no <link>".into()));
    }
    let index: BTreeMap<&str, usize> = robot
        .links
        .iter()
        .enumerate()
        .map(|(i, l)| (l.name.as_str(), i))
        .collect();
    if index.len() != robot.links.len() {
        return Err(bad("link".into(), "two links share a name".into()));
    }
    // Joint names become damage handles and plot labels: one name, one joint.
    let mut joint_names = std::collections::BTreeSet::new();
    if let Some(j) = robot
        .joints
        .iter()
        .find(|j| !joint_names.insert(j.name.as_str()))
    {
        return Err(bad(
            format!("joint {}", printable(&j.name)),
            "two joints share this name".into(),
        ));
    }
    let t = tree(&robot, &index, &ext, &mut notes, source_name)?;
    let bodies = bodies(&robot, &index, &t, source_name)?;
    // Shapes and masses per body.
    // A body is named after its first link with mass or geometry (an empty root frame such as
    // `base_footprint` gives way to the `base_link` fixed to it).
    let named = |b: &Body| {
        b.members
            .iter()
            .map(|&(li, _)| &robot.links[li])
            .find(|l| {
                l.inertial.mass.value > 0.0 || !l.collision.is_empty() || !l.visual.is_empty()
            })
            .unwrap_or(&robot.links[b.link])
            .name
            .clone()
    };
    let names: Vec<String> = bodies.iter().map(named).collect();
    let mut links = Vec::with_capacity(bodies.len());
    for bi in 0..bodies.len() {
        let (link, link_notes) = body_link(&robot, &bodies, &names, bi, &ext, meshes, source_name)?;
        links.push(link);
        notes.extend(link_notes);
    }
    if links.len() < 2 {
        return Err(bad(
            "joint".into(),
            "no revolute joint: nothing for a motor unit to drive".into(),
        ));
    }

    let subtrees = assign_limbs(&bodies, &mut links);

    let name = if robot.name.trim().is_empty() {
        source_name.to_string()
    } else {
        robot.name.clone()
    };
    let spec = RobotSpec {
        name,
        description: format!("imported from the URDF `{source_name}`"),
        body_length_m: 1.0,
        environment: Environment::Ground {
            gravity_m_s2: 9.81,
            friction: 1.0,
            solver_iterations: URDF_SOLVER_ITERATIONS,
            fixed_root: false,
        },
        start_rpy_rad: options.start_rpy_rad,
        muscle: MuscleParams::quadruped(),
        links,
        damages: Vec::new(),
    };
    if let Some(hydro) = ext.hydro {
        return fluid_robot(spec, hydro, ext.muscle, source_name, notes);
    }
    let joint_names: Vec<String> = robot.joints.iter().map(|j| j.name.clone()).collect();
    ground_robot(
        spec,
        &bodies,
        &joint_names,
        ext.muscle,
        subtrees,
        source_name,
        notes,
    )
}

/// An angle wrapped into (−π, π] (a yaw of π may come back from a quaternion as −π).
fn wrap_pi(a: f64) -> f64 {
    if a <= -std::f64::consts::PI + 1e-12 {
        a + std::f64::consts::TAU
    } else {
        a
    }
}

/// A URDF with `<chaoslab><fluid>`: a fluid robot. Its muscles are the extension's (or the
/// swimmer's), an `<inertial>` that is just its shapes filled uniformly is dropped (the planar
/// engine fills its boxes), and it gets a swimmer's handles: per limb the distal link at 10 % and
/// the limb removed. Validation then checks what the one engine needs of a swimmer (boxes,
/// hinges about z), naming the link.
fn fluid_robot(
    mut spec: RobotSpec,
    hydro: crate::sim::hydro::HydroParams,
    muscle: Option<MuscleParams>,
    source_name: &str,
    notes: Vec<String>,
) -> Result<UrdfImport, RobotError> {
    spec.environment = Environment::Fluid { hydro };
    spec.muscle = muscle.unwrap_or_else(MuscleParams::swimmer);
    for k in 0..spec.links.len() {
        let Some(given) = spec.links[k].inertia else {
            continue;
        };
        let mut uniform = spec.clone();
        uniform.links[k].inertia = None;
        let fill = super::geometry::link_inertia(&uniform, k);
        let close = |a: &[f64], b: &[f64]| {
            let scale = b.iter().fold(1e-12f64, |m, v| m.max(v.abs()));
            a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-6 * scale)
        };
        if close(&given.com_m, &fill.com_m) && close(&given.inertia_kg_m2, &fill.inertia_kg_m2) {
            spec.links[k].inertia = None;
        }
    }
    for k in 1..=spec.limb_count() {
        let limb: Vec<&LinkSpec> = spec.links.iter().filter(|l| l.limb == Some(k)).collect();
        if let (Some(first), Some(last)) = (limb.first(), limb.last()) {
            let (first, last) = (first.name.clone(), last.name.clone());
            spec.damages.push(DamageSpec::ScaleLink {
                label: "fin 10 %".into(),
                link: last,
                fraction: 0.1,
            });
            spec.damages.push(DamageSpec::RemoveLimb {
                label: "removed".into(),
                link: first,
            });
        }
    }
    spec.body_length_m = super::geometry::rest_extent_x_m(&spec).max(0.05);
    spec.validate(source_name)?;
    Ok(UrdfImport { spec, notes })
}

/// A URDF geometry at `f` in its body (None: a zero-sized placeholder box).
fn shape(
    g: &urdf_rs::Geometry,
    f: Frame,
    meshes: &dyn Fn(&str) -> Result<Vec<u8>, String>,
) -> Result<Option<ShapeSpec>, String> {
    // URDF cylinders and capsules lie along z; ours along x.
    let onto_z = f.r * DQuat::from_rotation_y(-std::f64::consts::FRAC_PI_2);
    let offset_m = clean3(f.t);
    // Sizes before any geometry is built from them (parry3d asserts on a negative radius).
    let positive = |what: &str, v: f64| {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(format!("<{what}> is {v}: sizes must be finite and > 0 m"))
        }
    };
    match g {
        urdf_rs::Geometry::Box { size } if size.0.iter().any(|&v| v != 0.0) => {
            for v in size.0 {
                positive("box size", v)?;
            }
        }
        urdf_rs::Geometry::Cylinder { radius, length } => {
            positive("cylinder radius", *radius)?;
            positive("cylinder length", *length)?;
        }
        urdf_rs::Geometry::Capsule { radius, length } => {
            positive("capsule radius", *radius)?;
            positive("capsule length", *length)?;
        }
        urdf_rs::Geometry::Sphere { radius } => positive("sphere radius", *radius)?,
        urdf_rs::Geometry::Mesh { scale: Some(s), .. } => {
            for v in s.0 {
                if !(v.is_finite() && v != 0.0) {
                    return Err(format!(
                        "<mesh scale> has {v}: each factor must be finite and not 0"
                    ));
                }
            }
        }
        _ => {}
    }
    Ok(Some(match g {
        urdf_rs::Geometry::Box { size } => {
            if size.0.iter().all(|&v| v == 0.0) {
                return Ok(None);
            }
            ShapeSpec::Box {
                half_extents_m: size.0.map(|v| v / 2.0),
                offset_m,
                rpy_rad: rpy_of(f.r),
            }
        }
        urdf_rs::Geometry::Cylinder { radius, length } => ShapeSpec::Cylinder {
            half_height_m: length / 2.0,
            radius_m: *radius,
            offset_m,
            rpy_rad: rpy_of(onto_z),
        },
        urdf_rs::Geometry::Capsule { radius, length } => ShapeSpec::Capsule {
            half_height_m: length / 2.0,
            radius_m: *radius,
            offset_m,
            rpy_rad: rpy_of(onto_z),
        },
        urdf_rs::Geometry::Sphere { radius } => ShapeSpec::Sphere {
            radius_m: *radius,
            offset_m,
        },
        urdf_rs::Geometry::Mesh { filename, scale } => {
            let bytes = meshes(filename).map_err(|e| format!("mesh `{filename}`: {e}"))?;
            let scale = scale.map_or([1.0; 3], |s| s.0);
            let scene = mesh_loader::Loader::<Vec<u8>>::default()
                .load_from_slice_with_reader(&bytes, filename, |p| {
                    Err(std::io::Error::new(
                        std::io::ErrorKind::NotFound,
                        format!("{}: material files are not read", p.display()),
                    ))
                })
                .map_err(|e| format!("mesh `{filename}`: {e}"))?;
            let n_vertices: usize = scene.meshes.iter().map(|m| m.vertices.len()).sum();
            if n_vertices > MAX_MESH_VERTICES {
                return Err(format!(
                    "mesh `{filename}`: {n_vertices} vertices; at most {MAX_MESH_VERTICES}"
                ));
            }
            let mut points: Vec<[f64; 3]> = scene
                .meshes
                .iter()
                .flat_map(|m| m.vertices.iter())
                .map(|v| [0, 1, 2].map(|k| v[k] as f64 * scale[k]))
                .collect();
            if points
                .iter()
                .flatten()
                .any(|v| !(v.is_finite() && v.abs() < 1e6))
            {
                return Err(format!(
                    "mesh `{filename}`: a vertex is not finite or lies beyond 10⁶ m"
                ));
            }
            // Repeated vertices (every triangle lists its corners) say nothing to a hull.
            points.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
            points.dedup();
            let hull = super::spec::hull_shape(&points).ok_or_else(|| {
                format!(
                    "mesh `{filename}`: its {} vertices span no volume",
                    points.len()
                )
            })?;
            let points_m = hull
                .as_convex_polyhedron()
                .map(|h| {
                    h.points()
                        .iter()
                        .map(|p| [p.x as f64, p.y as f64, p.z as f64])
                        .collect()
                })
                .unwrap_or(points);
            ShapeSpec::Hull {
                points_m,
                offset_m,
                rpy_rad: rpy_of(f.r),
            }
        }
    }))
}

/// A number as export writes it (−0 and rounding noise below 1e-15 as 0).
fn num(v: f64) -> String {
    format!("{}", if v.abs() < 1e-15 { 0.0 } else { v })
}

/// Three numbers as export writes them.
fn num3(a: [f64; 3]) -> String {
    format!("{} {} {}", num(a[0]), num(a[1]), num(a[2]))
}

/// Shape `s` of link `link` as URDF geometry: (origin attributes, geometry element) per
/// primitive (a capsule is a cylinder and two spheres).
fn urdf_geometry(s: &ShapeSpec, link: &str) -> Result<Vec<(String, String)>, String> {
    let (f, v3) = (num, num3);
    let mut geoms: Vec<(String, String)> = Vec::new();
    let at = Frame {
        t: DVec3::from_array(s.offset_m()),
        r: {
            let r = s.rpy_rad();
            DQuat::from_euler(EulerRot::ZYX, r[2], r[1], r[0])
        },
    };
    // Our x-axis shapes onto URDF's z.
    let along = at.r * DQuat::from_rotation_y(std::f64::consts::FRAC_PI_2);
    let origin = |fr: Frame| format!("xyz=\"{}\" rpy=\"{}\"", v3(clean3(fr.t)), v3(rpy_of(fr.r)));
    match s {
        ShapeSpec::Box { half_extents_m, .. } => geoms.push((
            origin(at),
            format!("<box size=\"{}\"/>", v3(half_extents_m.map(|v| 2.0 * v))),
        )),
        ShapeSpec::Sphere { radius_m, .. } => {
            geoms.push((origin(at), format!("<sphere radius=\"{}\"/>", f(*radius_m))))
        }
        ShapeSpec::Cylinder {
            half_height_m,
            radius_m,
            ..
        } => geoms.push((
            origin(Frame { t: at.t, r: along }),
            format!(
                "<cylinder radius=\"{}\" length=\"{}\"/>",
                f(*radius_m),
                f(2.0 * half_height_m)
            ),
        )),
        ShapeSpec::Capsule {
            half_height_m,
            radius_m,
            ..
        } => {
            if *half_height_m > 0.0 {
                geoms.push((
                    origin(Frame { t: at.t, r: along }),
                    format!(
                        "<cylinder radius=\"{}\" length=\"{}\"/>",
                        f(*radius_m),
                        f(2.0 * half_height_m)
                    ),
                ));
            }
            for end in [-1.0, 1.0] {
                let t = at.t + at.r * DVec3::X * (end * half_height_m);
                geoms.push((
                    origin(Frame {
                        t,
                        r: DQuat::IDENTITY,
                    }),
                    format!("<sphere radius=\"{}\"/>", f(*radius_m)),
                ));
            }
        }
        ShapeSpec::Hull { .. } => {
            return Err(format!(
                "link `{}`: a hull has no URDF form without a mesh file",
                link
            ))
        }
    }
    Ok(geoms)
}

/// Link `k` of `spec` as a URDF `<link>`: its inertial, and its shapes as collision and visual.
fn export_link(out: &mut String, spec: &RobotSpec, k: usize) -> Result<(), String> {
    let (f, v3) = (num, num3);
    let l = &spec.links[k];
    let m = super::geometry::link_inertia(spec, k);
    let _ = writeln!(out, "  <link name=\"{}\">", xml(&l.name));
    let _ = writeln!(out, "    <inertial>");
    let _ = writeln!(out, "      <origin xyz=\"{}\" rpy=\"0 0 0\"/>", v3(m.com_m));
    let _ = writeln!(out, "      <mass value=\"{}\"/>", f(l.mass_kg));
    let [ixx, iyy, izz, ixy, ixz, iyz] = m.inertia_kg_m2;
    let _ = writeln!(
        out,
        "      <inertia ixx=\"{}\" ixy=\"{}\" ixz=\"{}\" iyy=\"{}\" iyz=\"{}\" izz=\"{}\"/>",
        f(ixx),
        f(ixy),
        f(ixz),
        f(iyy),
        f(iyz),
        f(izz)
    );
    let _ = writeln!(out, "    </inertial>");
    let mut geoms = Vec::new();
    for s in l.shapes() {
        geoms.extend(urdf_geometry(s, &l.name)?);
    }
    for kind in ["collision", "visual"] {
        for (origin, g) in &geoms {
            let _ = writeln!(out, "    <{kind}>");
            let _ = writeln!(out, "      <origin {origin}/>");
            let _ = writeln!(out, "      <geometry>{g}</geometry>");
            let _ = writeln!(out, "    </{kind}>");
        }
    }
    let _ = writeln!(out, "  </link>");
    Ok(())
}

/// The `<joint>` that carries link `l` (none for the root).
fn export_joint(out: &mut String, l: &LinkSpec) {
    let (f, v3) = (num, num3);
    let (Some(p), Some(j)) = (&l.parent, l.joint) else {
        return;
    };
    // A joint with no stop (a swimmer's fin hinge, a continuous motor joint) is continuous;
    // URDF has a fin's damper, the `<chaoslab>` element its spring. A motor joint's limits are
    // its stops (read back, a URDF's wide limits take the import's rule for the working range).
    let free = j.stops().is_none();
    let _ = writeln!(
        out,
        "  <joint name=\"{}_joint\" type=\"{}\">",
        xml(&l.name),
        if free { "continuous" } else { "revolute" }
    );
    let _ = writeln!(out, "    <parent link=\"{}\"/>", xml(p));
    let _ = writeln!(out, "    <child link=\"{}\"/>", xml(&l.name));
    let _ = writeln!(
        out,
        "    <origin xyz=\"{}\" rpy=\"{}\"/>",
        v3(j.anchor_m),
        v3(j.rpy_rad)
    );
    let _ = writeln!(out, "    <axis xyz=\"{}\"/>", v3(j.axis));
    if let Some(sp) = j.spring {
        let _ = writeln!(
            out,
            "    <dynamics damping=\"{}\" friction=\"0\"/>",
            f(sp.damping_nms)
        );
    }
    if let Some((lower, upper)) = j.stops() {
        let _ = writeln!(
            out,
            "    <limit lower=\"{}\" upper=\"{}\" effort=\"100\" velocity=\"10\"/>",
            f(lower),
            f(upper)
        );
    }
    let _ = writeln!(out, "  </joint>");
}

/// A fluid robot's `<chaoslab>` element: its fluid, muscles and fin springs.
fn export_extension(out: &mut String, spec: &RobotSpec) {
    let f = num;
    if let Environment::Fluid { hydro } = spec.environment {
        let m = spec.muscle;
        let _ = writeln!(out, "  <chaoslab>");
        let _ = writeln!(
            out,
            "    <fluid density_kg_m3=\"{}\" drag_coefficient=\"{}\" samples_per_face=\"{}\"/>",
            f(hydro.density_kg_m3),
            f(hydro.drag_coefficient),
            hydro.samples_per_face
        );
        let _ = writeln!(
            out,
            "    <muscle alpha_nm=\"{}\" beta_nm=\"{}\" gamma=\"{}\" delta_nms=\"{}\" k_reflex=\"{}\"/>",
            f(m.alpha_nm),
            f(m.beta_nm),
            f(m.gamma),
            f(m.delta_nms),
            f(m.k_reflex)
        );
        for l in &spec.links {
            if let Some(sp) = l.joint.and_then(|j| j.spring) {
                let _ = writeln!(
                    out,
                    "    <spring joint=\"{}_joint\" stiffness_nm_per_rad=\"{}\" cubic_nm_per_rad3=\"{}\" damping_nms=\"{}\"/>",
                    xml(&l.name),
                    f(sp.stiffness_nm_per_rad),
                    f(sp.cubic_nm_per_rad3),
                    f(sp.damping_nms)
                );
            }
        }
        let _ = writeln!(out, "  </chaoslab>");
    }
}

/// Writes a robot file as a URDF: links with `<inertial>` (the file's, or its shapes filled
/// uniformly), collision and visual geometry (a capsule as a cylinder and two spheres, which
/// every URDF reader knows; a hull as the list of its points is not expressible and is
/// refused), revolute joints with the file's ranges, a passive free joint (a swimmer's fin) as
/// continuous with its damper. A fluid robot's fluid, muscles and fin springs, which URDF cannot
/// say, go in a `<chaoslab>` element that other readers skip and [`import`] reads back. Damage
/// handles have no URDF form; an import makes them by its rules.
pub fn export(spec: &RobotSpec) -> Result<String, String> {
    let mut out = String::new();
    let _ = writeln!(out, "<?xml version=\"1.0\"?>");
    let _ = writeln!(
        out,
        "<!-- {}: written as URDF by chaoslab's export command from its robot file. -->",
        spec.name.replace("--", "- -")
    );
    let _ = writeln!(out, "<robot name=\"{}\">", xml(&spec.name));
    for k in 0..spec.links.len() {
        export_link(&mut out, spec, k)?;
    }
    for l in &spec.links {
        export_joint(&mut out, l);
    }
    export_extension(&mut out, spec);
    let _ = writeln!(out, "</robot>");
    Ok(out)
}

fn xml(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}
