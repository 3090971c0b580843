//! Quadruped body facts: it stands on its four feet, never overturns under random muscle
//! commands, holds its joint ranges, and damage acts. (The sensors the controller receives are
//! checked with known numbers in `signs.rs`.)

use chaoslab::sim::model::quadruped::{quadruped_spec, QuadrupedParams, N_JOINTS};
use chaoslab::sim::muscle::MuscleParams;
use chaoslab::sim::robot::articulated::Articulated;
use chaoslab::sim::DT_S;
use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};

/// Quadruped cycle at τ = 0.4 s (s).
const CYCLE_S: f64 = 8.13 * 0.4;

fn uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * ((rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
}

#[test]
fn stands_and_never_overturns_under_random_commands_for_200_cycles() {
    let p = QuadrupedParams::default();
    let mut q = Articulated::new(&quadruped_spec(&p));
    let muscle = MuscleParams::quadruped();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut x = [[0.0f64; 2]; N_JOINTS];
    let steps = (200.0 * CYCLE_S / DT_S) as usize;
    let (mut min_up, mut min_z, mut max_z) = (f64::INFINITY, f64::INFINITY, 0.0f64);
    let (mut max_hip, mut max_knee) = (0.0f64, 0.0f64);
    for i in 0..steps {
        // New random commands for every joint every ~0.1–0.5 s, full range of the oscillators.
        if i % 80 == 0 {
            for xj in x.iter_mut() {
                *xj = [uniform(&mut rng, -2.0, 2.0), uniform(&mut rng, -2.0, 2.0)];
            }
        }
        let mut torques = [0.0; N_JOINTS];
        for (j, t) in torques.iter_mut().enumerate() {
            let (th, thd) = q.joint(j);
            let out = muscle.torque(x[j][0], x[j][1], th, thd);
            *t = out.torque_nm;
            if j % 2 == 0 {
                max_hip = max_hip.max(th.abs());
            } else {
                max_knee = max_knee.max(th.abs());
            }
        }
        q.apply_loads(&torques);
        q.step_physics();
        if i > 400 {
            min_up = min_up.min(q.uprightness());
            let mut w = Vec::new();
            q.state_words(&mut w);
            min_z = min_z.min(w[2] as f64);
            max_z = max_z.max(w[2] as f64);
        }
    }
    eprintln!("uprightness ≥ {min_up:.3}, torso z in [{min_z:.3}, {max_z:.3}] m, |hip| ≤ {max_hip:.3}, |knee| ≤ {max_knee:.3}");
    assert!(min_up > 0.8, "the torso tilted to uprightness {min_up}");
    assert!(
        min_z > 0.1,
        "the torso sank to {min_z} m: it is not standing"
    );
    assert!(
        max_z < 0.6,
        "the torso rose to {max_z} m: it left the ground"
    );
    // Abrupt full-range command steps: the stops hold within the speculative margin.
    assert!(max_hip < p.hip_limit_rad + 0.15, "hip range: {max_hip}");
    assert!(max_knee < p.knee_limit_rad + 0.3, "knee range: {max_knee}");
    assert!(
        max_hip > 0.5 * p.hip_limit_rad,
        "the hips should swing: {max_hip}"
    );
}

/// Steps `w` to `cycles`; the largest |hip| and |knee| angle on the way (rad).
fn largest_joint_angles(w: &mut chaoslab::World, cycles: f64) -> (f64, f64) {
    let (mut hip, mut knee) = (0.0f64, 0.0f64);
    while w.cycle() < cycles {
        w.step().expect("finite");
        for j in 0..N_JOINTS {
            let th = w.body().joint(j).0.abs();
            if j % 2 == 0 {
                hip = hip.max(th);
            } else {
                knee = knee.max(th);
            }
        }
    }
    (hip, knee)
}

/// `steps` steps with relaxed muscles (x_l = x_r = 0: no drive, only their tonic stiffness and
/// damping).
fn relax(q: &mut Articulated, steps: usize) {
    let muscle = MuscleParams::quadruped();
    for _ in 0..steps {
        let torques: [f64; N_JOINTS] = std::array::from_fn(|j| {
            let (th, thd) = q.joint(j);
            muscle.torque(0.0, 0.0, th, thd).torque_nm
        });
        q.apply_loads(&torques);
        q.step_physics();
    }
}

#[test]
fn with_relaxed_muscles_it_comes_to_rest_on_its_feet() {
    let mut q = Articulated::new(&quadruped_spec(&QuadrupedParams::default()));
    relax(&mut q, 4000);
    let (_, v) = q.com();
    assert!(v[0].hypot(v[1]) < 1e-3, "at rest: {v:?}");
    assert!(q.uprightness() > 0.99);
}

#[test]
fn disabled_muscles_give_no_torque_and_a_short_leg_is_drawn_short() {
    use chaoslab::sim::scene::Part;
    let text = "robot = \"quadruped\"\n\
        [[events]]\nat_cycle = 0\ndamage = { kind = \"disable_joint\", joint = 3 }\n\
        [[events]]\nat_cycle = 0\ndamage = { kind = \"shorten_lower_leg\", leg = 2, fraction = 0.5 }\n";
    let s = chaoslab::Scenario::parse(text, "damaged.toml", &[]).expect("valid");
    let mut w = chaoslab::World::new(&s);
    for _ in 0..500 {
        w.step().expect("finite");
    }
    assert_eq!(w.torques_nm()[2], 0.0);
    assert!(w.torques_nm()[0] != 0.0);
    let len = |leg: u8| {
        w.scene()
            .bodies
            .iter()
            .find(|b| b.part == Part::Tip(leg))
            .map(|b| b.shape.half_length_x())
    };
    let (full, short) = (len(0).expect("leg 1"), len(1).expect("leg 2"));
    assert!((short / full - 0.5).abs() < 1e-6);
    // Swimmer damage on a quadruped is refused with the field named.
    let bad = "robot = \"quadruped\"\n[[events]]\nat_cycle = 0\ndamage = { kind = \"remove_arm\", arm = 1 }\n";
    let e = chaoslab::Scenario::parse(bad, "bad.toml", &[])
        .expect_err("refused")
        .to_string();
    assert!(
        e.contains("events[0].damage.kind") && e.contains("swimmer"),
        "{e}"
    );
}

/// A chaotic closed-loop world on the one engine.
fn reduced_world(seed: u64, extra: &[&str]) -> chaoslab::World {
    let text = chaoslab::scenario::builtin("quadruped").expect("built-in");
    let mut sets = vec![
        format!("seed={seed}"),
        "controller.search=false".to_string(),
        "controller.mu_fixed=0.32".to_string(),
    ];
    sets.extend(extra.iter().map(|s| s.to_string()));
    let s = chaoslab::Scenario::parse(text, "quadruped", &sets).expect("valid");
    chaoslab::World::new(&s)
}

/// The one engine's hinges are exact and its stops hard: under maximal chaos the joints stay
/// within their ranges to 0.01 rad (rapier at two iterations: 0.03), the hips swing and the
/// robot stays up.
#[test]
fn the_one_engine_holds_the_ranges_under_maximal_chaos() {
    let mut w = reduced_world(3, &[]);
    let p = QuadrupedParams::default();
    let (hip, knee) = largest_joint_angles(&mut w, 60.0);
    eprintln!("one engine: max |hip| {hip:.4} rad, max |knee| {knee:.4} rad");
    assert!(hip < p.hip_limit_rad + 0.01, "hip {hip}");
    assert!(knee < p.knee_limit_rad + 0.01, "knee {knee}");
    assert!(hip > 0.5 * p.hip_limit_rad, "the hips should swing: {hip}");
    let q = w.body().articulated();
    assert!(q.uprightness() > 0.8);
}

/// Same seed, same trajectory on the one engine; a different seed, a different one.
#[test]
fn reduced_engine_is_deterministic() {
    let digest = |seed| {
        let mut w = reduced_world(seed, &[]);
        for _ in 0..3000 {
            w.step().expect("finite");
        }
        let mut words = Vec::new();
        w.body().state_words(&mut words);
        words.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
    };
    assert_eq!(digest(5), digest(5));
    assert_ne!(digest(5), digest(6));
}

/// Lower legs shortened to half are shorter in the dynamics too: with the
/// muscles relaxed and both left lower legs short the robot settles tilted to the left (one short
/// leg alone leaves a level tripod), the intact one level.
#[test]
fn reduced_engine_short_leg_tilts_the_body() {
    let settle = |damaged: bool| {
        let mut q = Articulated::new(&quadruped_spec(&QuadrupedParams::default()));
        if damaged {
            for leg in ["lower_1", "lower_3"] {
                let at = q.spec().link_index(leg).expect("a lower leg");
                q.set_link_fraction(at, 0.5);
            }
        }
        relax(&mut q, 4000);
        let (_, v) = q.com();
        assert!(v[0].hypot(v[1]) < 1e-3, "at rest: {v:?}");
        let mut w = Vec::new();
        q.state_words(&mut w);
        (q.uprightness(), w[2] as f64)
    };
    let (up_intact, z_intact) = settle(false);
    let (up_short, z_short) = settle(true);
    eprintln!("intact: up {up_intact:.4}, z {z_intact:.4}; short left legs: up {up_short:.4}, z {z_short:.4}");
    assert!(
        up_intact > 0.999 && (z_intact - 0.35).abs() < 0.01,
        "{up_intact} {z_intact}"
    );
    assert!(
        up_short < 0.995 && z_short < z_intact - 0.02,
        "{up_short} {z_short}"
    );
}

/// `controller.update_every_steps = 4`: the controller's state moves only on every fourth step
/// (one RK4 step of 4·dt), the torques still change every step (the joints move and the outputs
/// are interpolated), and its sensors are the ones read at the update; a value that would leave
/// fewer than 160 controller steps per oscillator cycle is refused with the key named.
#[test]
fn the_controller_updates_every_k_steps_and_the_muscles_every_step() {
    let mut w = reduced_world(5, &["controller.update_every_steps=4"]);
    for _ in 0..400 {
        w.step().expect("step");
    }
    assert_eq!(w.step_index() % 4, 0);
    let mut states = vec![w.controller().state().to_vec()];
    let mut torques = vec![w.torques_nm().to_vec()];
    for _ in 0..8 {
        w.step().expect("step");
        states.push(w.controller().state().to_vec());
        torques.push(w.torques_nm().to_vec());
    }
    for k in 1..=8 {
        // Steps 1 and 5 of these eight update the controller; the others hold what they made.
        let updates = k % 4 == 1;
        assert_eq!(updates, states[k] != states[k - 1], "step {k}");
        assert!(torques[k] != torques[k - 1], "step {k}: the torques held");
    }
    // k = 1 updates every step, and the same seed then takes another trajectory (the setting
    // acts): after the same 400 steps its state differs from k = 4's.
    let mut one = reduced_world(5, &["controller.update_every_steps=1"]);
    let mut last = one.controller().state().to_vec();
    for k in 0..8 {
        one.step().expect("step");
        assert!(one.controller().state() != &last[..], "k = 1, step {k}");
        last = one.controller().state().to_vec();
    }
    for _ in 0..400 - 8 {
        one.step().expect("step");
    }
    assert!(
        one.controller().state() != &states[0][..],
        "k = 4 ran the same trajectory"
    );
    let text = chaoslab::scenario::builtin("quadruped").expect("built-in");
    let sets = ["controller.tau_s=0.1", "controller.update_every_steps=4"].map(String::from);
    let e = chaoslab::Scenario::parse(text, "quadruped", &sets)
        .expect_err("40 steps per cycle")
        .to_string();
    assert!(
        e.contains("controller.update_every_steps") && e.contains("160"),
        "{e}"
    );
}
