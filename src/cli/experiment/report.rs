//! The experiments' markdown reports: per condition, settling, behaviour classes and speeds
//! with 95 % intervals beside the paper's result; fig13's recovery table and fig15's hold table.

use super::catalogue::*;
use super::{RunRecord, STOP_AFTER_MU0_CYCLES};
use crate::analysis::summary::{RunSummary, SETTLE_CYCLES};
use crate::cli::stats::{median, median_ci, wilson};

/// The paper's result that each experiment is compared with (SPEC §5).
pub fn paper_says(which: Which) -> &'static str {
    match which {
        Which::Table1 => "Table 1 (μ = 0, > 1000 runs): six stable behaviours — ST (4 variants, E 0.7), STC (8, 0.6), R (2, 0.06), PL (4, 0.04), VB (2, 0.03), BA (1, 0.0); PL only with sensor adaptation.",
        Which::Fig6 => "Fig. 6 (100 runs each): with chaotic search the swimmer settles far more often on ST/STC than without; R is never stabilised by search.",
        Which::Fig10 => "Fig. 10: with sensor adaptation it stabilises within ~1000 cycles; with a fixed gain (H = 7.4·s) some runs take up to 10× longer and some bad-lock on rotation or vibration.",
        Which::Fig11 => "Fig. 11: with the damaged fin only BA is stable without search; with learning a high-performing transient pattern is captured after a few trials.",
        Which::Fig13 => "Fig. 13: after damage mid-run the speed drops, the search restarts and a new gait is found within a few hundred cycles.",
        Which::Fig15 => "Fig. 15: without adaptation gaits degrade fast, with adaptation slowly; adaptation plus learning holds them; learning without adaptation does not.",
    }
}

/// A markdown header row: `lead` columns, one per behaviour class in `classes`, then `tail`
/// columns.
fn behaviour_header(
    lead: &[&str],
    classes: &[crate::analysis::classify::Behaviour],
    tail: &[&str],
) -> String {
    let labels = classes.iter().map(|b| b.label());
    let cols: Vec<&str> = lead
        .iter()
        .copied()
        .chain(labels)
        .chain(tail.iter().copied())
        .collect();
    format!("| {} |\n|{}\n", cols.join(" | "), "---|".repeat(cols.len()))
}

/// The records of one condition.
pub(crate) fn runs_of<'a>(records: &'a [RunRecord], condition: &str) -> Vec<&'a RunRecord> {
    records
        .iter()
        .filter(|r| r.condition == condition)
        .collect()
}

/// The runs among `rs` whose behaviour over the last 100 cycles is `b`.
pub(crate) fn in_class<'a>(
    rs: &'a [&'a RunRecord],
    b: crate::analysis::classify::Behaviour,
) -> impl Iterator<Item = &'a RunRecord> + 'a {
    rs.iter()
        .copied()
        .filter(move |r| r.summary.behaviour.as_deref() == Some(b.label()))
}

