#!/usr/bin/env bash
# GPU backend against the CPU backend, side by side in one run: phase 1 and phase 2 times at
# 1024² on tangle, dg-flow, large and the shared PyFR file (docs/performance.md, the GPU benchmark).
#
# Usage: scripts/bench-gpu.sh [SIZE]            (default 1024x1024)
#   IHOS_BIN=path/to/ihos scripts/bench-gpu.sh   uses a prebuilt binary (a machine without
#                                               network or Rust: copy target/release/ihos)
# Each GPU command runs twice: drivers that compile shaders on first use (Mesa's lavapipe)
# cache them on disk, so the second run shows the steady state; both lines are printed.
set -euo pipefail
cd "$(dirname "$0")/.."
size=${1:-1024x1024}
if [[ -z "${IHOS_BIN:-}" ]]; then
  cargo build --release -q -p ihos-cli
  IHOS_BIN=target/release/ihos
fi
out=$(mktemp -d)
echo "== machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
command -v nvidia-smi >/dev/null && nvidia-smi --query-gpu=name,driver_version --format=csv,noheader
run() { echo "-- ihos render $*"; "$IHOS_BIN" render "$@" --size "$size" -o "$out/frame.png"; }
for scene in "--builtin tangle --iso 0" "--builtin dg-flow" "--builtin large --preset paper-large" \
             "tests/data/pyfr-tgv-hex-p4.vtu --iso 1.02"; do
  # shellcheck disable=SC2086
  run $scene --backend cpu
  # shellcheck disable=SC2086
  run $scene --backend gpu
  # shellcheck disable=SC2086
  run $scene --backend gpu
done
rm -rf "$out"
