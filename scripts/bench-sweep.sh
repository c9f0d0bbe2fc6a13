#!/usr/bin/env bash
# What accuracy costs (docs/accuracy.md, "The sweep"): `ihos sweep` on PyFR's p4 file at
# iso 1.02 and on `dg-flow` at its default isovalue, CPU backend, 512²; prints each dataset's
# table (sweep.md's, as the sweep writes it) under one dated line naming the machine, and
# copies the Pareto plots to docs/sweep-pyfr.png and docs/sweep-dg-flow.png.
#
#   scripts/bench-sweep.sh                    # the current release build
#   SIZE=256x256 scripts/bench-sweep.sh       # smaller, faster, not the docs' figures
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=scripts/bench-lib.sh
. scripts/bench-lib.sh
SIZE=${SIZE:-512x512}
cargo build --release -q -p ihos-cli
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
machine_line "$SIZE, CPU backend, the median of 3 runs after a warm-up per row"
for which in pyfr dg-flow; do
    case $which in
        pyfr) data=(tests/data/pyfr-tgv-hex-p4.vtu --iso 1.02) ;;
        dg-flow) data=(--builtin dg-flow) ;;
    esac
    target/release/ihos sweep "${data[@]}" --size "$SIZE" --backend cpu --out "$out/$which" \
        > "$out/$which.log" 2>&1 || { cat "$out/$which.log" >&2; exit 1; }
    echo
    # The table of sweep.md, with its title as a heading.
    sed -n '1s/^# /### /p' "$out/$which/sweep.md"
    echo
    grep '^|' "$out/$which/sweep.md"
    cp "$out/$which/pareto.png" "docs/sweep-$which.png"
done
