#!/usr/bin/env bash
# Installs every Debian package aerostack needs, then configures and builds.
# Idempotent: packages already present are skipped, the build is incremental.
#   scripts/setup.sh              # Release build in build/
#   BUILD_DIR=build-asan CMAKE_ARGS="-DAEROSTACK_SANITIZE=ON" scripts/setup.sh
#   TARGETS=aerostack scripts/setup.sh   # only the binary and its libraries
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  build-essential cmake pkg-config
  libopencv-dev libopencv-contrib-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev nlohmann-json3-dev libtomlplusplus-dev libfmt-dev libtbb-dev libeigen3-dev
  ffmpeg libavutil-dev gnuplot-nox clang
  pybind11-dev python3-dev python3-numpy python3-pytest python3-opencv
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  echo "setup: installing ${missing[*]}"
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

BUILD_DIR=${BUILD_DIR:-build}
JOBS=${JOBS:-$(nproc)}
# shellcheck disable=SC2086
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=${BUILD_TYPE:-Release} ${CMAKE_ARGS:-} > /dev/null
# TARGETS: build only these (e.g. TARGETS=aerostack for `make demo`); default all.
# shellcheck disable=SC2086
cmake --build "$BUILD_DIR" -j "$JOBS" ${TARGETS:+--target $TARGETS}
