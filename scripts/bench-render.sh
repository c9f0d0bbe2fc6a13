#!/usr/bin/env bash
# Phase 1 / phase 2 / exact-renderer timings and accuracy at 1024², side by side in one run:
# the README's rendering benchmark. Usage: scripts/bench-render.sh [SIZE]   (default 1024x1024)
set -euo pipefail
cd "$(dirname "$0")/.."
size=${1:-1024x1024}
cargo build --release -q -p ihos-cli
ihos=target/release/ihos
out=$(mktemp -d)
echo "== machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
run() { echo "-- ihos render $*"; "$ihos" render "$@" --size "$size" -o "$out/frame.png"; }
for scene in "--builtin tangle --iso 0" "--builtin dg-flow" "tests/data/pyfr-tgv-hex-p4.vtu --iso 1.02"; do
  for sq in 0.75 1.0 1.5; do
    # shellcheck disable=SC2086
    run $scene --sq "$sq" --reference
  done
done
# Phase 1 on the large dataset at a mid-range isovalue (the paper: under 2 s on its GPU).
run --builtin large --preset paper-large
rm -rf "$out"
