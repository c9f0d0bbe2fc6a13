#!/usr/bin/env bash
# GPU backend against the CPU backend, side by side in one run: phase 1 and phase 2 at 1024²
# on tangle, dg-flow, large and the PyFR file (at s_q 1.5 and 0.75), the quads each backend
# drew, its fragments and refinements per pixel hit (the GPU's counted as the CPU counts them,
# with the mending's, in runs of their own: counting slows the GPU's phase 2) and each
# backend's accuracy against the exact renderer (`ihos_core::metrics`) — the GPU both ways it
# chooses the fragments it refines (`--gpu-visibility`): every fragment the depth test passes,
# and the CPU's walk. Prints a
# Markdown table, dated, with the machine and the adapter (docs/performance.md, "The GPU
# backend").
#
# Usage: scripts/bench-gpu.sh [SIZE]            (default 1024x1024)
#   IHOS_BIN=path/to/ihos scripts/bench-gpu.sh   uses a prebuilt binary (a machine without
#                                               network or Rust: copy target/release/ihos)
# Each GPU command runs twice: drivers that compile shaders on first use (Mesa's lavapipe)
# cache them on disk, so the table shows the second run's times and, in its last column, the
# first run's pipeline creation; a third run, with --reference --count-work, gives the work
# counts and the accuracy. The walk's time is that of its second run (after its counted one).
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
# $1 (metric or per_hit) of $2 in the CPU's run / the GPU's refining every fragment / its walk.
three() { echo "$($1 cpu "$2") / $($1 gpuref "$2") / $($1 walkref "$2")"; }
adapter=""
rows=()
for scene in "${scenes[@]}"; do
  name=${scene%%|*}
  read -r -a args <<< "${scene#*|}"
  run cpu "${args[@]}" --backend cpu --reference
  run gpu1 "${args[@]}" --backend gpu --gpu-visibility every
  run gpu "${args[@]}" --backend gpu --gpu-visibility every
  # The accuracy and the fragments refined, which the GPU counts only when asked (slower).
  run gpuref "${args[@]}" --backend gpu --gpu-visibility every --reference --count-work
  run walkref "${args[@]}" --backend gpu --gpu-visibility walk --reference --count-work
  run walk "${args[@]}" --backend gpu --gpu-visibility walk
  adapter=$(field gpu 'backend gpu: .*(' | sed -e 's/^backend gpu: //' -e 's/ ([0-9]* pipelines.*//' -e 's/ ($//')
  pipelines=$(field gpu1 'pipelines created in [^;)]*' | awk '{ print $NF }')
  rows+=("$(awk -v n="$name" -v c1="$(p1 cpu)" -v g1="$(p1 gpu)" -v c2="$(p2 cpu)" -v g2="$(p2 gpu)" -v w2="$(p2 walk)" \
    -v qc="$(field cpu '[0-9]* quads' | cut -d' ' -f1)" -v qg="$(field gpu '[0-9]* quads' | cut -d' ' -f1)" \
    -v h="$(three metric holes)" -v f="$(three metric 'false hits')" \
    -v fr="$(three per_hit fragments)" -v r="$(three per_hit refined)" \
    -v w="$(three metric 'wrong sheet')" -v pc="$pipelines" 'BEGIN {
      printf "| %s | %.3f s | %.3f s | %.1f× | %.3f s | %.3f s | %.3f s | %d | %d | %s | %s | %s | %s | %s | %s |\n",
        n, c1, g1, g1 / c1, c2, g2, w2, qc, qg, fr, r, h, f, w, pc }')")
done
machine_line "$size, GPU: $adapter"
echo
printf '| scene | phase 1 CPU | phase 1 GPU | GPU ÷ CPU | phase 2 CPU | phase 2 GPU every | phase 2 GPU walk | quads CPU | quads GPU | fragments per pixel hit CPU / every / walk | refined per pixel hit CPU / every / walk | holes CPU / every / walk | false hits CPU / every / walk | wrong sheet CPU / every / walk | first GPU run: pipelines |\n'
printf '|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n'
printf '%s\n' "${rows[@]}"
