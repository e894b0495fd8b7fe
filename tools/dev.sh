#!/usr/bin/env bash
# Developer entry point. Usage:
#   tools/dev.sh deps    install the Debian packages the project needs (apt-get; skipped when present)
#   tools/dev.sh build   deps + configure + build (RelWithDebInfo) into ${BUILD_DIR:-build}
#   tools/dev.sh test    build + run every test with ctest
#   tools/dev.sh demo    build + simulate a sequence (DEMO_PRESET, default rover_yard: the quadruped's
#                        sensors on a wheeled robot) + calibrate it + compare with the truth
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD_DIR="${BUILD_DIR:-$ROOT/build}"
JOBS="${JOBS:-$(nproc)}"

PACKAGES=(build-essential cmake pkg-config ccache
  libeigen3-dev libopencv-dev libgtest-dev libgmock-dev libbenchmark-dev
  libpcap-dev libusb-1.0-0-dev libdeflate-dev libjpeg62-turbo-dev libyaml-cpp-dev nlohmann-json3-dev libcli11-dev
  tshark python3 python3-can python3-canmatrix)

deps() {
  local missing=()
  for p in "${PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -eq 0 ]; then return 0; fi
  echo "dev.sh: installing: ${missing[*]}"
  local SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  echo "wireshark-common wireshark-common/install-setuid boolean false" | $SUDO debconf-set-selections || true
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

build() {
  deps
  cmake -S "$ROOT" -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo
  cmake --build "$BUILD_DIR" -j "$JOBS"
}

run_tests() {
  build
  (cd "$BUILD_DIR" && ctest --output-on-failure -j "$JOBS" --timeout 900)
}

demo() {
  build
  local out="${DEMO_DIR:-$BUILD_DIR/demo}"
  local bin="$BUILD_DIR/bin"
  rm -rf "$out"
  local preset="${DEMO_PRESET:-rover_yard}"
  echo "== simulating $preset (seed 1) into $out/sim"
  "$bin/galibr" sim --preset "$preset" --seed 1 --out "$out/sim"
  echo "== calibrating (the calibrator never reads truth.yaml)"
  "$bin/galibr" calibrate "$out/sim/kitti" -o "$out/result.yaml" --overlay "$out/overlay.png" || true
  echo "== result against the simulator's truth"
  "$bin/galibr" eval --truth "$out/sim/truth.yaml" "$out/result.yaml"
}

case "${1:-}" in
  deps) deps ;;
  build) build ;;
  test) run_tests ;;
  demo) demo ;;
  *) echo "usage: tools/dev.sh {deps|build|test|demo}" >&2; exit 1 ;;
esac
