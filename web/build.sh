#!/usr/bin/env bash
# Builds the lab for the browser into web/dist: index.html, the wasm module and its JS glue, all a
# static server needs (the scenarios are compiled in). Installs what is missing: the wasm target
# and the wasm-bindgen CLI of the version Cargo.lock pins. Usage: web/build.sh [--debug]
set -euo pipefail
cd "$(dirname "$0")/.."
profile=release
[[ "${1:-}" == "--debug" ]] && profile=debug
want=$(grep -A1 '^name = "wasm-bindgen"$' Cargo.lock | sed -n 's/^version = "\(.*\)"/\1/p')
if ! rustup target list --installed | grep -qx wasm32-unknown-unknown; then
  rustup target add wasm32-unknown-unknown
fi
if [[ "$(wasm-bindgen --version 2>/dev/null | awk '{print $2}')" != "$want" ]]; then
  # Without --locked: a locked install fails on a yanked dependency of the CLI.
  cargo install wasm-bindgen-cli --version "$want"
fi
flags=()
[[ $profile == release ]] && flags+=(--release)
cargo build "${flags[@]}" --locked --target wasm32-unknown-unknown --bin chaoslab-web
target_dir=${CARGO_TARGET_DIR:-target}
rm -rf web/dist
mkdir -p web/dist
wasm-bindgen --target web --no-typescript --out-dir web/dist \
  "$target_dir/wasm32-unknown-unknown/$profile/chaoslab-web.wasm"
cp web/index.html web/dist/
bytes=$(stat -c %s web/dist/chaoslab-web_bg.wasm)
gz=$(gzip -9 -c web/dist/chaoslab-web_bg.wasm | wc -c)
echo "web/dist ready: wasm $((bytes / 1024)) KiB, $((gz / 1024)) KiB gzipped."
echo "Serve it: python3 -m http.server -d web/dist 8080, then open http://127.0.0.1:8080/"
