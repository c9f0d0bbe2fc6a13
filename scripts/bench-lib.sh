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
