#!/usr/bin/env bash
# The GPU's interactive costs on the benchmark scenes, in one short run on a machine with a
# GPU (docs/performance.md, "The GPU on a device"): a release build, then `ihos bench` on
# tangle, dg-flow, large (paper-large) and the PyFR file (at s_q 1.5 and 0.75) at 1024² and
# 2048² in both depth modes, each way phase 2 chooses the fragments it refines (every one the
# depth test passes, and the CPU's walk) — phase 1, phase 2, an isovalue change and an orbit step, each the
# median of REPS after a warm-up, wall-clock with the device waited on (every frame is read
# back) — and the work per pixel hit. Prints a Markdown table, dated, with the machine and the adapter.
#
# Usage: scripts/bench-device.sh [SIZES]        (default 1024x1024,2048x2048)
#   IHOS_BIN=path/to/ihos   a prebuilt binary (a machine without network or Rust)
#   REPS=N                  timed repetitions (default 3)
#   BACKEND=gpu|cpu|auto    where iHOS runs (default gpu: an error without an adapter)
#   VISIBILITY=every,walk   on the GPU, how phase 2 chooses the fragments it refines, a row
#                           each (`ihos bench --visibility`; default both)
# CI runs it on lavapipe at 32x32 (crates/ihos-cli/tests/it/cli.rs) so that it cannot rot.
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=scripts/bench-lib.sh
. scripts/bench-lib.sh
sizes=${1:-1024x1024,2048x2048}
release_ihos
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
scenes=("${GPU_BENCH_SCENES[@]}")
for k in "${!scenes[@]}"; do
  scene=${scenes[$k]}
  read -r -a args <<< "${scene#*|}"
  "$IHOS_BIN" bench "${args[@]}" --name "${scene%%|*}" --sizes "$sizes" \
    --reps "${REPS:-3}" --backend "${BACKEND:-gpu}" --visibility "${VISIBILITY:-every,walk}" \
    > "$out/$k.md" 2> "$out/$k.err" ||
    { cat "$out/$k.err" >&2; exit 1; }
done
device=$(grep -m1 '^backend: ' "$out/0.err" | sed 's/^backend: //')
machine_line "$sizes, $device"
echo
# The header and separator once, then every scene's rows.
head -n 2 "$out/0.md"
for k in "${!scenes[@]}"; do
  tail -n +3 "$out/$k.md"
done
