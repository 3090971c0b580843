//! Batches of headless runs, shared by `experiment` and `sweep`: the run record (one JSON line
//! per finished run, written in one write so a kill leaves a whole record or a cut last line
//! that the next resume sets aside), the folder's `manifest.json` (a resume with other settings
//! is refused), its locks, the parallel runner (rayon), and job arrays: a batch's items (condition
//! × seed, in a fixed order) are dealt round-robin to the tasks of a Slurm job array
//! (`SLURM_ARRAY_TASK_ID`), a Kubernetes Indexed Job (`JOB_COMPLETION_INDEX` with
//! `--task-count`) or `--shard i/n`; each task appends to its own `runs.shard-I-of-N.jsonl` in the
//! shared folder, and `--merge` (or any rerun without a task) reads every runs file of the folder
//! and writes the report, identical to a one-process run of the same batch.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::analysis::summary::RunSummary;

/// One finished run of a batch.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunRecord {
    /// Condition name, e.g. `sam_on_learning_on`.
    pub condition: String,
    /// The run's summary.
    pub summary: RunSummary,
    /// Mid-run damage only: the cycle of the damage (null if it never came: no settle on a
    /// fast enough gait in time).
    #[serde(default)]
    pub damage_cycle: Option<f64>,
    /// Mid-run damage only: whether μ left 0 within 100 cycles of the damage (the search
    /// restarted).
    #[serde(default)]
    pub searched_within_100: Option<bool>,
    /// Mid-run damage only: cycles from the damage to the start of the first 100-cycle μ = 0
    /// stretch after μ left 0 (null if it never re-settled while watched).
    #[serde(default)]
    pub recovery_cycles: Option<f64>,
    /// Mid-run damage only: mean speed over the 100 cycles before the damage (m/s).
    #[serde(default)]
    pub speed_before_mps: Option<f64>,
    /// Mid-run damage only: mean speed over the last 100 cycles (m/s).
    #[serde(default)]
    pub speed_after_mps: Option<f64>,
}

/// The per-run CSV.
pub fn csv(records: &[RunRecord]) -> String {
    let mut out = String::from("condition,seed,cycles,settled_cycle,behaviour,mean_speed_last100,net_speed_last100,settled_speed_mps,hold_cycles,mu_zero_fraction,longest_mu_zero_cycles,turn_deg_per_cycle_last100,phase_12_pi,phase_13_pi,phase_14_pi,damage_cycle,searched_within_100,recovery_cycles,speed_before_mps,speed_after_mps\n");
    let o = |v: Option<f64>| v.map_or(String::new(), |x| format!("{x}"));
    for r in records {
        let s = &r.summary;
        out += &format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
            r.condition,
            s.seed,
            s.cycles,
            o(s.settled_cycle),
            s.behaviour.as_deref().unwrap_or(""),
            s.mean_speed_last100,
            s.net_speed_last100,
            o(s.settled_speed_mps),
            o(s.hold_cycles),
            s.mu_zero_fraction,
            s.longest_mu_zero_cycles,
            s.turn_deg_per_cycle_last100,
            o(s.phase_diffs_pi[0]),
            o(s.phase_diffs_pi[1]),
            o(s.phase_diffs_pi[2]),
            o(r.damage_cycle),
            r.searched_within_100
                .map_or(String::new(), |b| b.to_string()),
            o(r.recovery_cycles),
            o(r.speed_before_mps),
            o(r.speed_after_mps),
        );
    }
    out
}

/// What a batch folder holds (`manifest.json`): a resume, a task of an array and a merge must
/// ask for the same.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// Experiment name, or `sweep` with the scenario, e.g. `sweep swimmer`.
    pub experiment: String,
    /// Cycles per run.
    pub cycles: f64,
    /// `--set` overrides, in order.
    pub sets: Vec<String>,
    /// A sweep's `--grid` axes, in order (none for an experiment).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub grid: Vec<String>,
    /// Other options that change the runs (e.g. fig13's `--fastest-mps`), as given.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub options: Vec<String>,
    /// The build's crate version (a difference only warns: records stay valid, digests may
    /// differ).
    pub version: String,
}

