#!/usr/bin/env bash
# The lab in a real headless browser (Debian `chromium`, driven over the DevTools protocol by
# web/browse.mjs), once with WebGL2 (SwiftShader) and once with WebGPU (SwiftShader Vulkan): loads
# the page from web/dist, lets the simulation run 12 s, checks the status line shows steps
# advancing on the expected backend, that no error reached the console or the error box, and that
# a screenshot shows the swimmer; that a bad link explains itself; then that the page's headless
# digest equals the native one for the same scenario, seed and cycles. Needs web/build.sh first and the native
# release binary (cargo build --release). Usage: web/test.sh [out-dir]
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-target/web-test}
mkdir -p "$out"
target_dir=${CARGO_TARGET_DIR:-target}
native="$target_dir/release/chaoslab"
[[ -f web/dist/chaoslab-web_bg.wasm ]] || { echo "web/dist is missing: run web/build.sh" >&2; exit 1; }
[[ -x "$native" ]] || { echo "$native is missing: run cargo build --release" >&2; exit 1; }
command -v chromium >/dev/null || { echo "chromium is missing: apt-get install -y chromium" >&2; exit 1; }
node --experimental-websocket -e 'if (typeof WebSocket !== "function") process.exit(1)' 2>/dev/null ||
  { echo "Node.js ≥ 20.10 is needed to drive chromium (web/browse.mjs)" >&2; exit 1; }

port=$((20000 + RANDOM % 20000))
python3 -m http.server -b 127.0.0.1 -d web/dist "$port" >"$out/server.log" 2>&1 &
server=$!
trap 'kill $server 2>/dev/null || true' EXIT
python3 - "$port" <<'PY'
import sys, time, urllib.request
for _ in range(100):
    try:
        urllib.request.urlopen(f"http://127.0.0.1:{sys.argv[1]}/index.html", timeout=1)
        break
    except OSError:
        time.sleep(0.1)
PY

base=(--headless --no-sandbox --disable-quic --no-first-run --disable-background-networking
      --disable-component-update --disable-sync --window-size=1280,800)
webgl=(--disable-gpu --enable-unsafe-swiftshader)
webgpu=(--enable-unsafe-webgpu --enable-unsafe-swiftshader --use-angle=swiftshader
        --enable-features=Vulkan --use-vulkan=swiftshader)

browse() { # browse <url> <seconds> <shot.png|-> <backend flags...>: JSON on stdout
  local url=$1 seconds=$2 shot=$3 rc=0
  shift 3
  node --experimental-websocket web/browse.mjs "$url" "$seconds" "$shot" -- "${base[@]}" "$@" \
    2>>"$out/chromium.log" || rc=$?
  # Exit 3: chromium died before any page loaded (seen once in CI at start-up); one retry,
  # said on stderr. A page that fails is never retried.
  if [[ $rc == 3 ]]; then
    echo "note: chromium exited before it could be driven; retrying once ($url)" >&2
    rc=0
    node --experimental-websocket web/browse.mjs "$url" "$seconds" "$shot" -- "${base[@]}" "$@" \
      2>>"$out/chromium.log" || rc=$?
  fi
  return $rc
}

fail=0
for mode in webgl2 webgpu; do
  if [[ $mode == webgl2 ]]; then flags=("${webgl[@]}"); want=WebGL2; else flags=("${webgpu[@]}"); want=WebGPU; fi
  url="http://127.0.0.1:$port/?scenario=swimmer&seed=1&speed=10"
  browse "$url" 12 "$out/$mode.png" "${flags[@]}" >"$out/$mode.json" || true
  if ! python3 web/check_page.py "$out/$mode.json" "$out/$mode.png" "$want"; then
    echo "FAIL: $mode (see $out/$mode.json, $out/$mode.png, $out/chromium.log)" >&2
    fail=1
  fi
done

# A bad link shows a readable message in the error box, not a blank page.
browse "http://127.0.0.1:$port/?scenario=dolphin" 3 - "${webgl[@]}" >"$out/bad-link.json" || true
if ! grep -q 'unknown scenario `dolphin`' "$out/bad-link.json"; then
  echo "FAIL: a bad link does not explain itself (see $out/bad-link.json)" >&2
  fail=1
fi

# A speed that is no number says so, and the status line stops saying "starting".
browse "http://127.0.0.1:$port/?scenario=swimmer&speed=banana" 3 - "${webgl[@]}" >"$out/bad-speed.json" || true
if ! grep -q 'is not a number' "$out/bad-speed.json" || ! grep -q '"status": "stopped' "$out/bad-speed.json"; then
  echo "FAIL: ?speed=banana does not say it is no number, or the status still starts (see $out/bad-speed.json)" >&2
  fail=1
fi

# A robot file chosen in the page's file input opens in the lab (the status line names it).
FILE_INPUT="$PWD/assets/robots/quadruped.toml" browse "http://127.0.0.1:$port/?scenario=swimmer&speed=10" 10 - \
  "${webgl[@]}" >"$out/file-input.json" || true
if ! grep -q 'quadruped-file seed' "$out/file-input.json" || grep -q '"error": "' "$out/file-input.json"; then
  echo "FAIL: the page's file input did not open the robot file (see $out/file-input.json)" >&2
  fail=1
fi

# A URDF dropped on the canvas opens too (egui's drop, read asynchronously into the same path).
DROP_FILE="$PWD/assets/robots/snake.urdf" browse "http://127.0.0.1:$port/?scenario=swimmer&speed=10" 10 - \
  "${webgl[@]}" >"$out/drop.json" || true
if ! grep -q 'snake seed' "$out/drop.json" || grep -q '"error": "' "$out/drop.json"; then
  echo "FAIL: a URDF dropped on the canvas did not open (see $out/drop.json)" >&2
  fail=1
fi

# The same numbers as native: the digest of a headless run, in the page and on this machine.
for spec in "swimmer 7 20" "quadruped 2 10" "quadruped-file 3 5"; do
  read -r scenario seed cycles <<<"$spec"
  browse "http://127.0.0.1:$port/?scenario=$scenario&seed=$seed&digest_cycles=$cycles" 10 - \
    "${webgl[@]}" >"$out/digest-$scenario.json" || true
  "$native" run "$scenario" --seed "$seed" --cycles "$cycles" --out "$out/native-$scenario" >/dev/null 2>&1
  if ! python3 web/check_digest.py "$out/digest-$scenario.json" "$out/native-$scenario/summary.json"; then
    echo "FAIL: wasm digest differs from native for $scenario seed $seed, $cycles cycles" >&2
    fail=1
  fi
done
[[ $fail == 0 ]] && echo "web tests passed"
exit $fail
