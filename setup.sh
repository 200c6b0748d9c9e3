#!/usr/bin/env bash
# slowmark setup: installs the Debian 12 packages slowmark needs (only those missing), then
# configures a Release build in build/ and builds it with all cores. Idempotent: when
# everything is installed and built it prints almost nothing.
#
#   ./setup.sh                  # packages + build
#   SLOWMARK_BUILD_BENCH=ON ./setup.sh   # also build the benchmarks in bench/
#   SLOWMARK_BUILD_FUZZ=ON ./setup.sh    # also clang-14 + libFuzzer, and the fuzz targets in
#                                        # build-fuzz/ (bench/fuzz.sh runs them)
set -euo pipefail
cd "$(dirname "$0")"

packages=(
  build-essential cmake pkg-config
  libopencv-dev libopencv-contrib-dev   # images, trackers (CSRT/KCF), HOG + SVM
  libeigen3-dev                         # linear algebra (SFA covariances, regression)
  libapriltag-dev                       # AprilTag anchors and the tag36h11 bit patterns
  libcli11-dev nlohmann-json3-dev       # CLI parsing, JSON formats
  libgtest-dev libgmock-dev libbenchmark-dev
  python3 python3-numpy python3-mdp     # MDP: reference semantics for the SFA tests
  xvfb xauth xdotool                    # the test of `landmarks define --pick` drags a box in a window
  colmap                                # `slowmark poses colmap`: ground truth for real recordings
)

if [ "${SLOWMARK_BUILD_FUZZ:-OFF}" = ON ]; then
  packages+=(clang-14 libclang-rt-14-dev)       # libFuzzer and the sanitizer runtimes
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends \
    "${missing[@]}" >/dev/null
fi

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release \
  -DSLOWMARK_BUILD_BENCH="${SLOWMARK_BUILD_BENCH:-OFF}" >/dev/null
# grep finds nothing to print (exit 1) when everything is built already: judge cmake alone.
set +e +o pipefail
cmake --build build -j"$(nproc)" -- --no-print-directory | grep -v -E '^\[ *[0-9]+%\] Built target'
status=${PIPESTATUS[0]}
set -e -o pipefail
if [ "$status" -ne 0 ]; then echo "setup: build failed" >&2; exit "$status"; fi

if [ "${SLOWMARK_BUILD_FUZZ:-OFF}" = ON ]; then
  CC=clang-14 CXX=clang++-14 cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DSLOWMARK_FUZZ=ON -DSLOWMARK_BUILD_TESTS=OFF >/dev/null
  cmake --build build-fuzz -j"$(nproc)" --target fuzz_all -- --no-print-directory \
    | grep -v -E '^\[ *[0-9]+%\] Built target' || true
  [ -x build-fuzz/bin/fuzz_recording ] || { echo "setup: fuzz build failed" >&2; exit 1; }
fi
