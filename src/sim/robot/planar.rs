//! The swimmer's exact planar dynamics in reduced coordinates: the torso's position and yaw plus
//! one angle per hinge (11 coordinates), so every hinge holds exactly and no constraint is solved
//! iteratively. The swimmer is a tree of nine rigid bodies moving in a plane (no gravity, no
//! contacts), which is the case where this is both exact and cheap: one 11 × 11 mass matrix and a
//! Cholesky solve per step. The fin hinge's linear spring and damper are integrated implicitly
//! (backward Euler on the linear terms), so a shortened fin — inertia ÷ 1000 — stays stable and its
//! bending converges as the step shrinks. The hard joint stop is an inelastic position-level
//! projection: a step that would carry θ past ±θ_max gets the smallest joint impulses that land it
//! on the stop (a box-constrained problem over the ≤ 4 arms, solved by projected Gauss–Seidel).
//!
//! Every transcendental goes through `libm`, so native and wasm trajectories are bit-identical.
//! The module is plain arithmetic on `f64`: it knows nothing of rapier; [`super::swimmer`] feeds it
//! the loads and mirrors its poses into the rapier bodies that the rest of the lab reads.

use super::linalg::{cholesky_factor, cholesky_solve};
use super::swimmer::N_ARMS;

/// Number of generalised coordinates: x, y, ψ (torso), θ₁…θ₄ (shoulders), φ₁…φ₄ (fins).
pub const N_DOF: usize = 3 + 2 * N_ARMS;
const IPSI: usize = 2;

/// Index of arm `k`'s shoulder angle θ in the coordinate vector.
pub const fn theta_index(k: usize) -> usize {
    3 + k
}

/// Index of arm `k`'s fin angle φ in the coordinate vector.
pub const fn phi_index(k: usize) -> usize {
    3 + N_ARMS + k
}

/// Masses and lengths of the tree, as the step needs them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarBodies {
    /// Distance from the torso centre to each shoulder hinge (m).
    pub shoulder_offset_m: f64,
    /// Torso mass (kg).
    pub torso_mass_kg: f64,
    /// Torso yaw inertia about its centre (kg m²).
    pub torso_inertia_kg_m2: f64,
    /// Arm length, shoulder to wrist (m).
    pub arm_length_m: f64,
    /// Arm mass (kg).
    pub arm_mass_kg: f64,
    /// Arm yaw inertia about its centre of mass (kg m²).
    pub arm_inertia_kg_m2: f64,
    /// Fin length of each arm (m), wrist to tip.
    pub fin_length_m: [f64; N_ARMS],
    /// Fin mass of each arm (kg).
    pub fin_mass_kg: [f64; N_ARMS],
    /// Fin yaw inertia of each arm about its centre of mass (kg m²).
    pub fin_inertia_kg_m2: [f64; N_ARMS],
    /// Which arms are attached.
    pub present: [bool; N_ARMS],
}

/// Passive joint terms the step integrates implicitly, and the hard stop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarJoints {
    /// Fin hinge linear spring (Nm/rad), implicit.
    pub fin_stiffness_nm_per_rad: f64,
    /// Fin hinge damper (Nms/rad), implicit.
    pub fin_damping_nms: f64,
    /// Hard shoulder stop ±this (rad); `None` for no stop.
    pub joint_limit_rad: Option<f64>,
}

/// One body's pose and velocity in the plane.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PlanarFrame {
    /// The body's origin (m): the torso centre, an arm's shoulder, a fin's wrist.
    pub origin_m: [f64; 2],
    /// Yaw (rad).
    pub yaw_rad: f64,
    /// Velocity of the centre of mass (m/s).
    pub com_velocity_m_s: [f64; 2],
    /// Yaw rate (rad/s).
    pub yaw_rate_rad_s: f64,
}

