#!/usr/bin/env bash
# The fingerprint of what SILBench computes, for refactors that must not change it: runs the
# main jobs of a build and prints the SHA-256 of their result files (nothing that holds a wall
# time, a path or the git commit). Two builds that print the same lines behave the same.
#
# Usage: bash scripts/behaviour_fingerprint.sh [--full] BUILD_DIR OUT_DIR
#   --full  the whole Table 5 sweep (about 5 minutes on 2 cores) instead of its --quick size
# OUT_DIR must not exist; it keeps the outputs for a closer look (diff -r) when a line differs.
set -euo pipefail
cd "$(dirname "$0")/.."
full=""
if [ "${1:-}" = "--full" ]; then
  full=1
  shift
fi
if [ $# -ne 2 ]; then
  echo "usage: bash scripts/behaviour_fingerprint.sh [--full] BUILD_DIR OUT_DIR" >&2
  exit 2
fi
bin="$1/experiments/silbench"
out="$2"
[ -x "$bin" ] || { echo "behaviour_fingerprint: no $bin (build first)" >&2; exit 2; }
[ -e "$out" ] && { echo "behaviour_fingerprint: $out exists" >&2; exit 2; }
mkdir -p "$out"

quick="--quick"
[ -n "$full" ] && quick=""
"$bin" sweep experiments/table5.yaml --out "$out/table5" $quick > "$out/sweep.log" 2>&1
"$bin" run scenes/tube_bench.yaml --out "$out/run" --targets 4 > "$out/run.log" 2>&1
"$bin" track "$out/run/detections.csv" --scene scenes/tube_bench.yaml --out "$out/track" \
  > "$out/track.log" 2>&1
"$bin" picking scenes/litchi_bench.yaml --clusters 6 --out "$out/picking" > "$out/picking.log" 2>&1
"$bin" preposition scenes/litchi_orchard.yaml --views 1 --out "$out/preposition" \
  > "$out/preposition.log" 2>&1
"$bin" fruit-track scenes/litchi_orchard.yaml --sequences 1 --set fruit_track.fps=3 \
  --out "$out/fruit_track" > "$out/fruit_track.log" 2>&1
"$bin" dataset scenes/litchi_orchard.yaml --images 2 --out "$out/dataset_orchard" --jobs 2 \
  > "$out/dataset_orchard.log" 2>&1
"$bin" dataset scenes/tube_bench.yaml --images 48 --out "$out/dataset_tube" --jobs 2 \
  > "$out/dataset_tube.log" 2>&1
"$bin" dataset scenes/litchi_bench.yaml --images 8 --out "$out/dataset_litchi" --jobs 2 \
  > "$out/dataset_litchi.log" 2>&1

cd "$out"
sha256sum table5/results.csv table5/regression.json \
  run/summary.json run/targets.csv run/trace.csv run/tracks.csv run/detections.csv \
  run/frames.csv run/events.csv run/trace.png \
  track/tracks.csv track/events.csv track/mot/track.txt \
  picking/clusters.csv picking/summary.json \
  preposition/clusters.csv preposition/fruits.csv fruit_track/sequences.csv \
  fruit_track/thresholds.csv
# These list the commit they were made by (left out here); the manifests list every file's SHA-256.
for f in preposition/summary.json fruit_track/summary.json dataset_tube/manifest.json \
         dataset_litchi/manifest.json dataset_orchard/manifest.json; do
  echo "$(grep -v '"git_commit"' "$f" | sha256sum | cut -d' ' -f1)  $f (without git_commit)"
done
