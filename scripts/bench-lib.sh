# Helpers the benchmark scripts source: reading ihos's printed durations and naming the machine.

# The seconds of a duration as ihos prints it (1.2s, 340.5ms, 12µs).
seconds() {
    awk -v d="$1" 'BEGIN {
        if (d ~ /ms$/) { sub(/ms$/, "", d); print d / 1000 }
        else if (d ~ /µs$/) { sub(/µs$/, "", d); print d / 1e6 }
        else if (d ~ /ns$/) { sub(/ns$/, "", d); print d / 1e9 }
        else { sub(/s$/, "", d); print d + 0 } }'
}

# The table's first line: the date, the cores and the CPU's name, then "$*".
machine_line() {
    echo "$(date -u +%Y-%m-%d), $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $*"
}

# IHOS_BIN, or else a release build of the CLI (target/release/ihos): the binary the
# benchmarks run.
release_ihos() {
    if [[ -z "${IHOS_BIN:-}" ]]; then
        cargo build --release -q -p ihos-cli
        IHOS_BIN=target/release/ihos
    fi
}

# The scenes the GPU benchmarks measure (bench-gpu.sh, bench-device.sh): "name|ihos arguments".
# shellcheck disable=SC2034 # used by the scripts that source this file
GPU_BENCH_SCENES=(
    "tangle, iso 0|--builtin tangle --iso 0"
    "dg-flow|--builtin dg-flow"
    "large, paper-large|--builtin large --preset paper-large"
    "PyFR p4, iso 1.02|tests/data/pyfr-tgv-hex-p4.vtu --iso 1.02"
    "PyFR p4, s_q 0.75|tests/data/pyfr-tgv-hex-p4.vtu --iso 1.02 --sq 0.75"
)
