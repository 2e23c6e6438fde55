#!/usr/bin/env bash
# Installs every Debian 12 package SAKI needs to build, test, benchmark and render headless.
# Idempotent: packages already installed are left alone, and nothing is downloaded when all are present.
#   scripts/install-deps.sh           install what is missing (as root, or through sudo)
#   scripts/install-deps.sh --check   exit 0 when everything is installed, 1 otherwise (installs nothing)
set -euo pipefail

PACKAGES=(
  # toolchain (python3 runs the example external proposer and its test)
  build-essential cmake ninja-build pkg-config ccache clang-format git python3
  # numerics, files, command line
  libeigen3-dev nlohmann-json3-dev libcli11-dev libpng-dev
  # simulation (find_package(mujoco) needs qhull and GL headers)
  libmujoco-dev libqhull-dev libgl-dev
  # headless rendering through EGL's surfaceless platform (Mesa llvmpipe, no GPU)
  libegl-dev libopengl-dev libegl-mesa0 libgl1-mesa-dri
  # tests and benchmarks (Ceres: the whole-body solver's benchmark peer)
  libgtest-dev libgmock-dev libbenchmark-dev libceres-dev
  # perception: stereo matching, calibration, image files (the OpenCV modules it uses, not all)
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev libopencv-calib3d-dev
)

missing=()
for p in "${PACKAGES[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done

if [[ ${#missing[@]} -eq 0 ]]; then
  [[ "${1:-}" == "--check" ]] || echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi
if [[ "${1:-}" == "--check" ]]; then
  echo "install-deps: missing: ${missing[*]}" >&2
  exit 1
fi

if [[ $(id -u) -eq 0 ]]; then
  SUDO=()
elif command -v sudo >/dev/null 2>&1; then
  SUDO=(sudo)
else
  echo "install-deps: need root or sudo to install: ${missing[*]}" >&2
  exit 1
fi

echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${SUDO[@]}" apt-get update -qq
"${SUDO[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
