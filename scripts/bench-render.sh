#!/usr/bin/env bash
# The rendering benchmark: `ihos render` on the CPU backend at 1024² for the built-ins tangle,
# dg-flow and large and the PyFR file, per phase, with the quads drawn, the fragments and
# refinements per hit pixel, and the accuracy against the exact renderer
# (whose time is the last column). With OLD=path/to/an/older/ihos, the older binary runs each
# scene too, on the line above: old and new side by side in one run.
#
#   scripts/bench-render.sh                     # the current release build
#   OLD=/tmp/ihos-old scripts/bench-render.sh   # against an older build
#   SIZE=512x512 REPS=3 scripts/bench-render.sh # another size; the median of 3 runs
set -euo pipefail
cd "$(dirname "$0")/.."
NEW=${NEW:-target/release/ihos}
SIZE=${SIZE:-1024x1024}
REPS=${REPS:-1}
if [ "$NEW" = target/release/ihos ]; then
    cargo build --release -q -p ihos-cli
fi
scenes=(
    "tangle|--builtin tangle --iso 0"
    "dg-flow|--builtin dg-flow"
    "large, paper-large|--builtin large --preset paper-large"
    "PyFR p4, s_q 1.5|tests/data/pyfr-tgv-hex-p4.vtu --iso 1.02"
    "PyFR p4, s_q 0.75|tests/data/pyfr-tgv-hex-p4.vtu --iso 1.02 --sq 0.75"
)
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
# The seconds of a duration as ihos prints it (1.2s, 340.5ms, 12µs).
seconds() {
    awk -v d="$1" 'BEGIN {
        if (d ~ /ms$/) { sub(/ms$/, "", d); print d / 1000 }
        else if (d ~ /µs$/) { sub(/µs$/, "", d); print d / 1e6 }
        else if (d ~ /ns$/) { sub(/ns$/, "", d); print d / 1e9 }
        else { sub(/s$/, "", d); print d + 0 } }'
}
# The median of the numbers on stdin.
median() { sort -g | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'; }
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $SIZE"
printf '| scene | build | phase 1 | phase 2 | quads | fragments / hit pixel | refined / hit pixel | holes | false hits | exact renderer |\n'
printf '|---|---|---|---|---|---|---|---|---|---|\n'
for scene in "${scenes[@]}"; do
    name=${scene%%|*}
    read -r -a args <<< "${scene#*|}"
    for build in ${OLD:+old} new; do
        bin=$NEW
        [ "$build" = old ] && bin=$OLD
        : > "$out/p1"; : > "$out/p2"; : > "$out/ex"
        for _ in $(seq "$REPS"); do
            "$bin" render "${args[@]}" --size "$SIZE" --backend cpu --reference \
                -o "$out/frame.png" > "$out/log" 2> "$out/err"
            seconds "$(grep -o 'phase 1 [^,]*' "$out/log" | head -1 | cut -d' ' -f3)" >> "$out/p1"
            seconds "$(grep -o 'phase 2 [^ ]*' "$out/log" | head -1 | cut -d' ' -f3)" >> "$out/p2"
            seconds "$(grep -o 'exact reference ([^)]*' "$out/log" | cut -d'(' -f2)" >> "$out/ex"
        done
        hits=$(grep -o '[0-9]* pixels hit' "$out/log" | head -1 | cut -d' ' -f1)
        frags=$(grep -o '[0-9]* fragments' "$out/log" | head -1 | cut -d' ' -f1)
        # Quads drawn (older builds did not print them: every sample was drawn).
        quads=$(grep -o '[0-9]* quads' "$out/log" | head -1 | cut -d' ' -f1 || true)
        [ -n "$quads" ] || quads=$(grep -o '[0-9]* samples' "$out/log" | head -1 | cut -d' ' -f1)
        refined=$(grep -o '[0-9]* refined' "$out/log" | head -1 | cut -d' ' -f1 || true)
        holes=$(grep -o 'holes [0-9.]*%' "$out/log" | cut -d' ' -f2)
        false_hits=$(grep -o 'false hits [0-9.]*%' "$out/log" | cut -d' ' -f3)
        per() { [ -n "$1" ] && awk -v a="$1" -v b="$hits" 'BEGIN { printf "%.1f", a / b }' || echo "—"; }
        printf '| %s | %s | %.3f s | %.3f s | %s | %s | %s | %s | %s | %.3f s |\n' "$name" "$build" \
            "$(median < "$out/p1")" "$(median < "$out/p2")" "$quads" "$(per "$frags")" "$(per "$refined")" \
            "$holes" "$false_hits" "$(median < "$out/ex")"
    done
done