/// Poses of the torso and of each arm and fin.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PlanarPoses {
    /// The torso.
    pub torso: PlanarFrame,
    /// Arm k.
    pub arms: [PlanarFrame; N_ARMS],
    /// Fin k.
    pub fins: [PlanarFrame; N_ARMS],
}

/// Generalised forces: per body, the force at its centre of mass (N) and the torque (Nm).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PlanarLoads {
    /// The torso: (F_x, F_y, τ).
    pub torso: [f64; 3],
    /// Arm k.
    pub arms: [[f64; 3]; N_ARMS],
    /// Fin k.
    pub fins: [[f64; 3]; N_ARMS],
}

/// The state: coordinates and their rates.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PlanarState {
    /// x (m), y (m), ψ (rad), θ₁…θ₄ (rad), φ₁…φ₄ (rad).
    pub q: [f64; N_DOF],
    /// Their time derivatives.
    pub v: [f64; N_DOF],
}

fn unit(angle_rad: f64) -> [f64; 2] {
    // One argument reduction for both: `sincos` runs `sin`'s and `cos`'s own kernels on the same
    // reduced argument, so the pair is the same bits as the two calls (pinned by a test).
    let (s, c) = libm::sincos(angle_rad);
    [c, s]
}

fn scale(a: [f64; 2], s: f64) -> [f64; 2] {
    [a[0] * s, a[1] * s]
}

fn add(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] + b[0], a[1] + b[1]]
}

/// ẑ × r: the velocity of a point at lever `r` on a body turning at unit rate.
fn perp(r: [f64; 2]) -> [f64; 2] {
    [-r[1], r[0]]
}

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// One body's Jacobian: up to five (coordinate, linear column, angular column) entries.
struct BodyJacobian {
    cols: [(usize, [f64; 2], f64); 5],
    n: usize,
    /// Centre-of-mass acceleration when every q̈ is zero (centripetal terms).
    bias_m_s2: [f64; 2],
    mass_kg: f64,
    inertia_kg_m2: f64,
}

impl BodyJacobian {
    fn accumulate(&self, load: [f64; 3], m: &mut [[f64; N_DOF]; N_DOF], f: &mut [f64; N_DOF]) {
        let cols = &self.cols[..self.n];
        for (a, &(i, li, ai)) in cols.iter().enumerate() {
            f[i] +=
                dot(li, [load[0], load[1]]) + ai * load[2] - self.mass_kg * dot(li, self.bias_m_s2);
            for &(j, lj, aj) in &cols[a..] {
                let mij = self.mass_kg * dot(li, lj) + self.inertia_kg_m2 * ai * aj;
                m[i][j] += mij;
                if i != j {
                    m[j][i] += mij;
                }
            }
        }
    }
}

/// Arm k's rest direction on the torso (rad): (k − 1)·π/2 for arm k = 1…4.
fn rest_angle(k: usize) -> f64 {
    std::f64::consts::FRAC_PI_2 * k as f64
}

/// Lever arms of arm k: torso centre → shoulder, shoulder → wrist, wrist → fin centre of mass.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Levers {
    shoulder: [f64; 2],
    arm: [f64; 2],
    fin_com: [f64; 2],
    arm_yaw: f64,
    fin_yaw: f64,
}

fn levers(bodies: &PlanarBodies, q: &[f64; N_DOF], k: usize) -> Levers {
    let torso_dir = q[IPSI] + rest_angle(k);
    let arm_yaw = torso_dir + q[theta_index(k)];
    let fin_yaw = arm_yaw + q[phi_index(k)];
    Levers {
        shoulder: scale(unit(torso_dir), bodies.shoulder_offset_m),
        arm: scale(unit(arm_yaw), bodies.arm_length_m),
        fin_com: scale(unit(fin_yaw), 0.5 * bodies.fin_length_m[k]),
        arm_yaw,
        fin_yaw,
    }
}