/// The general report: per condition, settling, behaviour classes and speeds, with 95 % intervals.
pub fn report(which: Which, records: &[RunRecord], cycles: f64, fastest_mps: f64) -> String {
    let mut out = format!(
        "# Experiment {}\n\nPaper: {}\n\n",
        which.name(),
        paper_says(which)
    );
    let classes = which.classes();
    out += &behaviour_header(
        &[
            "condition",
            "runs",
            "settled (95 % CI)",
            "median settle cycle [95 % CI]",
        ],
        classes,
        &["mean speed last 100 cycles, m/s (± 95 %)"],
    );
    for c in which.conditions() {
        let rs = runs_of(records, c.name);
        if rs.is_empty() {
            continue;
        }
        let n = rs.len();
        let settled: Vec<f64> = rs.iter().filter_map(|r| r.summary.settled_cycle).collect();
        let (lo, hi) = wilson(settled.len(), n);
        let med = median_ci(&settled).map_or("—".to_string(), |(m, a, b)| {
            format!("{m:.0} [{a:.0}, {b:.0}]")
        });
        out += &format!(
            "| {} | {n} | {} ({:.0}–{:.0} %) | {med} |",
            c.name,
            settled.len(),
            100.0 * lo,
            100.0 * hi
        );
        for &b in classes {
            let k = in_class(&rs, b).count();
            let (lo, hi) = wilson(k, n);
            out += &if k == 0 {
                " 0 |".to_string()
            } else {
                format!(" {k} ({:.0}–{:.0} %) |", 100.0 * lo, 100.0 * hi)
            };
        }
        let speeds: Vec<f64> = rs.iter().map(|r| r.summary.mean_speed_last100).collect();
        let mean = speeds.iter().sum::<f64>() / n as f64;
        let sd =
            (speeds.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n.max(2) - 1) as f64).sqrt();
        out += &format!(" {mean:.4} ± {:.4} |\n", 1.96 * sd / (n as f64).sqrt());
    }
    if !classes.is_empty() {
        out += "\nMean speed by behaviour (m/s, last 100 cycles; n):\n\n";
        out += &behaviour_header(&["condition"], classes, &[]);
    }
    for c in which.conditions().iter().filter(|_| !classes.is_empty()) {
        let rs = runs_of(records, c.name);
        if rs.is_empty() {
            continue;
        }
        out += &format!("| {} |", c.name);
        for &b in classes {
            let v: Vec<f64> = in_class(&rs, b)
                .map(|r| r.summary.mean_speed_last100)
                .collect();
            out += &if v.is_empty() {
                " — |".to_string()
            } else {
                format!(
                    " {:.4} ({}) |",
                    v.iter().sum::<f64>() / v.len() as f64,
                    v.len()
                )
            };
        }
        out += "\n";
    }
    if which == Which::Fig13 {
        out += &fig13_report(records, fastest_mps);
    }
    if which == Which::Fig15 {
        out += "\n";
        out += &fig15_report(records);
    }
    let early = if which
        .conditions()
        .iter()
        .any(|c| c.stop_after_mu0.is_some())
    {
        format!("at most {cycles} cycles (conditions that only need the settled behaviour stop after {STOP_AFTER_MU0_CYCLES} cycles of μ = 0)")
    } else if which.conditions().iter().any(|c| c.after_settle.is_some()) {
        format!("at most {cycles} cycles (a damaged run stops once re-settled for {SETTLE_CYCLES} cycles or {FIG13_WATCH_CYCLES} cycles after the damage; an undamaged one {FIG13_WATCH_CYCLES} cycles before the end)")
    } else {
        format!("{cycles} cycles, none stopped early")
    };
    let behaviour = if classes.is_empty() {
        ""
    } else {
        "; behaviour over the last 100 cycles (`analysis::classify`)"
    };
    out += &format!(
        "\nRuns of {early}{behaviour}; intervals: Wilson for shares, order statistics for medians, normal for means.\n"
    );
    out
}