/// Writes `manifest.json` into a new folder; in a folder that has one, refuses settings that
/// differ from it, naming the difference. A folder of runs from before manifests adopts these.
/// The tasks of an array start together: the file is written aside and linked into place, so
/// exactly one of them creates it and the others compare with it.
pub fn check_manifest(out_dir: &Path, want: &Manifest) -> Result<()> {
    let path = out_dir.join("manifest.json");
    if !path.exists() {
        let tmp = out_dir.join(format!(
            ".manifest.json.{}-{}",
            host_name(),
            std::process::id()
        ));
        std::fs::write(&tmp, serde_json::to_string_pretty(want)? + "\n")
            .with_context(|| format!("cannot write `{}`", tmp.display()))?;
        match std::fs::hard_link(&tmp, &path) {
            Ok(()) => {
                let _ = std::fs::remove_file(&tmp);
                return Ok(());
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                let _ = std::fs::remove_file(&tmp);
            }
            // A file system without hard links: a rename instead, which a task starting at the
            // same moment may repeat (with other settings, every later task still refuses).
            Err(_) if !path.exists() => {
                std::fs::rename(&tmp, &path)
                    .with_context(|| format!("cannot write `{}`", path.display()))?;
                return Ok(());
            }
            Err(_) => {
                let _ = std::fs::remove_file(&tmp);
            }
        }
    }
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("cannot read `{}`", path.display()))?;
    let have: Manifest = serde_json::from_str(&text)
        .with_context(|| format!("`{}` is not a batch manifest", path.display()))?;
    let mut diff = Vec::new();
    if have.experiment != want.experiment {
        diff.push(format!(
            "experiment `{}` (asked: `{}`)",
            have.experiment, want.experiment
        ));
    }
    if have.cycles != want.cycles {
        diff.push(format!("--cycles {} (asked: {})", have.cycles, want.cycles));
    }
    if have.sets != want.sets {
        diff.push(format!("--set {:?} (asked: {:?})", have.sets, want.sets));
    }
    if have.grid != want.grid {
        diff.push(format!("--grid {:?} (asked: {:?})", have.grid, want.grid));
    }
    if have.options != want.options {
        diff.push(format!("{:?} (asked: {:?})", have.options, want.options));
    }
    anyhow::ensure!(
        diff.is_empty(),
        "`{}` holds runs made with {}: resume with the same settings, or use another --out",
        out_dir.display(),
        diff.join(", ")
    );
    if have.version != want.version {
        eprintln!(
            "note: `{}` was started by chaoslab {}, this is {}",
            out_dir.display(),
            have.version,
            want.version
        );
    }
    Ok(())
}

/// This machine's host name (`?` where it cannot be read): locks name it, since the tasks of an
/// array on a shared folder run on many nodes and a process id means something on one only.
pub fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .or_else(|| std::env::var("HOSTNAME").ok())
        .map(|h| h.trim().to_string())
        .filter(|h| !h.is_empty())
        .unwrap_or_else(|| "?".to_string())
}

/// A lock file while a process writes one runs file of a folder (`.lock` for the whole batch,
/// `.lock.shard-I-of-N` for a task): a second process on the same file is refused. It holds the
/// owner's process id and host; a lock of this host whose process is gone (a killed batch) is
/// taken over with a note, one of another host is refused (its process cannot be seen from
/// here). Removed when dropped.
pub struct OutLock {
    path: PathBuf,
}

impl OutLock {
    /// Takes the lock `name` in `out_dir` or says who holds it.
    pub fn take(out_dir: &Path, name: &str) -> Result<Self> {
        let path = out_dir.join(name);
        let me = std::process::id();
        let host = host_name();
        for _ in 0..2 {
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&path)
            {
                Ok(mut f) => {
                    f.write_all(format!("{me} {host}\n").as_bytes())
                        .with_context(|| format!("cannot write `{}`", path.display()))?;
                    return Ok(Self { path });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let text = std::fs::read_to_string(&path).unwrap_or_default();
                    let mut words = text.split_whitespace();
                    let owner = words.next().and_then(|t| t.parse::<u32>().ok());
                    let owner_host = words.next().unwrap_or(&host).to_string();
                    let who = format!(
                        "process {}{}",
                        owner.map_or("?".to_string(), |p| p.to_string()),
                        if owner_host == host {
                            String::new()
                        } else {
                            format!(" on host {owner_host}")
                        }
                    );
                    let alive = owner_host != host
                        || owner.is_some_and(|pid| {
                            !Path::new("/proc/self").exists()
                                || Path::new(&format!("/proc/{pid}")).exists()
                        });
                    anyhow::ensure!(
                        !alive,
                        "another chaoslab ({who}) is writing `{}`: wait for it, or use another --out (if no such process runs, delete `{}`)",
                        out_dir.display(),
                        path.display()
                    );
                    eprintln!(
                        "note: taking over `{}` from {who}, which is gone",
                        path.display()
                    );
                    std::fs::remove_file(&path)
                        .with_context(|| format!("cannot remove `{}`", path.display()))?;
                }
                Err(e) => {
                    return Err(e).with_context(|| format!("cannot create `{}`", path.display()))
                }
            }
        }
        anyhow::bail!("cannot take the lock `{}`", path.display())
    }
}

