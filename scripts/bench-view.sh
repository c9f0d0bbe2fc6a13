#!/usr/bin/env bash
# The viewer's interactive numbers: examples/view/tour.txt (isovalue changes, orbits, a zoom,
# then the idle refinement) in a window under Xvfb, at 1024x768, on dg-flow and on the PyFR
# file (the tour's isovalues shifted into its range), on the given backends. Prints a Markdown
# table, dated, with the machine: per data and backend the time from a change to its new
# picture (range over the tour's changes; phase 1's range for isovalue changes, pictures per
# second for camera moves), the idle refinement's exact picture and the window's own frame
# time (median, slowest). LOG=1 also prints the viewer's `wait` lines.
#
#   scripts/bench-view.sh                     # CPU backend, then the software adapter (lavapipe)
#   BACKENDS=gpu scripts/bench-view.sh        # a real GPU
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=scripts/bench-lib.sh
. scripts/bench-lib.sh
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
machine_line "view $SIZE"
echo
printf '| data | backend | isovalue change → new picture | orbit or zoom → new picture | idle refinement (exact) | window frame (median, slowest) |\n'
printf '|---|---|---|---|---|---|\n'
for backend in $BACKENDS; do
    for data in "dg-flow|--builtin dg-flow" "PyFR p4|tests/data/pyfr-tgv-hex-p4.vtu --iso 1.02"; do
        name=${data%%|*}
        script="$dir/${name%% *}.txt"
        [ -f "$script" ] || script="$dir/pyfr.txt"
        # shellcheck disable=SC2086
        xvfb-run -a -s "-screen 0 1600x1200x24" target/release/ihos view ${data#*|} \
            --size "$SIZE" --backend "$backend" --script "$script" > "$dir/log" 2>&1
        [ -n "${LOG:-}" ] && grep -E "wait: done|quit;" "$dir/log" | sed -e 's|^.*txt:||' >&2
        # The tour's lines: an `iso` or camera command, then its `wait: done` line.
        awk -v name="$name" -v backend="$backend" '
            function ms(s) { return s + 0 }
            function range(lo, hi, unit) {
                if (unit == "s") return sprintf("%.2f–%.2f s", lo / 1000, hi / 1000)
                return sprintf("%.0f–%.0f ms", lo, hi)
            }
            function unit(hi) { return hi >= 1000 ? "s" : "ms" }
            function rate(v) { return sprintf(v < 1 ? "%.2f" : "%.1f", v) }
            / iso [0-9.]+$/ { kind = "iso"; next }
            / (orbit|zoom) / { kind = "cam"; next }
            /wait: done; interactive picture/ && /change to picture/ {
                match($0, /change to picture [0-9.]+ ms/)
                t = substr($0, RSTART + 18, RLENGTH - 21) + 0
                match($0, /phase 1 [0-9.]+ ms/)
                p1 = substr($0, RSTART + 8, RLENGTH - 11) + 0
                if (kind == "iso") {
                    if (ni++ == 0 || t < ilo) ilo = t; if (t > ihi) ihi = t
                    if (ni == 1 || p1 < plo) plo = p1; if (p1 > phi) phi = p1
                } else if (kind == "cam") {
                    if (nc++ == 0 || t < clo) clo = t; if (t > chi) chi = t
                }
                kind = ""
            }
            /wait: done; exact picture in/ {
                match($0, /exact picture in [0-9.]+ ms/)
                exact = substr($0, RSTART + 17, RLENGTH - 20) + 0
            }
            /quit; the window drew/ {
                match($0, /frame [0-9.]+ ms/); fm = substr($0, RSTART + 6, RLENGTH - 9)
                match($0, /slowest [0-9.]+ ms/); fs = substr($0, RSTART + 8, RLENGTH - 11)
            }
            END {
                if (ni == 0 || nc == 0) { print "bench-view.sh: no timings in the viewer log" > "/dev/stderr"; exit 1 }
                printf "| %s | %s | %s (phase 1 %s) | %s (%s–%s pictures/s) | %.2f s | %.0f ms, %.0f ms |\n",
                    name, backend, range(ilo, ihi, unit(ihi)), range(plo, phi, unit(phi)),
                    range(clo, chi, unit(chi)), rate(1000 / chi), rate(1000 / clo), exact / 1000, fm, fs
            }' "$dir/log" || { cat "$dir/log" >&2; exit 1; }
    done
done
