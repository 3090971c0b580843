use chaoslab::sim::robot::swimmer::*;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mut p = SwimmerParams::default();
    if args.iter().any(|a| a == "dry") {
        p.hydro.density_kg_m3 = 1e-6;
    }
    if args.iter().any(|a| a == "nolim") {
        p.joint_limit_mode = JointLimitMode::None;
    }
    let tq: f64 = args
        .iter()
        .find_map(|a| a.strip_prefix("t=").and_then(|v| v.parse().ok()))
        .unwrap_or(0.0);
    let mut s = Swimmer::new(&p);
    let keep: usize = args
        .iter()
        .find_map(|a| a.strip_prefix("keep=").and_then(|v| v.parse().ok()))
        .unwrap_or(4);
    for k in keep..4 {
        s.set_arm_present(k, false);
    }
    for i in 0..2000 {
        if !args.iter().any(|a| a == "noload") {
            s.apply_loads(&[tq, 0.0, 0.0, 0.0]);
        }
        s.step_physics();
        if i % 400 == 0 || i < 3 {
            let (c, v) = s.com();
            println!(
                "{i} th {:.3?} fin {:.3?} com {:.4?} v {:.4?} head {:.4}",
                (0..4).map(|k| s.joint(k).0).collect::<Vec<_>>(),
                (0..4).map(|k| s.fin(k).0).collect::<Vec<_>>(),
                c,
                v,
                s.heading_rad()
            );
        }
    }
}
