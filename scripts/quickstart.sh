#!/usr/bin/env bash
# The main job on a fresh Debian 12 machine: install dependencies, build, render the tube bench.
# Usage: bash scripts/quickstart.sh [FRAMES]   (default 90 frames = 3 s of the bench)
set -euo pipefail
cd "$(dirname "$0")/.."
frames="${1:-90}"

bash scripts/install_deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"

out=out/tube_bench
rm -rf "$out"
mkdir -p out
build/experiments/silbench render scenes/tube_bench.yaml --frames "$frames" --out "$out"
echo "quickstart: frames, depth, instance ids and ground truth are in $out/"
echo "quickstart: for example $out/frame_000045_rgb.png and $out/beams.csv"
