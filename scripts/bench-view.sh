#!/usr/bin/env bash
# The viewer's interactive numbers: examples/view/tour.txt (isovalue changes, orbits, a zoom,
# then the idle refinement) in a window under Xvfb, at 1024x768, on dg-flow and on the PyFR
# file (the tour's isovalues shifted into its range), on the given backends. Each `wait` line
# gives the picture's time, phase 1 and phase 2, and the time from the change to the picture.
#
#   scripts/bench-view.sh                     # CPU backend, then the software adapter (lavapipe)
#   BACKENDS=gpu scripts/bench-view.sh        # a real GPU
set -euo pipefail
cd "$(dirname "$0")/.."
SIZE=${SIZE:-1024x768}
BACKENDS=${BACKENDS:-cpu gpu}
cargo build --release -q -p ihos-cli
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
# PyFR's density lies in [0.975, 1.054]: the tour's isovalues 0.80/0.85/0.90 become
# 1.00/1.01/1.02.
sed -e 's/^iso 0.80/iso 1.00/' -e 's/^iso 0.85/iso 1.01/' -e 's/^iso 0.90/iso 1.02/' \
    -e "s|^screenshot .*|screenshot $dir/pyfr.png|" examples/view/tour.txt > "$dir/pyfr.txt"
sed -e "s|^screenshot .*|screenshot $dir/dg-flow.png|" examples/view/tour.txt > "$dir/dg-flow.txt"
for backend in $BACKENDS; do
    for data in "dg-flow|--builtin dg-flow" "pyfr|tests/data/pyfr-tgv-hex-p4.vtu --iso 1.02"; do
        name=${data%%|*}
        echo "== $name, --backend $backend, $SIZE"
        # shellcheck disable=SC2086
        xvfb-run -a -s "-screen 0 1600x1200x24" target/release/ihos view ${data#*|} \
            --size "$SIZE" --backend "$backend" --script "$dir/$name.txt" 2>&1 |
            grep -E "wait: done|refine on|quit;" | sed -e 's|^.*txt:||'
    done
done
