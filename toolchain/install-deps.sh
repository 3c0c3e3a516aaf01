#!/usr/bin/env bash
# Installs every Debian 12 package the project needs (build, tests, target build).
# Idempotent: packages already present are left alone; apt-get update runs only
# when something is missing.
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config git ccache
  libeigen3-dev libccd-dev libfcl-dev liburdfdom-dev liburdfdom-headers-dev libtinyxml-dev
  libsodium-dev
  libgtest-dev libbenchmark-dev
  liborocos-kdl-dev libkdl-parser-dev
  valgrind
  libmujoco-dev
  clang-14 libclang-rt-14-dev
  qemu-user g++-aarch64-linux-gnu
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

if [ "${#missing[@]}" -gt 0 ]; then
  echo "install-deps: installing ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "install-deps: all ${#PACKAGES[@]} packages present"
fi
