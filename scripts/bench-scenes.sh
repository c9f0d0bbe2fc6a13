#!/usr/bin/env bash
# What each effect costs: one base scene (dg-flow, two surfaces, 1024² unless SIZE is set),
# then the same scene with one effect added, each rendered with `ihos render --scene --explain`
# on the CPU backend. Prints, per variant, the whole command's wall time and each pass's
# measured time, so that a row compares with the base row above it.
#
#   scripts/bench-scenes.sh                 # the current release build, CPU backend
#   BACKEND=gpu scripts/bench-scenes.sh     # the GPU backend
set -euo pipefail
cd "$(dirname "$0")/.."
SIZE=${SIZE:-1024x1024}
BACKEND=${BACKEND:-cpu}
cargo build --release -q -p ihos-cli
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
base='[data]
builtin = "dg-flow"
[[surface]]
iso = 0.9
[[surface]]
iso = 1.1
'
variants=(
    "none|"
    "surface colours|[[surface]] color on both|COLOR"
    "two lights|[[light]]
direction = [-1.0, 0.3, -0.45]
[[light]]
headlight = true
intensity = 0.3"
    "shadows (1 light)|[[light]]
direction = [-1.0, 0.3, -0.45]
[effects]
shadows = true"
    "colour by pressure|BY"
    "translucency (0.5)|OPACITY"
    "clip plane|[[clip]]
point = [1.0, 0.5, 0.5]
normal = [1.0, 0.0, 0.0]"
    "cell edges|[effects]
cell_edges = true"
    "outline and axes|[effects]
outline = true
axes = true"
    "background|[image]
background = [1.0, 1.0, 1.0]"
)
printf '| scene | whole command | passes (measured) |\n|---|---|---|\n'
for v in "${variants[@]}"; do
    name=${v%%|*}
    extra=${v#*|}
    scene="$dir/s.toml"
    case "$extra" in
        *COLOR*) text=$(printf '%s' "$base" | sed 's/^iso = 0.9$/iso = 0.9\ncolor = [0.3, 0.6, 0.9]/; s/^iso = 1.1$/iso = 1.1\ncolor = [0.85, 0.55, 0.3]/') ;;
        BY) text=$(printf '%s' "$base" | sed 's/^iso = 0.9$/iso = 0.9\ncolor_by = "pressure"/') ;;
        OPACITY) text=$(printf '%s' "$base" | sed 's/^iso = 1.1$/iso = 1.1\nopacity = 0.5/') ;;
        *) text="$base$extra" ;;
    esac
    printf '%s\n' "$text" > "$scene"
    start=$(date +%s.%N)
    out=$(target/release/ihos render --scene "$scene" --size "$SIZE" --backend "$BACKEND" --explain -o "$dir/o.png" 2>/dev/null)
    end=$(date +%s.%N)
    passes=$(printf '%s\n' "$out" | sed -n '/^passes run:/,$p' | tail -n +2 |
        sed -E 's/^ *[0-9]+\. //; s/, allocated[^,]*//; s/, [0-9]+ pixels//' | paste -sd ';' | sed 's/;/; /g')
    printf '| %s | %.2f s | %s |\n' "$name" "$(echo "$end - $start" | bc)" "$passes"
done
