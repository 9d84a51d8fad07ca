#!/usr/bin/env bash
# Installs every Debian 12 package SILBench needs to build, test and run. Idempotent and
# non-interactive: it does nothing when all packages are present.
#   --slurm   also Slurm and munge, for the test that runs `silbench sweep --slurm` against a
#             real single-node cluster (tests/slurm/slurm_sweep_test.sh; CI uses it). SILBench
#             itself needs no Slurm.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libbullet-dev          # physics
  libosmesa6-dev libgl-dev libegl-dev libegl-mesa0  # offscreen OpenGL: OSMesa and EGL (llvmpipe)
  libtinygltf-dev        # glTF 2.0 assets
  libglm-dev libeigen3-dev
  libyaml-cpp-dev        # scene files
  libcli11-dev nlohmann-json3-dev libpng-dev
  libssl-dev             # SHA-256 of the outputs (manifests)
  libdeflate-dev         # fast PNG compression for datasets
  libopencv-dev          # perception (imgproc)
  libnlopt-dev           # silbench calibrate's derivative-free optimisers
  libgtest-dev libbenchmark-dev
  universal-ctags        # tests/check_sizes.sh: the function-length limit
  # Debian's python (/usr/bin/python3) for tools/: the ONNX converter, the detector training,
  # and the tests that build ONNX graphs
  python3-numpy python3-onnx python3-opencv python3-torch python3-torchvision
)
for arg in "$@"; do
  case "$arg" in
    --slurm) packages+=(slurm-wlm munge) ;;
    *) echo "install_deps: unknown option '$arg' (allowed: --slurm)" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "install_deps: run as root or install sudo" >&2; exit 1; }
  SUDO="sudo"
fi
echo "install_deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
