#!/usr/bin/env bash
# Cross-builds the project for aarch64 (runtime + its unit tests; no host
# tools, no benchmarks) and runs every registered test under qemu-aarch64.
#
#   toolchain/cross-test.sh [--build-dir DIR] [--sysroot DIR] [--jobs N]
#                           [--datasets DIR] [--fcl-smoke] [-- <extra ctest arguments>]
#
# --datasets DIR: a host build's datasets folder (<host build>/datasets, made
# by `prescient-hil datasets`; default <project>/build/datasets when it has a
# manifest.csv). With it the replay libraries are cross-built too and
# controller_test (a replayed Multiple Tasks motion, the golden command stream)
# runs on the target, reading the datasets through qemu-user's view of the
# host file system; without it controller_test is left out (said below).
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
  echo "usage: $0 [--build-dir DIR] [--sysroot DIR] [--jobs N] [--datasets DIR] [--fcl-smoke] [-- ctest args]" >&2
  exit 2
}

build="$project/build-aarch64"
sysroot=""
jobs=2
fcl_smoke=0
datasets=""
datasets_given=0
ctest_extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --build-dir) [ $# -ge 2 ] || usage; build="$2"; shift ;;
    --sysroot) [ $# -ge 2 ] || usage; sysroot="$2"; shift ;;
    --jobs|-j) [ $# -ge 2 ] || usage; jobs="$2"; shift ;;
    --datasets) [ $# -ge 2 ] || usage; datasets="$2"; datasets_given=1; shift ;;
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
if [ "$datasets_given" -eq 0 ] && [ -f "$project/build/datasets/manifest.csv" ]; then datasets="$project/build/datasets"; fi
if [ -n "$datasets" ]; then
  [ -f "$datasets/manifest.csv" ] || { echo "cross-test: --datasets $datasets has no manifest.csv (build the host's 'datasets' target)" >&2; exit 1; }
  datasets="$(cd "$datasets" && pwd)"
fi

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

if [ -n "$datasets" ]; then
  step "datasets $datasets (controller_test runs on the target)"
else
  step "no host datasets: controller_test is not built (see --datasets)"
fi

step "configure $build"
cmake -S "$project" -B "$build" \
  -DCMAKE_TOOLCHAIN_FILE="$here/aarch64-linux-gnu.cmake" \
  -DPRESCIENT_ARM64_SYSROOT="$sysroot" \
  -DCMAKE_BUILD_TYPE=Release \
  -DPRESCIENT_HOST_TOOLS=OFF \
  -DPRESCIENT_BENCHMARKS=OFF \
  -DPRESCIENT_TESTS=ON \
  -DPRESCIENT_HOST_DATASETS_DIR="$datasets"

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
