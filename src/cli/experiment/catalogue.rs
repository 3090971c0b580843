//! The experiments' catalogue: which experiments there are, their conditions (scenario,
//! overrides, stop rules, state-triggered damage), run lengths and behaviour classes.

use clap::ValueEnum;

/// Which experiment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Which {
    /// Swimmer, μ fixed at 0, SAM on/off: the stable behaviours and their speeds.
    Table1,
    /// Swimmer without vs with chaotic search: where it settles.
    Fig6,
    /// Swimmer with SAM vs a fixed sensor gain: how long the search takes.
    Fig10,
    /// Swimmer with fin 4 at 10 %: μ fixed at 0 (what is stable), and search with learning
    /// off/on (what it settles on).
    Fig11,
    /// Swimmer whose fin 4 is shortened 200 cycles after a settle on a fast gait: how often
    /// and how soon it re-settles.
    Fig13,
    /// Quadruped: SAM off/on × learning off/on; how long each settled gait holds.
    Fig15,
}

/// Cycles of μ = 0 after which a run that only needs its settled behaviour stops.
pub const STOP_AFTER_MU0_CYCLES: f64 = 200.0;
/// fig13 damages fin 4 once a μ = 0 stretch has lasted this long (cycles): 200 cycles after the
/// settle (issue 12).
pub const FIG13_AFTER_SETTLE_CYCLES: f64 = 200.0;
/// The fastest gait of the ten-seed lab table (seeds 1–10, README), `experiment --fastest-mps`'s
/// default (a body of other settings has another fastest gait): fig13 damages only a gait at
/// least half as fast (m/s).
pub const FIG13_FASTEST_MPS: f64 = 0.0434;
/// Cycles watched after fig13's damage: a re-settle must start within
/// [`FIG13_RECOVER_WITHIN_CYCLES`] and then last 100 cycles.
pub const FIG13_WATCH_CYCLES: f64 = 600.0;
/// A re-settle that starts within this many cycles of the damage counts as recovered.
pub const FIG13_RECOVER_WITHIN_CYCLES: f64 = 500.0;
/// The sensor gain matched to the swimmer's settled SAM gain: e^A with A = 2.03, the median log
/// gain of intact fins at μ = 0 (EXPERIMENTS.md, Stage 2 rerun).
pub const MATCHED_SENSOR_GAIN: f64 = 7.61;

/// A damage applied once the run has settled on a fast enough gait, instead of at a fixed cycle.
#[derive(Debug, Clone, Copy)]
pub struct SettleDamage {
    /// The damage.
    pub damage: crate::scenario::Damage,
    /// Cycles a μ = 0 stretch must have lasted.
    pub after_mu0_cycles: f64,
    /// The mean speed over that stretch's last 100 cycles must be at least this (m/s).
    pub min_speed_mps: f64,
    /// Cycles watched after the damage; the run stops then, or once re-settled.
    pub watch_cycles: f64,
}

/// One condition of an experiment.
#[derive(Debug, Clone)]
pub struct Condition {
    /// Its name in the results.
    pub name: &'static str,
    /// Built-in scenario.
    pub scenario: &'static str,
    /// `--set` overrides.
    pub sets: Vec<String>,
    /// Stop once μ has stayed 0 this long (cycles), counting from `not_before` at the earliest.
    pub stop_after_mu0: Option<(f64, f64)>,
    /// Cycles per run for this condition, instead of the experiment's.
    pub cycles: Option<f64>,
    /// A damage triggered by a settle on a fast gait (fig13).
    pub after_settle: Option<SettleDamage>,
}

impl Condition {
    /// This condition's run length under the experiment's `cycles`: its own protocol's length
    /// (fig6's and fig11's μ = 0 arms: 300), never more than `cycles`, so `--cycles` caps every arm.
    pub fn cap(&self, cycles: f64) -> f64 {
        self.cycles.map_or(cycles, |own| own.min(cycles))
    }
}

fn cond(
    name: &'static str,
    scenario: &'static str,
    sets: &[&str],
    stop: Option<(f64, f64)>,
) -> Condition {
    Condition {
        name,
        scenario,
        sets: sets.iter().map(|s| s.to_string()).collect(),
        stop_after_mu0: stop,
        cycles: None,
        after_settle: None,
    }
}

impl Which {
    /// The conditions with `extra` overrides appended to each (`experiment --set`) and fig13's
    /// damage threshold taken from `fastest_mps` (`experiment --fastest-mps`: half of it).
    pub fn conditions_with(self, extra: &[String], fastest_mps: f64) -> Vec<Condition> {
        let mut cs = self.conditions();
        for c in &mut cs {
            c.sets.extend(extra.iter().cloned());
            if let Some(sd) = &mut c.after_settle {
                sd.min_speed_mps = 0.5 * fastest_mps;
            }
        }
        cs
    }

