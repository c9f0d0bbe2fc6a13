#!/usr/bin/env bash
# The rendering benchmark: `ihos render` on the CPU backend at 1024² for the built-ins tangle,
# dg-flow and large and the PyFR file, per phase (min / median of REPS runs), with the quads
# drawn, the fragments and refinements per hit pixel, and the accuracy against the exact
# renderer (holes, false hits, wrong sheet: `ihos_core::metrics`; the exact renderer's time is
# the last column). Prints a Markdown table, dated, with the machine. With
# OLD=path/to/an/older/ihos the older binary runs each scene too, interleaved with the new one
# run by run, on the line above; the new line's "frames" column is `ihos frame-diff` of the two
# pictures ("same" or how many pixels differ).
#
#   scripts/bench-render.sh                     # the current release build
#   OLD=/tmp/ihos-old scripts/bench-render.sh   # against an older build
#   SIZE=512x512 REPS=5 scripts/bench-render.sh # another size; min and median of 5 runs
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=scripts/bench-lib.sh
. scripts/bench-lib.sh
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
# "min / median" of the numbers in file $1, in seconds.
spread() {
    sort -g "$1" | awk '{ v[NR] = $1 } END { printf "%.3f / %.3f s", v[1], v[int((NR + 1) / 2)] }'
}
builds="${OLD:+old} new"
machine_line "$SIZE, $REPS run(s) each"
echo
printf '| scene | build | phase 1 | phase 2 | quads | fragments / hit pixel | refined / hit pixel | holes | false hits | wrong sheet | PSNR | exact renderer | frames |\n'
printf '|---|---|---|---|---|---|---|---|---|---|---|---|---|\n'
for scene in "${scenes[@]}"; do
    name=${scene%%|*}
    read -r -a args <<< "${scene#*|}"
    for build in $builds; do : > "$out/$build.p1"; : > "$out/$build.p2"; : > "$out/$build.ex"; done
    # Run by run, old and new in turn: drifts of the machine fall on both alike.
    for _ in $(seq "$REPS"); do
        for build in $builds; do
            bin=$NEW
            [ "$build" = old ] && bin=$OLD
            "$bin" render "${args[@]}" --size "$SIZE" --backend cpu --reference \
                -o "$out/$build.png" > "$out/$build.log" 2> "$out/$build.err"
            log="$out/$build.log"
            seconds "$(grep -o 'phase 1 [^,]*' "$log" | head -1 | cut -d' ' -f3)" >> "$out/$build.p1"
            seconds "$(grep -o 'phase 2 [^ ]*' "$log" | head -1 | cut -d' ' -f3)" >> "$out/$build.p2"
            seconds "$(grep -o 'exact reference ([^)]*' "$log" | cut -d'(' -f2)" >> "$out/$build.ex"
        done
    done
    for build in $builds; do
        log="$out/$build.log"
        hits=$(grep -o '[0-9]* pixels hit' "$log" | head -1 | cut -d' ' -f1)
        frags=$(grep -o '[0-9]* fragments' "$log" | head -1 | cut -d' ' -f1)
        # Quads drawn (older builds did not print them: every sample was drawn).
        quads=$(grep -o '[0-9]* quads' "$log" | head -1 | cut -d' ' -f1 || true)
        [ -n "$quads" ] || quads=$(grep -o '[0-9]* samples' "$log" | head -1 | cut -d' ' -f1)
        refined=$(grep -o '[0-9]* refined' "$log" | head -1 | cut -d' ' -f1 || true)
        holes=$(grep -o 'holes [0-9.]*%' "$log" | cut -d' ' -f2)
        false_hits=$(grep -o 'false hits [0-9.]*%' "$log" | cut -d' ' -f3)
        # Older builds did not measure it.
        wrong=$(grep -o 'wrong sheet [0-9.]*%' "$log" | cut -d' ' -f3 || true)
        psnr=$(grep -o 'PSNR [0-9.inf]* dB' "$log" | cut -d' ' -f2-)
        per() { [ -n "$1" ] && awk -v a="$1" -v b="$hits" 'BEGIN { printf "%.1f", a / b }' || echo "—"; }
        frames="—"
        if [ -n "${OLD:-}" ] && [ "$build" = new ]; then
            if diff=$("$NEW" frame-diff "$out/old.png" "$out/new.png" 2>&1); then
                frames=same
            else
                frames=$(echo "$diff" | grep -o '[0-9]* of [0-9]* pixels differ' || echo "differ")
            fi
        fi
        printf '| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n' "$name" "$build" \
            "$(spread "$out/$build.p1")" "$(spread "$out/$build.p2")" "$quads" "$(per "$frags")" \
            "$(per "$refined")" "$holes" "$false_hits" "${wrong:-—}" "$psnr" \
            "$(spread "$out/$build.ex")" "$frames"
    done
done
