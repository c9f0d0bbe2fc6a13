#!/usr/bin/env bash
# What curved cells cost (docs/performance.md, "Curved cells"): iHOS on the CPU backend (or
# BACKEND=gpu) at 1024² on MFEM's bent shells (tests/data/curved/, |x|² = 2.5, a camera facing the sphere),
# each read as curved cells and, with --allow-non-affine, as their best affine fits (the same
# data with straight cells): phase 1 and phase 2 (min / median of REPS runs), their ratios
# (medians) and the fragments and refinements per hit pixel. Prints a Markdown table, dated,
# with the machine.
#
#   scripts/bench-curved.sh                 # the current release build
#   REPS=5 SIZE=512x512 scripts/bench-curved.sh
#   BACKEND=gpu SIZE=256x256 REPS=1 scripts/bench-curved.sh   # the GPU's curved modules
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=scripts/bench-lib.sh
. scripts/bench-lib.sh
SIZE=${SIZE:-1024x1024}
REPS=${REPS:-3}
BACKEND=${BACKEND:-cpu}
cargo build --release -q -p ihos-cli
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
# "min / median" of the numbers in file $1, in seconds; the median alone with $2 = median.
spread() {
    sort -g "$1" | awk -v only="${2:-}" '{ v[NR] = $1 } END {
        m = v[int((NR + 1) / 2)]
        if (only == "median") print m; else printf "%.3f / %.3f s", v[1], m }'
}
machine_line "$SIZE, backend $BACKEND, $REPS run(s) each"
echo
printf '| mesh | geometry | phase 1 | phase 2 | fragments / hit pixel | refined / hit pixel | phase 1 ÷ affine fits | phase 2 ÷ affine fits |\n'
printf '|---|---|---|---|---|---|---|---|\n'
for shape in hex tet prism; do
    mesh=tests/data/curved/shell-$shape-g3
    for geometry in curved affine; do
        : > "$out/$geometry.p1"; : > "$out/$geometry.p2"
    done
    for _ in $(seq "$REPS"); do
        for geometry in curved affine; do
            flag=()
            [ "$geometry" = affine ] && flag=(--allow-non-affine)
            target/release/ihos render "$mesh.mesh" --gf "$mesh.gf" --iso 2.5 --eye 4.2,3.6,2 \
                --target 1,1,0.5 --size "$SIZE" --backend "$BACKEND" "${flag[@]}" -o "$out/frame.png" \
                > "$out/$geometry.log" 2> "$out/$geometry.err"
            log="$out/$geometry.log"
            seconds "$(grep -o 'phase 1 [^,]*' "$log" | head -1 | cut -d' ' -f3)" >> "$out/$geometry.p1"
            seconds "$(grep -o 'phase 2 [^ ]*' "$log" | head -1 | cut -d' ' -f3)" >> "$out/$geometry.p2"
        done
    done
    cells=$(grep -o '[0-9]* cells,' "$out/curved.log" | head -1 | cut -d' ' -f1)
    for geometry in curved affine; do
        log="$out/$geometry.log"
        hits=$(grep -o '[0-9]* pixels hit' "$log" | head -1 | cut -d' ' -f1)
        frags=$(grep -o '[0-9]* fragments' "$log" | head -1 | cut -d' ' -f1)
        refined=$(grep -o '[0-9]* refined' "$log" | head -1 | cut -d' ' -f1)
        per() { awk -v a="$1" -v b="$hits" 'BEGIN { printf "%.1f", a / b }'; }
        ratio() {
            awk -v a="$(spread "$out/curved.$1" median)" -v b="$(spread "$out/affine.$1" median)" \
                'BEGIN { printf "%.2f×", a / b }'
        }
        if [ "$geometry" = curved ]; then
            name="$shape ($cells cells, order 3)"; label="curved"; r1=$(ratio p1); r2=$(ratio p2)
        else
            name="$shape"; label="best affine fits"; r1="—"; r2="—"
        fi
        printf '| %s | %s | %s | %s | %s | %s | %s | %s |\n' "$name" "$label" \
            "$(spread "$out/$geometry.p1")" "$(spread "$out/$geometry.p2")" "$(per "$frags")" \
            "$(per "$refined")" "$r1" "$r2"
    done
done
