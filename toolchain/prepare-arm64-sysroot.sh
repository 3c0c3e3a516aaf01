#!/usr/bin/env bash
# Prepares an arm64 (aarch64) sysroot of the target libraries the runtime may
# link: FCL and its dependencies (libccd, octomap), libsodium (the link's MAC)
# plus Eigen's headers.
#
#   toolchain/prepare-arm64-sysroot.sh [--force] <dir>
#
# Why not `apt-get install libfcl-dev:arm64`: next to the amd64 package it
# fails (liboctomap-dev ships an architecture-specific config file under
# /usr/share/octomap, which clashes between the two architectures). Instead the
# arm64 .debs are downloaded and unpacked with `dpkg -x` into <dir>.
#
# The host's apt/dpkg configuration is NOT changed: no `dpkg --add-architecture`.
# The arm64 package index is fetched into a private apt state folder
# (<dir>/.apt) with the host's own sources list, so amd64 installs are not
# affected and the script also works as a non-root user.
#
# Idempotent: when <dir>/.prepared lists exactly the wanted packages and every
# file it needs is present, nothing is downloaded (no network needed). --force
# re-downloads. Unpacking goes to a temporary folder first and is moved into
# place only when complete, so an interrupted run leaves nothing half-written.
#
# The C library, libstdc++ and the loader come from the cross toolchain
# (g++-aarch64-linux-gnu installs them under /usr/aarch64-linux-gnu).
set -euo pipefail

usage() { echo "usage: $0 [--force] <sysroot dir>" >&2; exit 2; }

force=0
dir=""
while [ $# -gt 0 ]; do
  case "$1" in
    --force) force=1 ;;
    -h|--help) usage ;;
    -*) echo "prepare-arm64-sysroot: unknown option '$1'" >&2; usage ;;
    *) [ -z "$dir" ] || usage; dir="$1" ;;
  esac
  shift
done
[ -n "$dir" ] || usage

# Target packages. libfcl0.7 needs libccd2 and liboctomap1.9 at run time; the
# -dev packages carry the headers and CMake package files (fcl-config.cmake,
# ccd-config.cmake, octomap-config.cmake). libeigen3-dev is architecture
# independent; it is unpacked here so find_package(Eigen3) resolves inside the
# sysroot like everything else.
PACKAGES=(
  libfcl-dev:arm64 libfcl0.7:arm64
  libccd-dev:arm64 libccd2:arm64
  liboctomap-dev:arm64 liboctomap1.9:arm64
  libsodium-dev:arm64 libsodium23:arm64
  libeigen3-dev
)
# Files whose presence proves the sysroot is usable.
REQUIRED_FILES=(
  usr/lib/aarch64-linux-gnu/cmake/fcl/fcl-config.cmake
  usr/lib/aarch64-linux-gnu/libfcl.so.0.7
  usr/lib/aarch64-linux-gnu/ccd/ccd-config.cmake
  usr/lib/aarch64-linux-gnu/libccd.so.2
  usr/share/octomap/octomap-config.cmake
  usr/lib/aarch64-linux-gnu/liboctomap.so.1.9
  usr/lib/aarch64-linux-gnu/liboctomath.so.1.9
  usr/include/fcl/fcl.h
  usr/include/ccd/ccd.h
  usr/include/sodium.h
  usr/lib/aarch64-linux-gnu/libsodium.so
  usr/lib/aarch64-linux-gnu/libsodium.so.23
  usr/share/eigen3/cmake/Eigen3Config.cmake
  usr/include/eigen3/Eigen/Core
)

mkdir -p "$dir"
dir="$(cd "$dir" && pwd)"
stamp="$dir/.prepared"
# The format of the stamp: bump the fixup level when the post-processing
# below changes, so older sysroots are rebuilt.
wanted="packages: ${PACKAGES[*]}; fixups: 1"

complete() {
  [ -f "$stamp" ] || return 1
  [ "$(head -n 1 "$stamp")" = "$wanted" ] || return 1
  local f
  for f in "${REQUIRED_FILES[@]}"; do
    [ -e "$dir/$f" ] || return 1
  done
  return 0
}