/// fig13's recovery table: of the runs that were damaged, how many restarted the search and how
/// many re-settled within [`FIG13_RECOVER_WITHIN_CYCLES`].
pub fn fig13_report(records: &[RunRecord], fastest_mps: f64) -> String {
    let damaged: Vec<&RunRecord> = records
        .iter()
        .filter(|r| r.damage_cycle.is_some())
        .collect();
    let n = damaged.len();
    let share_of = |k: usize, total: usize| {
        let (lo, hi) = wilson(k, total);
        format!("{k} of {total} ({:.0}–{:.0} %)", 100.0 * lo, 100.0 * hi)
    };
    let share = |k: usize| share_of(k, n);
    let searched = damaged
        .iter()
        .filter(|r| r.searched_within_100 == Some(true))
        .count();
    let rec: Vec<f64> = damaged.iter().filter_map(|r| r.recovery_cycles).collect();
    let within = rec
        .iter()
        .filter(|&&c| c <= FIG13_RECOVER_WITHIN_CYCLES)
        .count();
    let col = |f: fn(&RunRecord) -> Option<f64>| -> Vec<f64> {
        damaged.iter().filter_map(|r| f(r)).collect()
    };
    let fmt = |v: &[f64], p: usize| {
        median_ci(v).map_or("—".to_string(), |(m, a, b)| {
            format!("{m:.p$} [{a:.p$}, {b:.p$}]")
        })
    };
    let before = col(|r| r.speed_before_mps);
    let after = col(|r| r.speed_after_mps);
    let at = col(|r| r.damage_cycle);
    format!(
        "\nDamage (fin 4 to 10 %) once a μ = 0 stretch has lasted {FIG13_AFTER_SETTLE_CYCLES} cycles on a gait of ≥ {:.4} m/s (half the fastest, {fastest_mps} m/s), if that happens by {FIG13_WATCH_CYCLES} cycles before the end:\n\n\
         | quantity | value |\n|---|---|\n\
         | runs damaged | {} |\n\
         | damage cycle, median [95 % CI] | {} |\n\
         | search restarted (μ ≠ 0) within 100 cycles | {} |\n\
         | re-settled (100 cycles of μ = 0 after μ left 0) within {FIG13_RECOVER_WITHIN_CYCLES} cycles | {} |\n\
         | re-settled while watched ({FIG13_WATCH_CYCLES} cycles) | {} |\n\
         | cycles from damage to re-settle, median [95 % CI] | {} |\n\
         | speed over the 100 cycles before the damage, m/s | {} |\n\
         | speed over the last 100 cycles, m/s | {} |\n",
        0.5 * fastest_mps,
        share_of(n, records.len()),
        fmt(&at, 0),
        share(searched),
        share(within),
        share(rec.len()),
        fmt(&rec, 0),
        fmt(&before, 4),
        fmt(&after, 4),
    )
}

/// The markdown table of Fig. 15 from finished runs.
pub fn fig15_report(records: &[RunRecord]) -> String {
    let mut out = String::from(
        "| condition | runs | settled | hold ≥ 500 cycles | median hold (cycles, settled runs) | still holding at the end | median settled speed (m/s) | median share of time with μ = 0 | median longest μ = 0 stretch (cycles) | median speed, last 100 cycles (m/s) |\n|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for (name, _, _) in FIG15_CONDITIONS {
        let rs: Vec<&RunSummary> = records
            .iter()
            .filter(|r| r.condition == name)
            .map(|r| &r.summary)
            .collect();
        let settled: Vec<&&RunSummary> = rs.iter().filter(|s| s.hold_cycles.is_some()).collect();
        let mut holds: Vec<f64> = settled.iter().filter_map(|s| s.hold_cycles).collect();
        let long = holds.iter().filter(|&&h| h >= 500.0).count();
        let censored = settled.iter().filter(|s| s.hold_censored).count();
        let mut speeds: Vec<f64> = settled.iter().filter_map(|s| s.settled_speed_mps).collect();
        let fmt = |v: Option<f64>, p: usize| v.map_or("—".to_string(), |x| format!("{x:.p$}"));
        let mut mu0: Vec<f64> = rs.iter().map(|s| s.mu_zero_fraction).collect();
        let mut stretch: Vec<f64> = rs.iter().map(|s| s.longest_mu_zero_cycles).collect();
        let mut last: Vec<f64> = rs.iter().map(|s| s.mean_speed_last100).collect();
        out += &format!(
            "| {name} | {} | {} | {long} | {} | {censored} | {} | {} | {} | {} |\n",
            rs.len(),
            settled.len(),
            fmt(median(&mut holds), 0),
            fmt(median(&mut speeds), 4),
            fmt(median(&mut mu0), 2),
            fmt(median(&mut stretch), 0),
            fmt(median(&mut last), 4)
        );
    }
    out += "\nHold: cycles from the first settle (the start of 100 cycles with μ = 0) during which the 10-cycle speed kept ≥ 50 % of the settled speed; a hold still going at the end counts its length so far.\n";
    out
}
