//! Shareable links to a state of the lab: the web page's URL parameters (`scenario`, `seed`,
//! `speed`, and the headless modes `digest_cycles`, `bench_steps`), parsed and validated here so that native tests cover them.

use super::parse_speed;
use crate::Scenario;

/// What the page's URL asks for.
#[derive(Debug, Clone, PartialEq)]
pub struct PageParams {
    /// Built-in scenario name.
    pub scenario: String,
    /// RNG seed, if given.
    pub seed: Option<u64>,
    /// Speed (`None` = as fast as possible).
    pub speed: Option<f64>,
    /// When set, compute the digest of a headless run of this many cycles instead of the lab.
    pub digest_cycles: Option<f64>,
    /// When set, time this many headless steps of the scenario instead of the lab.
    pub bench_steps: Option<u64>,
}

/// Parses a query string like `?scenario=quadruped&seed=3&speed=max`. Unknown keys are an error,
/// so a mistyped link says so instead of silently showing something else.
pub fn parse_query(query: &str) -> Result<PageParams, String> {
    let mut p = PageParams {
        scenario: "swimmer".to_string(),
        seed: None,
        speed: Some(1.0),
        digest_cycles: None,
        bench_steps: None,
    };
    for pair in query
        .trim_start_matches('?')
        .split('&')
        .filter(|s| !s.is_empty())
    {
        let (k, v) = pair.split_once('=').unwrap_or((pair, ""));
        match k {
            "scenario" => p.scenario = v.to_string(),
            "seed" => {
                p.seed = Some(
                    v.parse()
                        .map_err(|_| format!("URL parameter seed=`{v}` is not a whole number ≥ 0"))?,
                )
            }
            "speed" => p.speed = parse_speed(v)?,
            "digest_cycles" => match v.parse::<f64>() {
                Ok(c) if c > 0.0 && c <= 1.0e4 => p.digest_cycles = Some(c),
                _ => return Err(format!("URL parameter digest_cycles=`{v}`: allowed 0 < cycles ≤ 10000")),
            },
            "bench_steps" => match v.parse::<u64>() {
                Ok(n) if (1..=10_000_000).contains(&n) => p.bench_steps = Some(n),
                _ => return Err(format!("URL parameter bench_steps=`{v}`: allowed 1–10000000")),
            },
            _ => {
                return Err(format!(
                    "unknown URL parameter `{k}`: allowed are scenario, seed, speed, digest_cycles, bench_steps"
                ))
            }
        }
    }
    Ok(p)
}

/// The scenario the parameters name, validated.
pub fn scenario_of(p: &PageParams) -> Result<Scenario, String> {
    let text = crate::scenario::builtin(&p.scenario).ok_or_else(|| {
        let names: Vec<&str> = crate::scenario::BUILTIN.iter().map(|(n, _)| *n).collect();
        format!(
            "unknown scenario `{}` in the URL: built-in scenarios are {}",
            p.scenario,
            names.join(", ")
        )
    })?;
    let overrides: Vec<String> = p
        .digest_cycles
        .iter()
        .map(|c| format!("cycles={c:?}"))
        .collect();
    let mut scenario = Scenario::parse(text, &p.scenario, &overrides).map_err(|e| e.to_string())?;
    // Any u64 (TOML's integers stop at 2⁶³ − 1).
    if let Some(seed) = p.seed {
        scenario.seed = seed;
    }
    Ok(scenario)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_link_names_scenario_seed_and_speed() {
        let p = parse_query("?scenario=quadruped&seed=3&speed=max").expect("valid");
        assert_eq!(p.scenario, "quadruped");
        assert_eq!(p.seed, Some(3));
        assert_eq!(p.speed, None);
        let s = scenario_of(&p).expect("built-in");
        assert_eq!(s.seed, 3);
        assert_eq!(s.robot, crate::sim::robot::RobotKind::Quadruped);
        let d = parse_query("").expect("defaults");
        assert_eq!(
            (d.scenario.as_str(), d.seed, d.speed),
            ("swimmer", None, Some(1.0))
        );
        let dig = parse_query("digest_cycles=3&seed=7").expect("digest");
        let s = scenario_of(&dig).expect("swimmer");
        assert_eq!((s.seed, s.cycles), (7, 3.0));
        assert_eq!(
            parse_query("bench_steps=40000").expect("bench").bench_steps,
            Some(40_000)
        );
    }

    #[test]
    fn a_bad_link_says_what_is_wrong() {
        let e = parse_query("?seed=-1").expect_err("negative seed");
        assert!(e.contains("seed") && e.contains("-1"), "{e}");
        let e = parse_query("?speed=0").expect_err("zero speed");
        assert!(e.contains("0.01–1000"), "{e}");
        assert!(parse_query("?bench_steps=0").is_err());
        let e = parse_query("?sed=3").expect_err("typo");
        assert!(
            e.contains("`sed`") && e.contains("scenario, seed, speed"),
            "{e}"
        );
        let p = parse_query("?scenario=dolphin").expect("parses");
        let e = scenario_of(&p).expect_err("unknown");
        assert!(
            e.contains("dolphin") && e.contains("swimmer-damaged-fin"),
            "{e}"
        );
    }
}
