#!/usr/bin/env bash
# Cross-builds the project for aarch64 (runtime + its unit tests; no host
# tools, no benchmarks) and runs every registered test under qemu-aarch64.
#
#   toolchain/cross-test.sh [--build-dir DIR] [--sysroot DIR] [--jobs N]
#                           [--fcl-smoke] [-- <extra ctest arguments>]
#
# Defaults: build folder <project>/build-aarch64, sysroot <build>/sysroot,
# 2 jobs, Release. Steps: prepare the arm64 sysroot (idempotent, see
# prepare-arm64-sysroot.sh), configure with toolchain/aarch64-linux-gnu.cmake,
# build, run ctest (its summary is the last thing printed). --fcl-smoke also
# builds and runs toolchain/fcl-smoke (a capsule distance through the arm64
# FCL) to prove the sysroot links and runs. Exits non-zero on any failure,
# including when no test is registered at all.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
project="$(cd "$here/.." && pwd)"

usage() {
  echo "usage: $0 [--build-dir DIR] [--sysroot DIR] [--jobs N] [--fcl-smoke] [-- ctest args]" >&2
  exit 2
}

build="$project/build-aarch64"
sysroot=""
jobs=2
fcl_smoke=0
ctest_extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --build-dir) [ $# -ge 2 ] || usage; build="$2"; shift ;;
    --sysroot) [ $# -ge 2 ] || usage; sysroot="$2"; shift ;;
    --jobs|-j) [ $# -ge 2 ] || usage; jobs="$2"; shift ;;
    --fcl-smoke) fcl_smoke=1 ;;
    --) shift; ctest_extra=("$@"); break ;;
    -h|--help) usage ;;
    *) echo "cross-test: unknown argument '$1'" >&2; usage ;;
  esac
  shift
done
mkdir -p "$build"
build="$(cd "$build" && pwd)"
[ -n "$sysroot" ] || sysroot="$build/sysroot"

need() {
  command -v "$1" >/dev/null || { echo "cross-test: '$1' not found (Debian package: $2)" >&2; exit 1; }
}
need aarch64-linux-gnu-g++ g++-aarch64-linux-gnu
need qemu-aarch64 qemu-user
need cmake cmake
need ctest cmake

step() { echo "== cross-test: $*"; }

step "sysroot $sysroot"
"$here/prepare-arm64-sysroot.sh" "$sysroot"

step "configure $build"
cmake -S "$project" -B "$build" \
  -DCMAKE_TOOLCHAIN_FILE="$here/aarch64-linux-gnu.cmake" \
  -DPRESCIENT_ARM64_SYSROOT="$sysroot" \
  -DCMAKE_BUILD_TYPE=Release \
  -DPRESCIENT_HOST_TOOLS=OFF \
  -DPRESCIENT_BENCHMARKS=OFF \
  -DPRESCIENT_TESTS=ON

step "build (-j$jobs)"
cmake --build "$build" -j "$jobs"

if [ "$fcl_smoke" -eq 1 ]; then
  step "FCL smoke test (arm64 FCL from the sysroot, under qemu)"
  cmake -S "$here/fcl-smoke" -B "$build/fcl-smoke" \
    -DCMAKE_TOOLCHAIN_FILE="$here/aarch64-linux-gnu.cmake" \
    -DPRESCIENT_ARM64_SYSROOT="$sysroot" \
    -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$build/fcl-smoke" -j "$jobs"
  (cd "$build/fcl-smoke" && ctest --output-on-failure --no-tests=error)
fi

step "ctest under qemu-aarch64 (-j$jobs)"
cd "$build"
ctest --output-on-failure --no-tests=error -j "$jobs" "${ctest_extra[@]}"
