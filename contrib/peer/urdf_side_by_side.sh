#!/usr/bin/env bash
# Speed of chaoslab's URDF robots against MuJoCo's C loop on the same URDFs, on one core,
# alternating, as ratios within each round.
#
# Usage: contrib/peer/urdf_side_by_side.sh PEER_DIR CHAOSLAB_BIN
#   PEER_DIR      a folder with bench_c.c and urdf/{snake,quadruped,hexapod}.xml: MuJoCo models of
#                 assets/robots/*.urdf with a floor, a free root and one motor per hinge (the
#                 lab's shared peer folder has them, with how they were built)
#   CHAOSLAB_BIN  an executable chaoslab (target/release/chaoslab)
# Environment: PYTHON (a python with the mujoco wheel, for its libmujoco; default python3),
#              ROUNDS (default 5), CPU (core to pin to, default 1), STEPS, REPEATS (40000, 7),
#              ROBOTS (default "snake quadruped hexapod").
#
# Each round, pinned with taskset: MuJoCo's bench_c under sine controls of amplitude 1 and
# period 3.25 s (the quadruped form's cycle), then `chaoslab bench --robot assets/robots/R.urdf`
# (the full step: controller, muscles, physics). Prints every figure and the median of the
# per-round ratios chaoslab / MuJoCo.
set -euo pipefail
if [ $# -ne 2 ] || [ ! -d "$1" ] || [ ! -x "$2" ]; then
  echo "usage: $0 PEER_DIR CHAOSLAB_BIN" >&2
  exit 2
fi
PEER=$(cd "$1" && pwd)
BIN=$(cd "$(dirname "$2")" && pwd)/$(basename "$2")
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
PY=${PYTHON:-python3}
ROUNDS=${ROUNDS:-5}
CPU=${CPU:-1}
STEPS=${STEPS:-40000}
REPEATS=${REPEATS:-7}
ROBOTS=${ROBOTS:-snake quadruped hexapod}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
pin() { taskset -c "$CPU" "$@"; }

MJDIR=$("$PY" -c 'import mujoco, os; print(os.path.dirname(mujoco.__file__))') || {
  echo "PYTHON=$PY has no mujoco (python3 -m venv target/peer-venv && target/peer-venv/bin/pip install mujoco)" >&2
  exit 2
}
MJLIB=$(cd "$MJDIR" && ls libmujoco.so.* | head -n 1)
gcc -O2 "$PEER/bench_c.c" -I"$MJDIR/include" -L"$MJDIR" -l:"$MJLIB" -Wl,-rpath,"$MJDIR" -lm \
  -o "$TMP/bench_c"

echo "# host: $(uname -srm), $(nproc) cores; pinned to core $CPU; $ROUNDS rounds of $REPEATS x $STEPS steps"
LOG=$TMP/log
for r in $(seq 1 "$ROUNDS"); do
  echo "## round $r, load before: $(cut -d' ' -f1-3 /proc/loadavg)"
  for robot in $ROBOTS; do
    (cd "$PEER/urdf" && pin "$TMP/bench_c" "$robot.xml" "$robot" 1 3.25 "$STEPS" "$REPEATS") \
      | grep -v '^#' | sed "s/^/round$r /" | tee -a "$LOG"
    (cd "$ROOT" && pin "$BIN" bench --robot "assets/robots/$robot.urdf" --steps "$STEPS" \
      --repeats "$REPEATS" 2>/dev/null) | sed "s/^/round$r chaoslab_/" | tee -a "$LOG"
  done
done

"$PY" - "$LOG" <<'PYEOF'
import statistics, sys
v = {}
for line in open(sys.argv[1]):
    w = line.split()
    if len(w) >= 4:
        v[(w[0], w[1], w[2])] = float(w[3])
rounds = sorted({k[0] for k in v})
robots = sorted({k[1] for k in v if not k[1].startswith("chaoslab_")})
print("\n## chaoslab full step / MuJoCo C loop, median of per-round ratios [per round]")
for robot in robots:
    rs = [v[(r, "chaoslab_" + robot, "steps_per_s")] / v[(r, robot, "mujoco_c_steps_per_s")]
          for r in rounds
          if (r, "chaoslab_" + robot, "steps_per_s") in v and (r, robot, "mujoco_c_steps_per_s") in v]
    if rs:
        print(f"{robot} {statistics.median(rs):.3f}   [{' '.join(f'{x:.3f}' for x in rs)}]")
PYEOF