/// The lever arms of every arm at the coordinates they were last computed for. A step begins at
/// the coordinates whose poses the swimmer has just read out, so the step reuses them instead of
/// evaluating the same 24 sines and cosines again; they are a pure function of the coordinates
/// and the bodies, both of which key the memo bit for bit, so the results are the same bits.
#[derive(Debug, Clone, Default)]
pub struct LeverMemo {
    key: Option<([u64; N_DOF], PlanarBodies)>,
    levers: [Levers; N_ARMS],
}

impl LeverMemo {
    fn get(&mut self, bodies: &PlanarBodies, q: &[f64; N_DOF]) -> [Levers; N_ARMS] {
        let bits = q.map(f64::to_bits);
        if self.key != Some((bits, *bodies)) {
            self.levers = std::array::from_fn(|k| {
                if bodies.present[k] {
                    levers(bodies, q, k)
                } else {
                    Levers::default()
                }
            });
            self.key = Some((bits, *bodies));
        }
        self.levers
    }
}

/// Poses of every body at state `s` (absent arms are left at zero).
pub fn poses(bodies: &PlanarBodies, s: &PlanarState, memo: &mut LeverMemo) -> PlanarPoses {
    let (q, v) = (&s.q, &s.v);
    let centre = [q[0], q[1]];
    let v_centre = [v[0], v[1]];
    let w_t = v[IPSI];
    let mut out = PlanarPoses {
        torso: PlanarFrame {
            origin_m: centre,
            yaw_rad: q[IPSI],
            com_velocity_m_s: v_centre,
            yaw_rate_rad_s: w_t,
        },
        ..PlanarPoses::default()
    };
    let all = memo.get(bodies, q);
    for k in 0..N_ARMS {
        if !bodies.present[k] {
            continue;
        }
        let l = &all[k];
        let w_a = w_t + v[theta_index(k)];
        let w_f = w_a + v[phi_index(k)];
        let shoulder = add(centre, l.shoulder);
        let v_shoulder = add(v_centre, scale(perp(l.shoulder), w_t));
        let v_wrist = add(v_shoulder, scale(perp(l.arm), w_a));
        out.arms[k] = PlanarFrame {
            origin_m: shoulder,
            yaw_rad: l.arm_yaw,
            com_velocity_m_s: add(v_shoulder, scale(perp(l.arm), 0.5 * w_a)),
            yaw_rate_rad_s: w_a,
        };
        out.fins[k] = PlanarFrame {
            origin_m: add(shoulder, l.arm),
            yaw_rad: l.fin_yaw,
            com_velocity_m_s: add(v_wrist, scale(perp(l.fin_com), w_f)),
            yaw_rate_rad_s: w_f,
        };
    }
    out
}

/// Why a step could not be taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SingularMassMatrix;