impl Drop for OutLock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// A `runs.jsonl` whose last line has no newline was cut by a kill mid-write: that line is
/// moved to `runs.jsonl.partial` (appended, so nothing is lost) and the file truncated to its last
/// complete record, so the run is redone on resume. Says so on stderr.
pub fn set_aside_partial_line(jsonl: &Path) -> Result<()> {
    let bytes =
        std::fs::read(jsonl).with_context(|| format!("cannot read `{}`", jsonl.display()))?;
    if bytes.is_empty() || bytes.ends_with(b"\n") {
        return Ok(());
    }
    let keep = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    let partial_path = jsonl.with_extension("jsonl.partial");
    let mut partial = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&partial_path)
        .with_context(|| format!("cannot write `{}`", partial_path.display()))?;
    partial
        .write_all(&bytes[keep..])
        .and_then(|_| partial.write_all(b"\n"))
        .with_context(|| format!("cannot write `{}`", partial_path.display()))?;
    std::fs::OpenOptions::new()
        .write(true)
        .open(jsonl)
        .and_then(|f| f.set_len(keep as u64))
        .with_context(|| format!("cannot truncate `{}`", jsonl.display()))?;
    eprintln!(
        "note: the last line of `{}` was cut off (a run killed mid-write); it was moved to `{}` and that run will be redone",
        jsonl.display(),
        partial_path.display()
    );
    Ok(())
}

/// One task of a job array: the items `k` with `k mod count = index` (0-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Task {
    /// 0-based index, `0 ≤ index < count`.
    pub index: u64,
    /// Tasks in the array.
    pub count: u64,
}

impl Task {
    /// The runs file this task appends to (1-based in the name, as `--shard`).
    pub fn runs_file(&self) -> String {
        format!("runs.shard-{}-of-{}.jsonl", self.index + 1, self.count)
    }

    /// Its lock file.
    pub fn lock_file(&self) -> String {
        format!(".lock.shard-{}-of-{}", self.index + 1, self.count)
    }

    /// Whether item `k` of the batch is this task's.
    pub fn takes(&self, k: usize) -> bool {
        k as u64 % self.count == self.index
    }
}

/// The most tasks an array may have.
pub const MAX_TASKS: u64 = 1_000_000;

