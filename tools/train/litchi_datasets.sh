#!/bin/bash
# The datasets of the shipped litchi model (assets/models/README.md, litchi_seg.onnx): orchard
# trees seen by the pre-positioning rig's left camera at 2.8 m and by the RGB-D camera 0.5-1.3 m
# away as fruit-track drives it and 1.6-2.8 m away as pre-positioning's RGB-D views stand, and
# the lab's cluster seen by both cameras; the grown tree in the real look (the defaults) and, so
# that the reference stays usable, the sticks tree in the reference look; fruits labelled ripe /
# half-mature, clusters as the union.
#
#   bash tools/train/litchi_datasets.sh train   # seed 1, 1680 images (about 12 min on 2 cores)
#   bash tools/train/litchi_datasets.sh test    # seed 2, 336 images, 80 % of them in test/
#
# Run from the repository root after the build; SILBENCH and OUT override the binary and folder.
set -euo pipefail
B=${SILBENCH:-build/experiments/silbench}
O=${OUT:-out/litchi_train}
case "${1:-}" in
  train) SEED=1 SPLIT=0.8,0.1,0.1 N=(320 240 400 240 160 160 160) P= JOBS=2 ;;
  test) SEED=2 SPLIT=0.1,0.1,0.8 N=(64 48 80 48 32 32 32) P=test_ JOBS=2 ;;
  *) echo "usage: $0 train|test" >&2; exit 2 ;;
esac
COMMON=(--seed "$SEED" --split "$SPLIT" --jobs "$JOBS" --set dataset.maturity_classes=true
        --set dataset.stem_class=false)
ORCHARD=(scenes/litchi_orchard.yaml "${COMMON[@]}" --set dataset.views_per_cluster=8)
REFERENCE=(--set look=reference --set orchard.tree=sticks)
RGBD=(--set dataset.camera=rgbd --set "rgbd.position=[0.0, 1.1, 1.45]"
      --set dataset.randomize.camera_pose.position=0.4)
FAR=(--set dataset.camera=rgbd --set "rgbd.position=[0.0, -0.2, 1.45]"
     --set dataset.randomize.camera_pose.position=0.6)
LAB=(scenes/litchi_bench.yaml "${COMMON[@]}" --set dataset.views_per_cluster=4)
S=s$SEED
"$B" dataset "${ORCHARD[@]}" --images "${N[0]}" --out "$O/${P}orchard_left_grown_$S"
"$B" dataset "${ORCHARD[@]}" "${REFERENCE[@]}" --images "${N[1]}" \
    --out "$O/${P}orchard_left_sticks_reference_$S"
"$B" dataset "${ORCHARD[@]}" "${RGBD[@]}" --images "${N[2]}" --out "$O/${P}orchard_rgbd_grown_$S"
"$B" dataset "${ORCHARD[@]}" "${RGBD[@]}" "${REFERENCE[@]}" --images "${N[3]}" \
    --out "$O/${P}orchard_rgbd_sticks_reference_$S"
"$B" dataset "${ORCHARD[@]}" "${FAR[@]}" --images "${N[4]}" --out "$O/${P}orchard_rgbd_far_grown_$S"
"$B" dataset "${LAB[@]}" --set dataset.camera=rgbd --images "${N[5]}" --out "$O/${P}lab_rgbd_$S"
"$B" dataset "${LAB[@]}" --set dataset.camera=left --images "${N[6]}" --out "$O/${P}lab_left_$S"