    /// The experiment's conditions.
    pub fn conditions(self) -> Vec<Condition> {
        let settle = Some((STOP_AFTER_MU0_CYCLES, 0.0));
        let mu0 = ["controller.search=false", "controller.mu_fixed=0"];
        match self {
            Which::Table1 => vec![
                cond(
                    "mu0_sam",
                    "swimmer",
                    &[mu0[0], mu0[1], "controller.learning=false"],
                    None,
                ),
                cond(
                    "mu0_fixed_gain",
                    "swimmer",
                    &[
                        mu0[0],
                        mu0[1],
                        "controller.learning=false",
                        "controller.sam=false",
                    ],
                    None,
                ),
                Condition {
                    sets: vec![
                        mu0[0].to_string(),
                        mu0[1].to_string(),
                        "controller.learning=false".to_string(),
                        "controller.sam=false".to_string(),
                        format!("controller.fixed_sensor_gain={MATCHED_SENSOR_GAIN}"),
                    ],
                    ..cond("mu0_matched_gain", "swimmer", &[], None)
                },
            ],
            Which::Fig6 => vec![
                Condition {
                    cycles: Some(Which::Table1.default_cycles()),
                    ..cond(
                        "no_search",
                        "swimmer",
                        &[mu0[0], mu0[1], "controller.learning=false"],
                        None,
                    )
                },
                cond("search", "swimmer", &["controller.learning=false"], settle),
            ],
            Which::Fig10 => vec![
                cond("sam", "swimmer", &["controller.learning=false"], settle),
                cond(
                    "fixed_gain",
                    "swimmer",
                    &["controller.learning=false", "controller.sam=false"],
                    settle,
                ),
            ],
            Which::Fig11 => vec![
                Condition {
                    cycles: Some(Which::Table1.default_cycles()),
                    ..cond(
                        "damaged_no_search",
                        "swimmer-damaged-fin",
                        &[mu0[0], mu0[1], "controller.learning=false"],
                        None,
                    )
                },
                cond(
                    "damaged_learning_off",
                    "swimmer-damaged-fin",
                    &["controller.learning=false"],
                    settle,
                ),
                cond("damaged_learning_on", "swimmer-damaged-fin", &[], settle),
            ],
            Which::Fig13 => vec![Condition {
                after_settle: Some(SettleDamage {
                    damage: crate::scenario::Damage::ShortenFin {
                        arm: 4,
                        fraction: 0.1,
                    },
                    after_mu0_cycles: FIG13_AFTER_SETTLE_CYCLES,
                    min_speed_mps: 0.5 * FIG13_FASTEST_MPS,
                    watch_cycles: FIG13_WATCH_CYCLES,
                }),
                ..cond("fin4_damaged_after_settle", "swimmer", &[], None)
            }],
            Which::Fig15 => FIG15_CONDITIONS
                .iter()
                .map(|&(name, sam, learning)| Condition {
                    name,
                    scenario: "quadruped",
                    sets: vec![
                        format!("controller.sam={sam}"),
                        format!("controller.learning={learning}"),
                    ],
                    stop_after_mu0: None,
                    cycles: None,
                    after_settle: None,
                })
                .collect(),
        }
    }

    /// Default cycles per run.
    pub fn default_cycles(self) -> f64 {
        match self {
            Which::Table1 => 300.0,
            Which::Fig6 | Which::Fig11 => 1500.0,
            Which::Fig10 | Which::Fig15 => 3000.0,
            // A settle by ≈ 2000 cycles, 200 more before the damage, 600 watched after it.
            Which::Fig13 => 2800.0,
        }
    }

    /// The behaviour classes its runs are sorted into: the swimmer's, none for the quadruped.
    pub fn classes(self) -> &'static [crate::analysis::classify::Behaviour] {
        match self {
            Which::Fig15 => &[],
            _ => &crate::analysis::classify::Behaviour::ALL,
        }
    }

    /// Its name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Which::Table1 => "table1",
            Which::Fig6 => "fig6",
            Which::Fig10 => "fig10",
            Which::Fig11 => "fig11",
            Which::Fig13 => "fig13",
            Which::Fig15 => "fig15",
        }
    }
}

/// The four conditions of Fig. 15: (name, sam, learning).
pub const FIG15_CONDITIONS: [(&str, bool, bool); 4] = [
    ("sam_off_learning_off", false, false),
    ("sam_off_learning_on", false, true),
    ("sam_on_learning_off", true, false),
    ("sam_on_learning_on", true, true),
];
