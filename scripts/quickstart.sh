#!/usr/bin/env bash
# The main job on a fresh Debian 12 machine: install dependencies, build, render the tube bench
# and run the closed loop (perception scored against the laser beams) on a few tubes.
# Usage: bash scripts/quickstart.sh [FRAMES] [TUBES]   (defaults: 120 frames, 3 tubes)
set -euo pipefail
cd "$(dirname "$0")/.."
frames="${1:-120}"
tubes="${2:-3}"

bash scripts/install_deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"

out=out/tube_bench
rm -rf "$out"
mkdir -p out
build/experiments/silbench render scenes/tube_bench.yaml --frames "$frames" --out "$out"
echo "quickstart: frames, depth, instance ids and ground truth are in $out/"
echo "quickstart: for example $out/frame_000100_rgb.png and $out/beams.csv"

run=out/tube_bench_run
rm -rf "$run"
build/experiments/silbench run scenes/tube_bench.yaml --targets "$tubes" --out "$run"
echo "quickstart: the closed-loop run is in $run/: summary.json, targets.csv, trace.png"