if [ "$force" -eq 0 ] && complete; then
  echo "prepare-arm64-sysroot: $dir is up to date ($(sed -n 2p "$stamp"))"
  exit 0
fi

for tool in apt-get dpkg-deb; do
  command -v "$tool" >/dev/null || { echo "prepare-arm64-sysroot: '$tool' not found (Debian host required)" >&2; exit 1; }
done

# Private apt state: arm64 package lists only, the host's sources.
apt_dir="$dir/.apt"
mkdir -p "$apt_dir/lists/partial" "$apt_dir/cache/archives/partial"
APT_OPTS=(
  -o "Dir::State::Lists=$apt_dir/lists"
  -o "Dir::Cache=$apt_dir/cache"
  -o "Dir::Cache::pkgcache=$apt_dir/cache/pkgcache.bin"
  -o "Dir::Cache::srcpkgcache=$apt_dir/cache/srcpkgcache.bin"
  -o "APT::Architecture=arm64"
  -o "APT::Architectures::=arm64"
  -o "Debug::NoLocking=1"
)
if [ "$(id -u)" -eq 0 ]; then
  # The private folders are not readable by apt's '_apt' sandbox user.
  APT_OPTS+=(-o "APT::Sandbox::User=root")
fi

echo "prepare-arm64-sysroot: fetching the arm64 package index into $apt_dir"
if ! apt-get -qq "${APT_OPTS[@]}" update; then
  echo "prepare-arm64-sysroot: apt-get update (arm64 index) failed: check network and /etc/apt/sources.list*" >&2
  exit 1
fi

work="$(mktemp -d "$dir/.work.XXXXXX")"
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/debs" "$work/root"

echo "prepare-arm64-sysroot: downloading ${PACKAGES[*]}"
if ! (cd "$work/debs" && apt-get -qq "${APT_OPTS[@]}" download "${PACKAGES[@]}"); then
  echo "prepare-arm64-sysroot: apt-get download failed for one of: ${PACKAGES[*]}" >&2
  exit 1
fi

versions=()
for deb in "$work"/debs/*.deb; do
  dpkg-deb -x "$deb" "$work/root"
  versions+=("$(dpkg-deb -f "$deb" Package Version Architecture | tr '\n' ' ' | sed 's/Package: //; s/ Version: /=/; s/ Architecture: /:/; s/ $//')")
done

for f in "${REQUIRED_FILES[@]}"; do
  if [ ! -e "$work/root/$f" ]; then
    echo "prepare-arm64-sysroot: unpacked packages lack $f (package contents changed?)" >&2
    exit 1
  fi
done

# Fixup: a package's exported CMake targets may name a system library by the
# absolute path it had on Debian's arm64 build machine (libccd's
# ccd-targets-none.cmake links "/usr/lib/aarch64-linux-gnu/libm.so"). On this
# host that path does not exist (the cross libc lives in /usr/aarch64-linux-gnu),
# and CMake does not re-root imported paths, so the link step fails. Name such
# libraries by their plain name instead ("m"); the cross linker finds them.
while IFS= read -r -d '' f; do
  if grep -q '/usr/lib/aarch64-linux-gnu/lib[A-Za-z0-9_+-]*\.so' "$f"; then
    sed -i 's#/usr/lib/aarch64-linux-gnu/lib\([A-Za-z0-9_+-]*\)\.so\([";]\)#\1\2#g' "$f"
  fi
done < <(find "$work/root" -name '*.cmake' -print0)

# Replace the previous contents (except the apt state) only now that the new
# tree is complete.
rm -f "$stamp"
find "$dir" -mindepth 1 -maxdepth 1 ! -name .apt ! -name "$(basename "$work")" -exec rm -rf {} +
mv "$work/root"/* "$dir"/
mkdir -p "$dir/debs"
mv "$work"/debs/*.deb "$dir/debs/"
{
  echo "$wanted"
  echo "${versions[*]}"
} > "$stamp.tmp"
mv "$stamp.tmp" "$stamp"
echo "prepare-arm64-sysroot: ready: $dir (${versions[*]})"