/// Advances `s` by `h_s` under `loads` (held over the step): semi-implicit Euler, with the fin
/// springs and dampers implicit and the shoulder stops projected.
pub fn step(
    bodies: &PlanarBodies,
    joints: &PlanarJoints,
    loads: &PlanarLoads,
    s: &mut PlanarState,
    h_s: f64,
    memo: &mut LeverMemo,
) -> Result<(), SingularMassMatrix> {
    let (q, v) = (&s.q, &s.v);
    let mut m = [[0.0f64; N_DOF]; N_DOF];
    let mut f = [0.0f64; N_DOF];
    let w_t = v[IPSI];
    let torso = BodyJacobian {
        cols: [
            (0, [1.0, 0.0], 0.0),
            (1, [0.0, 1.0], 0.0),
            (IPSI, [0.0, 0.0], 1.0),
            (0, [0.0; 2], 0.0),
            (0, [0.0; 2], 0.0),
        ],
        n: 3,
        bias_m_s2: [0.0; 2],
        mass_kg: bodies.torso_mass_kg,
        inertia_kg_m2: bodies.torso_inertia_kg_m2,
    };
    torso.accumulate(loads.torso, &mut m, &mut f);
    for (k, l) in memo.get(bodies, q).iter().enumerate() {
        let (it, ip) = (theta_index(k), phi_index(k));
        if !bodies.present[k] {
            m[it][it] = 1.0;
            m[ip][ip] = 1.0;
            continue;
        }
        let w_a = w_t + v[it];
        let w_f = w_a + v[ip];
        let half_arm = scale(l.arm, 0.5);
        let (p_sh, p_arm, p_half, p_fin) = (
            perp(l.shoulder),
            perp(l.arm),
            perp(half_arm),
            perp(l.fin_com),
        );
        let centripetal_shoulder = scale(l.shoulder, -w_t * w_t);
        let arm = BodyJacobian {
            cols: [
                (0, [1.0, 0.0], 0.0),
                (1, [0.0, 1.0], 0.0),
                (IPSI, add(p_sh, p_half), 1.0),
                (it, p_half, 1.0),
                (0, [0.0; 2], 0.0),
            ],
            n: 4,
            bias_m_s2: add(centripetal_shoulder, scale(half_arm, -w_a * w_a)),
            mass_kg: bodies.arm_mass_kg,
            inertia_kg_m2: bodies.arm_inertia_kg_m2,
        };
        arm.accumulate(loads.arms[k], &mut m, &mut f);
        let fin = BodyJacobian {
            cols: [
                (0, [1.0, 0.0], 0.0),
                (1, [0.0, 1.0], 0.0),
                (IPSI, add(add(p_sh, p_arm), p_fin), 1.0),
                (it, add(p_arm, p_fin), 1.0),
                (ip, p_fin, 1.0),
            ],
            n: 5,
            bias_m_s2: add(
                add(centripetal_shoulder, scale(l.arm, -w_a * w_a)),
                scale(l.fin_com, -w_f * w_f),
            ),
            mass_kg: bodies.fin_mass_kg[k],
            inertia_kg_m2: bodies.fin_inertia_kg_m2[k],
        };
        fin.accumulate(loads.fins[k], &mut m, &mut f);
    }
    // (M + hC + h²K) v⁺ = M v + h (f − K q): backward Euler on the fin's linear spring and damper.
    let mut rhs = [0.0f64; N_DOF];
    for i in 0..N_DOF {
        let mut mv = 0.0;
        for j in 0..N_DOF {
            mv += m[i][j] * v[j];
        }
        rhs[i] = mv + h_s * f[i];
    }
    let (kf, cf) = (joints.fin_stiffness_nm_per_rad, joints.fin_damping_nms);
    for k in 0..N_ARMS {
        if bodies.present[k] {
            let ip = phi_index(k);
            m[ip][ip] += h_s * cf + h_s * h_s * kf;
            rhs[ip] -= h_s * kf * q[ip];
        } else {
            rhs[theta_index(k)] = 0.0;
            rhs[phi_index(k)] = 0.0;
        }
    }
    if !cholesky_factor(&mut m) {
        return Err(SingularMassMatrix);
    }
    let mut v_new = rhs;
    cholesky_solve(&m, &mut v_new);
    if let Some(limit) = joints.joint_limit_rad {
        project_stops(bodies, &m, q, &mut v_new, limit, h_s);
    }
    s.v = v_new;
    for (q, v) in s.q.iter_mut().zip(&v_new) {
        *q += h_s * v;
    }
    Ok(())
}

