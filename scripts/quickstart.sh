#!/usr/bin/env bash
# The main job on a fresh Debian 12 machine: install dependencies, build, and run the paper's
# Table 5 experiment (tube diameter x belt speed, 50 tubes per cell, perception scored against
# the laser beams) on the calibrated bench and on the physics-only bench side by side
# (experiments/table5_calibrated.yaml) into out/table5, printing where the report is.
#
# Usage: bash scripts/quickstart.sh [--quick]
#   --quick   5 tubes per cell instead of 50 (about a minute instead of about 8 on 2 cores)
# The sweep resumes if interrupted: run the same command again.
set -euo pipefail
cd "$(dirname "$0")/.."
quick=""
out=out/table5
if [ "${1:-}" = "--quick" ]; then
  quick="--quick"
  out=out/table5_quick
elif [ -n "${1:-}" ]; then
  echo "usage: bash scripts/quickstart.sh [--quick]" >&2
  exit 2
fi

bash scripts/install_deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"

mkdir -p out
# A sweep from another build is kept aside rather than mixed in (one from this build resumes).
build=$(build/experiments/silbench --version | sed -n 's/.*(\(.*\)).*/\1/p')
if [ -f "$out/sweep.json" ] && ! grep -q "\"build\": \"$build\"" "$out/sweep.json"; then
  rm -rf "$out.previous"
  mv "$out" "$out.previous"
  echo "quickstart: moved the sweep of an earlier build to $out.previous"
fi
build/experiments/silbench sweep experiments/table5_calibrated.yaml --out "$out" $quick
echo "quickstart: open $out/report.html (results.csv, regression.json, plots/ beside it)"
