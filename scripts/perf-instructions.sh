#!/usr/bin/env bash
# Instruction counts (callgrind; independent of the machine's load) for one checkout's release
# build: RK4 steps of Fig. 4d, one dispersion sample of configs/dispersion-demo.json, the
# default certified solve. Usage: scripts/perf-instructions.sh CHECKOUT (a checkout with
# `cargo build --release --bin tether-opt` and `cargo build --release -p tether-sim --example
# fig4d_rk4` done).
set -euo pipefail
dir="$1"; cd "$dir"
bin=target/release/tether-opt; ex=target/release/examples/fig4d_rk4
count() { valgrind --tool=callgrind --callgrind-out-file=/dev/null "$@" 2>&1 >/dev/null | grep -o 'Collected : [0-9]*' | grep -o '[0-9]*'; }
a=$(count $ex 10); b=$(count $ex 20)
echo "rk4: $(( (b - a) / (10 * 48419) )) instructions per step"
a=$(RAYON_NUM_THREADS=1 count $bin dispersion configs/dispersion-demo.json --samples 100); b=$(RAYON_NUM_THREADS=1 count $bin dispersion configs/dispersion-demo.json --samples 200)
echo "dispersion: $(( (b - a) / 100 )) instructions per sample"
s=$(RAYON_NUM_THREADS=1 count $bin solve)
echo "solve: $s instructions (default certified solve, whole process)"
