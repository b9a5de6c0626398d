#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Installs every Debian 12 package graft needs to build, test, benchmark and run its examples.
# Idempotent: checks first and installs only what is missing (then it needs root or sudo).
set -euo pipefail

packages=(
  cmake g++ ninja-build ccache tar gzip
  libcgal-dev libcgal-demo          # CGAL 5.5; libcgal-demo ships the sample meshes (data.tar.gz)
  libeigen3-dev libboost-graph-dev libtbb-dev libgmp-dev libmpfr-dev
  libgtest-dev libbenchmark-dev
  libcli11-dev nlohmann-json3-dev libstb-dev
  clang libclang-rt-14-dev          # the fuzz targets (libFuzzer, AddressSanitizer, UBSan)
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages are installed"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
sudo=()
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then sudo=(sudo); else
    echo "install-deps: these packages are missing and I am not root: ${missing[*]}" >&2
    echo "install-deps: run this script as root (or install them yourself)" >&2
    exit 1
  fi
fi
export DEBIAN_FRONTEND=noninteractive
"${sudo[@]}" apt-get update -qq
"${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install-deps: done"