/// Parses `--shard i/n` (1-based) into a task.
pub fn parse_shard(text: &str) -> Result<Task> {
    let bad = || anyhow::anyhow!("--shard `{text}`: expected I/N with 1 ≤ I ≤ N, e.g. 2/4");
    let (i, n) = text.split_once('/').ok_or_else(bad)?;
    let (i, n): (u64, u64) = (
        i.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    anyhow::ensure!((1..=MAX_TASKS).contains(&n) && (1..=n).contains(&i), bad());
    Ok(Task {
        index: i - 1,
        count: n,
    })
}

/// Which part of the batch this process runs: `--shard` first, else a Slurm array task
/// (`SLURM_ARRAY_TASK_ID`, `_COUNT`, `_MIN`, `_STEP`), else a Kubernetes Indexed Job's
/// `JOB_COMPLETION_INDEX` with `--task-count`; `None` for the whole batch (also for an array of
/// one task). `env` reads a variable (the process environment, or a test's map). Returns the
/// task and where it came from.
pub fn select_task(
    shard: Option<&str>,
    task_count: Option<u64>,
    env: impl Fn(&str) -> Option<String>,
) -> Result<Option<(Task, String)>> {
    let num = |name: &str| -> Result<Option<u64>> {
        env(name)
            .map(|v| {
                v.trim()
                    .parse::<u64>()
                    .map_err(|_| anyhow::anyhow!("{name}=`{v}` is not a whole number ≥ 0"))
            })
            .transpose()
    };
    let task = if let Some(s) = shard {
        anyhow::ensure!(
            task_count.is_none(),
            "--task-count goes with JOB_COMPLETION_INDEX; --shard I/N names its count itself"
        );
        Some((parse_shard(s)?, format!("--shard {s}")))
    } else if let Some(id) = num("SLURM_ARRAY_TASK_ID")? {
        let count = num("SLURM_ARRAY_TASK_COUNT")?.context(
            "SLURM_ARRAY_TASK_ID is set but SLURM_ARRAY_TASK_COUNT is not: run the batch as `sbatch --array=0-N …`",
        )?;
        let min = num("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
        let step = num("SLURM_ARRAY_TASK_STEP")?.unwrap_or(1);
        anyhow::ensure!(
            step >= 1,
            "SLURM_ARRAY_TASK_STEP=0: an array's step is at least 1"
        );
        anyhow::ensure!(
            (1..=MAX_TASKS).contains(&count),
            "SLURM_ARRAY_TASK_COUNT={count}: an array has 1 to {MAX_TASKS} tasks"
        );
        if let Some(max) = num("SLURM_ARRAY_TASK_MAX")? {
            let spanned = max
                .checked_sub(min)
                .map(|span| span / step + 1)
                .filter(|_| (max - min) % step == 0);
            anyhow::ensure!(
                spanned == Some(count),
                "SLURM_ARRAY_TASK_COUNT={count} disagrees with SLURM_ARRAY_TASK_MIN={min}, \
                 _MAX={max}, _STEP={step}: the variables do not describe one array"
            );
        }
        let dense = id >= min && (id - min) % step == 0 && (id - min) / step < count;
        anyhow::ensure!(
            dense,
            "Slurm array task {id} (min {min}, step {step}, count {count}) is not one of a contiguous range: submit with --array=0-{} (a `%` limit is fine)",
            count.saturating_sub(1)
        );
        anyhow::ensure!(
            task_count.is_none_or(|n| n == count),
            "--task-count {} differs from SLURM_ARRAY_TASK_COUNT={count}",
            task_count.unwrap_or(0)
        );
        Some((
            Task {
                index: (id - min) / step,
                count,
            },
            format!("Slurm array task {id} of {count}"),
        ))
    } else if let Some(index) = num("JOB_COMPLETION_INDEX")? {
        let count = task_count.context(
            "JOB_COMPLETION_INDEX is set (a Kubernetes Indexed Job): give --task-count with the Job's `completions`",
        )?;
        anyhow::ensure!(
            (1..=MAX_TASKS).contains(&count) && index < count,
            "JOB_COMPLETION_INDEX={index} with --task-count {count}: the index must be below the count"
        );
        Some((
            Task { index, count },
            format!("Kubernetes completion index {index} of {count}"),
        ))
    } else {
        anyhow::ensure!(
            task_count.is_none(),
            "--task-count is for a Kubernetes Indexed Job, and JOB_COMPLETION_INDEX is not set"
        );
        None
    };
    Ok(task.filter(|(t, _)| t.count > 1))
}

/// Whether `name` is one of a batch folder's runs files.
fn is_runs_file(name: &str) -> bool {
    name == "runs.jsonl"
        || (name.starts_with("runs.shard-") && name.ends_with(".jsonl") && name.contains("-of-"))
}

/// Every record in the folder's runs files (`runs.jsonl` and the tasks' shard files, by name),
/// sorted by condition and seed. `own` (this process's file) first has a cut last line set
/// aside; a last line without its newline in another file is a run still being written (or
/// cut) and is left out. The same run in two files must agree bit for bit (its digest).
pub fn read_records(out_dir: &Path, own: Option<&Path>) -> Result<Vec<RunRecord>> {
    if let Some(own) = own.filter(|p| p.exists()) {
        set_aside_partial_line(own)?;
    }
    let mut names: Vec<String> = std::fs::read_dir(out_dir)
        .with_context(|| format!("cannot list `{}`", out_dir.display()))?
        .filter_map(|e| e.ok())
        .filter_map(|e| e.file_name().into_string().ok())
        .filter(|n| is_runs_file(n))
        .collect();
    names.sort();
    let mut by_key: BTreeMap<(String, u64), (RunRecord, String)> = BTreeMap::new();
    for name in names {
        let path = out_dir.join(&name);
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("cannot read `{}`", path.display()))?;
        let complete = text.rfind('\n').map_or("", |i| &text[..i]);
        for (i, line) in complete
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty())
        {
            let r: RunRecord = serde_json::from_str(line).with_context(|| {
                format!(
                    "`{}` line {}: not a run record (delete that line to rerun its run, or use another --out)",
                    path.display(),
                    i + 1
                )
            })?;
            let key = (r.condition.clone(), r.summary.seed);
            if let Some((had, where_)) = by_key.get(&key) {
                anyhow::ensure!(
                    had.summary.digest == r.summary.digest,
                    "run `{}` seed {} is in `{where_}` and `{name}` with different final states (digests {} and {}): the runs were made by different builds; keep one file's line",
                    key.0,
                    key.1,
                    had.summary.digest,
                    r.summary.digest
                );
                continue;
            }
            by_key.insert(key, (r, name.clone()));
        }
    }
    Ok(by_key.into_values().map(|(r, _)| r).collect())
}

