#!/usr/bin/env bash
# The job-array test on a real Slurm (called by .ci/run after the release build): installs
# Debian's slurmctld, slurmd and munge, starts a one-node cluster on this machine
# (contrib/slurm/one-node-cluster.sh), submits a 4-task array of a small sweep with
# contrib/slurm/sweep.sbatch, waits (bounded), merges, and checks that the merged report, CSV,
# heat maps and records (final-state digests included) equal a one-process run's. Stops the
# daemons at the end, passed or not.
#   .ci/slurm-test.sh [path/to/chaoslab]   (default target/release/chaoslab)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=$(realpath "${1:-target/release/chaoslab}")
started=$SECONDS

packages=(slurmctld slurmd slurm-client munge)
if ! dpkg -s "${packages[@]}" >/dev/null 2>&1; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq "${packages[@]}" >/dev/null
fi

work=$(mktemp -d /tmp/chaoslab-slurm-test.XXXXXX)
export SLURM_LAB_DIR=$work/cluster
contrib/slurm/one-node-cluster.sh stop
trap 'contrib/slurm/one-node-cluster.sh stop; rm -rf "$work"' EXIT
contrib/slurm/one-node-cluster.sh start
echo "slurm-test: cluster up after $((SECONDS - started)) s"

args=(sweep swimmer --grid controller.mu_c=0.2:0.35:2 --grid controller.tau_e_cycles=2,5
      --seeds 3 --cycles 20)
# 4 points × 3 seeds = 12 runs over 4 tasks.
CHAOSLAB=$bin timeout 300 sbatch --wait --array=0-3 --chdir="$work" --output="$work/task-%a.out" \
  contrib/slurm/sweep.sbatch "${args[@]}" --out "$work/array"
cat "$work"/task-*.out
shards=("$work"/array/runs.shard-*-of-4.jsonl)
[ "${#shards[@]}" -eq 4 ] || { echo "slurm-test: expected 4 shard files, found ${#shards[@]}" >&2; exit 1; }
"$bin" "${args[@]}" --out "$work/array" --merge --quiet > /dev/null
"$bin" "${args[@]}" --out "$work/one" --quiet --jobs 2 > /dev/null
for f in report.md runs.csv heat_settled.png heat_settle_cycle.png heat_speed.png; do
  cmp "$work/array/$f" "$work/one/$f"
done
diff <(sort "${shards[@]}") <(sort "$work/one/runs.jsonl")
[ "$(wc -l < "$work/one/runs.jsonl")" -eq 12 ]
echo "slurm-test: passed: 4-task array merged equals the one-process run (12 runs, digests equal) in $((SECONDS - started)) s"