/// Adds the shoulder impulses that keep every θ + h·θ̇ within ±`limit` (inelastic stop).
/// `l` is the Cholesky factor of the step's matrix A, so an impulse λ on θ_k changes v by A⁻¹e_k λ.
// Index loops over arm pairs (k, j) read as the Gauss–Seidel sweep they are.
#[allow(clippy::needless_range_loop)]
fn project_stops(
    bodies: &PlanarBodies,
    l: &[[f64; N_DOF]; N_DOF],
    q: &[f64; N_DOF],
    v: &mut [f64; N_DOF],
    limit: f64,
    h_s: f64,
) {
    let outside = |k: usize, v: &[f64; N_DOF]| {
        let th = q[theta_index(k)] + h_s * v[theta_index(k)];
        bodies.present[k] && th.abs() > limit
    };
    if !(0..N_ARMS).any(|k| outside(k, v)) {
        return;
    }
    // Columns of A⁻¹ for the shoulder coordinates, each solved when first needed: column b is
    // read only once arm b is at its stop (its own diagonal, then its impulse's effect on the
    // others), so a step with one arm at the stop solves once, not four times. An impulse that is
    // still zero adds only a signed zero to a rate, which no comparison or later sum can see, so
    // its term is skipped; the result is the same bits as solving every column first.
    let mut cols = [[0.0f64; N_DOF]; N_ARMS];
    let mut solved = [false; N_ARMS];
    let mut column = |b: usize, cols: &mut [[f64; N_DOF]; N_ARMS]| {
        if !solved[b] {
            cols[b][theta_index(b)] = 1.0;
            cholesky_solve(l, &mut cols[b]);
            solved[b] = true;
        }
    };
    let free: [f64; N_ARMS] = std::array::from_fn(|k| v[theta_index(k)]);
    let lo: [f64; N_ARMS] = std::array::from_fn(|k| (-limit - q[theta_index(k)]) / h_s);
    let hi: [f64; N_ARMS] = std::array::from_fn(|k| (limit - q[theta_index(k)]) / h_s);
    let mut lambda = [0.0f64; N_ARMS];
    for _sweep in 0..64 {
        let mut change = 0.0f64;
        for k in 0..N_ARMS {
            if !bodies.present[k] {
                continue;
            }
            // The shoulder rate with every impulse but k's own (zero ones skipped, see above).
            let mut u = free[k];
            for j in 0..N_ARMS {
                if j != k && lambda[j] != 0.0 {
                    u += cols[j][theta_index(k)] * lambda[j];
                }
            }
            let outside = u > hi[k] || u < lo[k];
            if !outside && lambda[k] == 0.0 {
                // new = λ = 0: no change, and w(k, k) is not needed.
                continue;
            }
            column(k, &mut cols);
            let w_kk = cols[k][theta_index(k)];
            let new = if u > hi[k] {
                (hi[k] - u) / w_kk
            } else if u < lo[k] {
                (lo[k] - u) / w_kk
            } else {
                0.0
            };
            change = change.max((new - lambda[k]).abs() * w_kk);
            lambda[k] = new;
        }
        if change <= 1e-15 {
            break;
        }
    }
    for (k, c) in cols.iter().enumerate() {
        if lambda[k] != 0.0 {
            for i in 0..N_DOF {
                v[i] += c[i] * lambda[k];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sincos_is_the_bits_of_sin_and_cos() {
        // Every range of the kernels: tiny, below π/4, each quadrant after reduction, large, ±.
        let mut x = 1e-12f64;
        while x < 1e7 {
            for v in [
                x,
                -x,
                x * 1.000_000_1,
                std::f64::consts::FRAC_PI_4 * (x / (x + 1.0)),
            ] {
                let (s, c) = libm::sincos(v);
                assert_eq!(s.to_bits(), libm::sin(v).to_bits(), "sin {v:e}");
                assert_eq!(c.to_bits(), libm::cos(v).to_bits(), "cos {v:e}");
            }
            x *= 1.013;
        }
    }

    /// One step with a fresh lever memo (nothing carried over from an earlier step).
    fn fresh_step(
        b: &PlanarBodies,
        joints: &PlanarJoints,
        loads: &PlanarLoads,
        s: &mut PlanarState,
        h: f64,
    ) {
        step(b, joints, loads, s, h, &mut LeverMemo::default()).expect("finite step");
    }

    #[test]
    fn a_memo_kept_across_steps_and_readouts_gives_the_same_bits_as_a_fresh_one() {
        let mut b = bodies();
        let joints = PlanarJoints {
            fin_stiffness_nm_per_rad: 0.1,
            fin_damping_nms: 0.045,
            joint_limit_rad: Some(0.25 * std::f64::consts::PI),
        };
        let (mut kept, mut fresh) = (PlanarState::default(), PlanarState::default());
        let mut memo = LeverMemo::default();
        let mut at_stop = 0;
        for n in 0..600 {
            if n == 300 {
                // A shortened fin: the memo must not serve the old lever arms.
                b.fin_length_m[2] *= 0.1;
                b.fin_mass_kg[2] *= 0.1;
            }
            let mut loads = PlanarLoads::default();
            // Arm 1 pressed onto its stop, the others driven back and forth.
            loads.arms[0][2] = 1.0;
            loads.arms[1 + n % 3][2] = if n % 50 < 25 { 2.0 } else { -2.0 };
            loads.torso[2] = -loads.arms[0][2] - loads.arms[1 + n % 3][2];
            step(&b, &joints, &loads, &mut kept, 0.0025, &mut memo).expect("finite step");
            let read = poses(&b, &kept, &mut memo);
            fresh_step(&b, &joints, &loads, &mut fresh, 0.0025);
            assert_eq!(read, poses(&b, &fresh, &mut LeverMemo::default()));
            let bits = |s: &PlanarState| (s.q.map(f64::to_bits), s.v.map(f64::to_bits));
            assert_eq!(bits(&kept), bits(&fresh), "step {n}");
            let limit = 0.25 * std::f64::consts::PI;
            at_stop += usize::from((kept.q[theta_index(0)].abs() - limit).abs() < 1e-9);
        }
        // The memo was exercised with the projection active.
        assert!(at_stop > 100, "arm 1 at its stop for {at_stop} steps");
    }

    fn bodies() -> PlanarBodies {
        let (m_f, l_f, t_f) = (0.375, 0.2, 0.01);
        PlanarBodies {
            shoulder_offset_m: 0.1,
            torso_mass_kg: 1.6,
            torso_inertia_kg_m2: 1.6 * 0.08 / 12.0,
            arm_length_m: 0.15,
            arm_mass_kg: 0.34,
            arm_inertia_kg_m2: 0.34 * (0.15f64.powi(2) + 0.075f64.powi(2)) / 12.0,
            fin_length_m: [l_f; N_ARMS],
            fin_mass_kg: [m_f; N_ARMS],
            fin_inertia_kg_m2: [m_f * (l_f * l_f + t_f * t_f) / 12.0; N_ARMS],
            present: [true; N_ARMS],
        }
    }

    fn momentum(b: &PlanarBodies, s: &PlanarState) -> ([f64; 2], f64) {
        let p = poses(b, s, &mut LeverMemo::default());
        let mut lin = scale(p.torso.com_velocity_m_s, b.torso_mass_kg);
        let mut ang = b.torso_inertia_kg_m2 * p.torso.yaw_rate_rad_s;
        let com = |f: &PlanarFrame, half: f64| add(f.origin_m, scale(unit(f.yaw_rad), half));
        let mut push = |f: &PlanarFrame, m: f64, i: f64, half: f64| {
            let c = com(f, half);
            lin = add(lin, scale(f.com_velocity_m_s, m));
            ang += i * f.yaw_rate_rad_s
                + m * (c[0] * f.com_velocity_m_s[1] - c[1] * f.com_velocity_m_s[0]);
        };
        for k in 0..N_ARMS {
            push(
                &p.arms[k],
                b.arm_mass_kg,
                b.arm_inertia_kg_m2,
                0.5 * b.arm_length_m,
            );
            push(
                &p.fins[k],
                b.fin_mass_kg[k],
                b.fin_inertia_kg_m2[k],
                0.5 * b.fin_length_m[k],
            );
        }
        let c = p.torso.origin_m;
        ang += b.torso_mass_kg
            * (c[0] * p.torso.com_velocity_m_s[1] - c[1] * p.torso.com_velocity_m_s[0]);
        (lin, ang)
    }

    #[test]
    fn internal_torques_keep_momentum_to_second_order() {
        // No external load: the tree's linear and angular momentum are constant in the exact
        // dynamics. Semi-implicit Euler changes them by O(h²) per step (a consistent first-order
        // scheme), never O(h): halving h must quarter the one-step change.
        let b = bodies();
        let joints = PlanarJoints {
            fin_stiffness_nm_per_rad: 0.1,
            fin_damping_nms: 0.045,
            joint_limit_rad: None,
        };
        let mut start = PlanarState::default();
        for i in 0..N_DOF {
            start.q[i] = 0.3 * libm::sin(i as f64);
            start.v[i] = 2.0 * libm::cos(7.0 * i as f64);
        }
        let (p0, l0) = momentum(&b, &start);
        let change = |h: f64| {
            let mut s = start;
            fresh_step(&b, &joints, &PlanarLoads::default(), &mut s, h);
            let (p, l) = momentum(&b, &s);
            ((p[0] - p0[0]).hypot(p[1] - p0[1]), (l - l0).abs())
        };
        let (p1, l1) = change(0.0025);
        let (p2, l2) = change(0.00125);
        assert!((3.3..4.7).contains(&(p1 / p2)), "linear: {p1:e} → {p2:e}");
        assert!((3.3..4.7).contains(&(l1 / l2)), "angular: {l1:e} → {l2:e}");
        assert!(p1 < 1e-4 && l1 < 1e-5, "{p1:e} {l1:e}");
    }

    #[test]
    fn stop_holds_the_joint_on_its_limit() {
        let b = bodies();
        let joints = PlanarJoints {
            fin_stiffness_nm_per_rad: 0.1,
            fin_damping_nms: 0.045,
            joint_limit_rad: Some(0.25 * std::f64::consts::PI),
        };
        let mut s = PlanarState::default();
        let mut loads = PlanarLoads::default();
        loads.arms[0][2] = 1.0;
        loads.torso[2] = -1.0;
        for _ in 0..2000 {
            fresh_step(&b, &joints, &loads, &mut s, 0.0025);
            assert!(s.q[theta_index(0)] <= 0.25 * std::f64::consts::PI + 1e-12);
        }
        assert!((s.q[theta_index(0)] - 0.25 * std::f64::consts::PI).abs() < 1e-12);
        assert!(s.v[theta_index(0)].abs() < 1e-9);
    }

    #[test]
    fn fin_spring_period_matches_the_analytic_one() {
        // A fin on a clamped arm (torso and arm fixed by huge masses) oscillates at
        // ω = √(k/I_hinge) with I_hinge = I_com + m(L/2)², lightly damped.
        let mut b = bodies();
        b.torso_mass_kg = 1e12;
        b.torso_inertia_kg_m2 = 1e12;
        b.arm_mass_kg = 1e12;
        b.arm_inertia_kg_m2 = 1e12;
        let joints = PlanarJoints {
            fin_stiffness_nm_per_rad: 0.1,
            fin_damping_nms: 0.0,
            joint_limit_rad: None,
        };
        let mut s = PlanarState::default();
        s.q[phi_index(0)] = 0.1;
        let h = 0.001;
        let mut crossings = Vec::new();
        let mut prev = s.q[phi_index(0)];
        for n in 0..20_000 {
            fresh_step(&b, &joints, &PlanarLoads::default(), &mut s, h);
            let now = s.q[phi_index(0)];
            if prev > 0.0 && now <= 0.0 {
                crossings.push(n as f64 * h);
            }
            prev = now;
        }
        let i_hinge = b.fin_inertia_kg_m2[0] + b.fin_mass_kg[0] * 0.01;
        let period = 2.0 * std::f64::consts::PI * (i_hinge / 0.1).sqrt();
        let measured =
            (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
        assert!(
            (measured / period - 1.0).abs() < 1e-3,
            "{measured} vs {period}"
        );
    }
}