/// A batch folder opened for writing: its manifest checked, this process's runs file locked.
pub struct BatchFolder {
    /// The folder.
    pub dir: PathBuf,
    /// This process's runs file.
    pub runs_path: PathBuf,
    _lock: OutLock,
}

impl BatchFolder {
    /// Creates the folder if need be, takes the lock of `task`'s runs file (or the whole
    /// batch's) and checks the manifest.
    pub fn open(dir: &Path, manifest: &Manifest, task: Option<Task>) -> Result<Self> {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot create `{}`", dir.display()))?;
        let (runs, lock) = match task {
            Some(t) => (t.runs_file(), t.lock_file()),
            None => ("runs.jsonl".to_string(), ".lock".to_string()),
        };
        let lock = OutLock::take(dir, &lock)?;
        check_manifest(dir, manifest)?;
        Ok(Self {
            dir: dir.to_path_buf(),
            runs_path: dir.join(runs),
            _lock: lock,
        })
    }

    /// Every record of the folder (see [`read_records`]).
    pub fn records(&self) -> Result<Vec<RunRecord>> {
        read_records(&self.dir, Some(&self.runs_path))
    }

    /// Runs `todo` on `pool`, appending each finished record to this process's runs file as one
    /// line in one write, and returns the new records.
    pub fn run<T: Sync>(
        &self,
        pool: &rayon::ThreadPool,
        todo: &[T],
        quiet: bool,
        run_one: impl Fn(&T) -> Result<RunRecord> + Sync,
    ) -> Result<Vec<RunRecord>> {
        let bar = if quiet {
            ProgressBar::hidden()
        } else {
            ProgressBar::new(todo.len() as u64)
        };
        bar.set_style(
            ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} runs  ETA {eta}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        let path = &self.runs_path;
        let file = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .with_context(|| format!("cannot write `{}`", path.display()))?;
        let file = Mutex::new(file);
        let new_records = Mutex::new(Vec::new());
        pool.install(|| {
            todo.par_iter().try_for_each(|item| -> Result<()> {
                let record = run_one(item)?;
                let line = serde_json::to_string(&record)?;
                {
                    let mut f = file
                        .lock()
                        .map_err(|_| anyhow::anyhow!("results file lock poisoned"))?;
                    // One write of the whole line: a kill leaves a complete record or a
                    // partial last line, which the next resume sets aside.
                    f.write_all(format!("{line}\n").as_bytes())
                        .with_context(|| format!("cannot write `{}`", path.display()))?;
                    f.flush()?;
                }
                new_records
                    .lock()
                    .map_err(|_| anyhow::anyhow!("lock poisoned"))?
                    .push(record);
                bar.inc(1);
                Ok(())
            })
        })?;
        bar.finish_and_clear();
        new_records
            .into_inner()
            .map_err(|_| anyhow::anyhow!("lock poisoned"))
    }
}

/// Records sorted by condition and seed: the order of every report and CSV.
pub fn sorted(mut records: Vec<RunRecord>) -> Vec<RunRecord> {
    records.sort_by(|a, b| {
        (a.condition.as_str(), a.summary.seed).cmp(&(b.condition.as_str(), b.summary.seed))
    });
    records
}

