#!/usr/bin/env bash
# Per-step instruction counts of the kernel over the sized reference flight (x86-64, callgrind):
# the mean and maximum per phase (the phase the kernel was in when the step began), and the ten
# costliest steps. Needs valgrind. Usage:
#   scripts/kernel-steps.sh [DIR]        (DIR: scratch directory, default a fresh mktemp -d)
# It builds `examples/kernel_steps.rs`, runs it under callgrind with one dump per kernel step
# (about 25,000 small files in DIR, about 2 min in all) and summarizes them
# (docs/performance.md, "Seventh session").
set -euo pipefail
dir=${1:-$(mktemp -d)}
mkdir -p "$dir"
dir=$(cd "$dir" && pwd)
cd "$(dirname "$0")/.."
echo "scratch directory: $dir"
cargo build --release -q --example kernel_steps
valgrind --tool=callgrind --collect-atstart=no \
    --toggle-collect='kernel_steps::one_step' --dump-after='kernel_steps::one_step' \
    --callgrind-out-file="$dir/cg.out" target/release/examples/kernel_steps \
    > "$dir/phases.txt" 2> "$dir/valgrind.log"
n=$(wc -l < "$dir/phases.txt")
# Dump k (k = 1..n) is step k's instructions; step k's phase is line k of phases.txt.
seq 1 "$n" | sed "s|^|$dir/cg.out.|" | xargs awk '/^summary:/ {print $2; nextfile}' > "$dir/ir.txt"
paste "$dir/phases.txt" "$dir/ir.txt" | awk '
    { n[$1]++; s[$1] += $2; if ($2 > m[$1]) m[$1] = $2; N++; S += $2; if ($2 > M) M = $2 }
    END {
        printf "%-16s %7s %9s %7s\n", "phase", "steps", "mean Ir", "max Ir"
        for (p in n) printf "%-16s %7d %9.1f %7d\n", p, n[p], s[p] / n[p], m[p]
        printf "%-16s %7d %9.1f %7d\n", "all", N, S / N, M
    }'
echo "costliest steps (step number from 1, phase, Ir):"
paste "$dir/phases.txt" "$dir/ir.txt" | awk '{print NR, $1, $2}' | sort -k3,3nr > "$dir/sorted.txt"
sed -n 1,10p "$dir/sorted.txt"
