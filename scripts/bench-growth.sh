#!/usr/bin/env bash
# How a frame's cost grows with the data (docs/performance.md, "Cost growth"): the growth
# benchmark of ihos-cpu (`large` and balls of 1k, 4k and 16k of its cells, 1024², CPU backend,
# medians of three), as a Markdown table, dated, with the machine.
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=scripts/bench-lib.sh
. scripts/bench-lib.sh
cargo bench -q -p ihos-cpu --bench growth --no-run 2>/dev/null
table=$(cargo bench -q -p ihos-cpu --bench growth)
machine_line "1024x1024, CPU backend, paper-large"
echo
echo "$table"