/// The items of `want` (condition, seed) with no record: for `--merge`, an error that counts
/// them and names the first.
pub fn ensure_complete(records: &[RunRecord], want: &[(String, u64)]) -> Result<()> {
    let have: std::collections::BTreeSet<(&str, u64)> = records
        .iter()
        .map(|r| (r.condition.as_str(), r.summary.seed))
        .collect();
    let missing: Vec<&(String, u64)> = want
        .iter()
        .filter(|(c, s)| !have.contains(&(c.as_str(), *s)))
        .collect();
    if let Some((c, s)) = missing.first() {
        anyhow::bail!(
            "--merge: {} of {} runs have no record yet (the first: `{c}` seed {s}): wait for the array's tasks, rerun the ones that failed, or rerun without --merge to run the rest here",
            missing.len(),
            want.len()
        );
    }
    Ok(())
}

/// What a task prints when its share is done.
pub fn task_done_note(task: Task, source: &str, new: usize, runs_path: &Path) -> String {
    format!(
        "{source}: {new} runs written to `{}` (task {} of {}); once every task is done, the same command with --merge writes the report",
        runs_path.display(),
        task.index + 1,
        task.count
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env_of<'a>(pairs: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
        move |k| {
            pairs
                .iter()
                .find(|(n, _)| *n == k)
                .map(|(_, v)| v.to_string())
        }
    }

    #[test]
    fn tasks_come_from_shard_slurm_or_kubernetes_in_that_order() {
        let none = select_task(None, None, env_of(&[])).expect("no task");
        assert!(none.is_none());
        let slurm = [
            ("SLURM_ARRAY_TASK_ID", "12"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
            ("SLURM_ARRAY_TASK_MIN", "10"),
            ("SLURM_ARRAY_TASK_STEP", "1"),
        ];
        let (t, _) = select_task(None, None, env_of(&slurm))
            .expect("slurm")
            .expect("a task");
        assert_eq!(t, Task { index: 2, count: 4 });
        assert!(t.takes(6) && !t.takes(7));
        assert_eq!(t.runs_file(), "runs.shard-3-of-4.jsonl");
        // --shard wins over the environment.
        let (t, _) = select_task(Some("1/2"), None, env_of(&slurm))
            .expect("shard")
            .expect("a task");
        assert_eq!(t, Task { index: 0, count: 2 });
        let k8s = [("JOB_COMPLETION_INDEX", "3")];
        let (t, _) = select_task(None, Some(5), env_of(&k8s))
            .expect("k8s")
            .expect("a task");
        assert_eq!(t, Task { index: 3, count: 5 });
        // A stepped array: ids 0, 2, 4.
        let stepped = [
            ("SLURM_ARRAY_TASK_ID", "4"),
            ("SLURM_ARRAY_TASK_COUNT", "3"),
            ("SLURM_ARRAY_TASK_MIN", "0"),
            ("SLURM_ARRAY_TASK_STEP", "2"),
        ];
        let (t, _) = select_task(None, None, env_of(&stepped))
            .expect("stepped")
            .expect("a task");
        assert_eq!(t, Task { index: 2, count: 3 });
        // An array of one task is the whole batch.
        let single = [
            ("SLURM_ARRAY_TASK_ID", "0"),
            ("SLURM_ARRAY_TASK_COUNT", "1"),
        ];
        assert!(select_task(None, None, env_of(&single))
            .expect("one")
            .is_none());
        for bad in [
            select_task(None, Some(5), env_of(&[("JOB_COMPLETION_INDEX", "5")])),
            select_task(None, None, env_of(&[("SLURM_ARRAY_TASK_ID", "x")])),
            select_task(None, None, env_of(&[("SLURM_ARRAY_TASK_ID", "1")])),
            select_task(Some("0/3"), None, env_of(&[])),
        ] {
            assert!(bad.is_err());
        }
    }

    #[test]
    fn inconsistent_slurm_array_variables_are_refused_by_name() {
        let refused = |vars: &[(&str, &str)], needle: &str| {
            let e = select_task(None, None, env_of(vars)).expect_err("refused");
            assert!(e.to_string().contains(needle), "{e}");
        };
        refused(
            &[
                ("SLURM_ARRAY_TASK_ID", "0"),
                ("SLURM_ARRAY_TASK_COUNT", "2"),
                ("SLURM_ARRAY_TASK_STEP", "0"),
            ],
            "SLURM_ARRAY_TASK_STEP=0",
        );
        refused(
            &[
                ("SLURM_ARRAY_TASK_ID", "1"),
                ("SLURM_ARRAY_TASK_COUNT", "5"),
                ("SLURM_ARRAY_TASK_MIN", "0"),
                ("SLURM_ARRAY_TASK_MAX", "3"),
            ],
            "disagrees with SLURM_ARRAY_TASK_MIN=0, _MAX=3",
        );
        refused(
            &[
                ("SLURM_ARRAY_TASK_ID", "0"),
                ("SLURM_ARRAY_TASK_COUNT", "0"),
            ],
            "SLURM_ARRAY_TASK_COUNT=0",
        );
        // Consistent variables, MAX included, select the task.
        let (task, _) = select_task(
            None,
            None,
            env_of(&[
                ("SLURM_ARRAY_TASK_ID", "14"),
                ("SLURM_ARRAY_TASK_COUNT", "3"),
                ("SLURM_ARRAY_TASK_MIN", "10"),
                ("SLURM_ARRAY_TASK_MAX", "14"),
                ("SLURM_ARRAY_TASK_STEP", "2"),
            ]),
        )
        .expect("valid")
        .expect("a task");
        assert_eq!((task.index, task.count), (2, 3));
    }
}

/// The flags every batch command shares: parallelism, job-array tasks, merging, progress.
#[derive(Debug, Clone, clap::Args)]
pub struct BatchArgs {
    /// Parallel runs (default: all cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Run only task i of n (1-based) of the batch: its items (conditions or grid points ×
    /// seeds, in order) k with k mod n = i − 1, appended to `runs.shard-I-of-N.jsonl`. Inside a
    /// Slurm job array the task comes from `SLURM_ARRAY_TASK_ID`/`SLURM_ARRAY_TASK_COUNT`
    /// without this flag.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Tasks of a Kubernetes Indexed Job (its `completions`): the task index comes from
    /// `JOB_COMPLETION_INDEX`.
    #[arg(long, value_name = "N")]
    pub task_count: Option<u64>,
    /// Run nothing: read every runs file of --out (the array's tasks') and write the report,
    /// CSV and figures, as a one-process run of the same batch would. Fails, counting them,
    /// while runs are missing.
    #[arg(long)]
    pub merge: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Runs a batch's `items` (in their fixed order, each named by its (condition, seed)) into
/// `out_dir`: the whole batch, this process's task of an array, or with `--merge` nothing.
/// Returns every record of the batch for the report, or `None` when this process was one task
/// (it has printed where it wrote).
pub fn run_batch<T: Sync>(
    args: &BatchArgs,
    out_dir: &Path,
    manifest: &Manifest,
    items: &[T],
    key: impl Fn(&T) -> (String, u64),
    run_one: impl Fn(&T) -> Result<RunRecord> + Sync,
) -> Result<Option<Vec<RunRecord>>> {
    let task = if args.merge {
        None
    } else {
        select_task(args.shard.as_deref(), args.task_count, |k| {
            std::env::var(k).ok()
        })?
    };
    let pool = super::thread_pool(args.jobs)?;
    if args.merge {
        anyhow::ensure!(
            out_dir.join("manifest.json").exists(),
            "--merge: `{}` holds no batch (no manifest.json): give the --out of the array's tasks",
            out_dir.display()
        );
        check_manifest(out_dir, manifest)?;
        let records = read_records(out_dir, None)?;
        let want: Vec<(String, u64)> = items.iter().map(&key).collect();
        ensure_complete(&records, &want)?;
        return Ok(Some(sorted(records)));
    }
    let folder = BatchFolder::open(out_dir, manifest, task.as_ref().map(|(t, _)| *t))?;
    let records = folder.records()?;
    let done: std::collections::BTreeSet<(String, u64)> = records
        .iter()
        .map(|r| (r.condition.clone(), r.summary.seed))
        .collect();
    let todo: Vec<&T> = items
        .iter()
        .enumerate()
        .filter(|(k, _)| task.as_ref().is_none_or(|(t, _)| t.takes(*k)))
        .map(|(_, item)| item)
        .filter(|item| !done.contains(&key(item)))
        .collect();
    let new = folder.run(&pool, &todo, args.quiet, |item| run_one(item))?;
    if let Some((t, source)) = &task {
        println!(
            "{}",
            task_done_note(*t, source, new.len(), &folder.runs_path)
        );
        return Ok(None);
    }
    Ok(Some(sorted(records.into_iter().chain(new).collect())))
}
