#!/usr/bin/env bash
# GPU backend against the CPU backend, side by side in one run: phase 1 and phase 2 at 1024²
# on tangle, dg-flow, large and the PyFR file, the quads each backend drew, its fragments and
# refinements per pixel hit (the GPU's fragments: its fragment shader's invocations, where the
# device counts them; its refinements: those of the fragments its ray–quad and trimming tests
# pass, and the mending's, counted in a run of their own: counting slows the GPU's phase 2)
# and each backend's accuracy against the exact renderer (`ihos_core::metrics`). Prints a Markdown table, dated,
# with the machine and the adapter (docs/performance.md, "The GPU backend").
#
# Usage: scripts/bench-gpu.sh [SIZE]            (default 1024x1024)
#   IHOS_BIN=path/to/ihos scripts/bench-gpu.sh   uses a prebuilt binary (a machine without
#                                               network or Rust: copy target/release/ihos)
# Each GPU command runs twice: drivers that compile shaders on first use (Mesa's lavapipe)
# cache them on disk, so the table shows the second run's times and, in its last column, the
# first run's pipeline creation; a third run, with --reference --count-work, gives the work
# counts and the accuracy.
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=scripts/bench-lib.sh
. scripts/bench-lib.sh
size=${1:-1024x1024}
release_ihos
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
scenes=("${GPU_BENCH_SCENES[@]}")
# ihos render "$@" at the size; its summary in $out/$1.log.
run() {
  local name=$1; shift
  "$IHOS_BIN" render "$@" --size "$size" -o "$out/frame.png" > "$out/$name.log" 2> "$out/$name.err" ||
    { cat "$out/$name.err" >&2; exit 1; }
}
field() { grep -o "$2" "$out/$1.log" | head -1; }
p1() { seconds "$(field "$1" 'phase 1 [^,]*' | cut -d' ' -f3)"; }
p2() { seconds "$(field "$1" 'phase 2 [^ ]*' | cut -d' ' -f3)"; }
metric() { field "$1" "$2 [0-9.]*%" | awk '{ print $NF }'; }
# $2 (fragments, refined) per pixel hit, or "—" where the summary has none.
per_hit() {
  local r hits
  r=$(field "$1" "[0-9]* $2" | cut -d' ' -f1)
  hits=$(field "$1" '[0-9]* pixels hit' | cut -d' ' -f1)
  if [[ -n "$r" ]]; then awk -v r="$r" -v h="$hits" 'BEGIN { printf "%.1f", r / h }'; else echo "—"; fi
}
adapter=""
rows=()
for scene in "${scenes[@]}"; do
  name=${scene%%|*}
  read -r -a args <<< "${scene#*|}"
  run cpu "${args[@]}" --backend cpu --reference
  run gpu1 "${args[@]}" --backend gpu
  run gpu "${args[@]}" --backend gpu
  # The accuracy and the fragments refined, which the GPU counts only when asked (slower).
  run gpuref "${args[@]}" --backend gpu --reference --count-work
  adapter=$(field gpu 'backend gpu: .*(' | sed -e 's/^backend gpu: //' -e 's/ ([0-9]* pipelines.*//' -e 's/ ($//')
  pipelines=$(field gpu1 'pipelines created in [^)]*' | awk '{ print $NF }')
  rows+=("$(awk -v n="$name" -v c1="$(p1 cpu)" -v g1="$(p1 gpu)" -v c2="$(p2 cpu)" -v g2="$(p2 gpu)" \
    -v qc="$(field cpu '[0-9]* quads' | cut -d' ' -f1)" -v qg="$(field gpu '[0-9]* quads' | cut -d' ' -f1)" \
    -v h="$(metric cpu holes) / $(metric gpuref holes)" \
    -v f="$(metric cpu 'false hits') / $(metric gpuref 'false hits')" \
    -v fr="$(per_hit cpu fragments) / $(per_hit gpuref fragments)" -v r="$(per_hit cpu refined) / $(per_hit gpuref refined)" \
    -v w="$(metric cpu 'wrong sheet') / $(metric gpuref 'wrong sheet')" -v pc="$pipelines" 'BEGIN {
      printf "| %s | %.3f s | %.3f s | %.1f× | %.3f s | %.3f s | %.1f× | %d | %d | %s | %s | %s | %s | %s | %s |\n",
        n, c1, g1, g1 / c1, c2, g2, g2 / c2, qc, qg, fr, r, h, f, w, pc }')")
done
machine_line "$size, GPU: $adapter"
echo
printf '| scene | phase 1 CPU | phase 1 GPU | GPU ÷ CPU | phase 2 CPU | phase 2 GPU | GPU ÷ CPU | quads CPU | quads GPU | fragments per pixel hit CPU / GPU | refined per pixel hit CPU / GPU | holes CPU / GPU | false hits CPU / GPU | wrong sheet CPU / GPU | first GPU run: pipelines |\n'
printf '|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n'
printf '%s\n' "${rows[@]}"
