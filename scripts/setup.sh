#!/usr/bin/env bash
# Installs everything mimic needs to build and test, from Debian's packages only.
# Idempotent: when every package is already present it makes no apt call at all.
set -euo pipefail

packages=(
  clang-19 clang-tools-19 clang-format-19 clang-tidy-19 lld-19 ninja-build cmake
  libeigen3-dev libbullet-dev libbullet-extras-dev libbox2d-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libhdf5-dev nlohmann-json3-dev libcli11-dev libcairo2-dev ffmpeg zlib1g-dev libzip-dev
  protobuf-compiler libprotobuf-dev
  python3
)

cmake_ok() {
  command -v cmake >/dev/null 2>&1 || return 1
  local v; v=$(cmake --version | awk 'NR==1{print $3}')
  [ "$(printf '%s\n3.28\n' "$v" | sort -V | head -n1)" = "3.28" ]
}

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ] && cmake_ok; then
  echo "setup: everything is installed"
  exit 0
fi

SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"

# cmake >= 3.28 comes from bookworm-backports. Reuse the mirror the machine already uses for the
# main Debian suites (deb822 file), so no registry host is written into this repository.
backports_list=/etc/apt/sources.list.d/mimic-bookworm-backports.sources
if ! grep -rqs "bookworm-backports" /etc/apt/sources.list /etc/apt/sources.list.d/; then
  src=""
  for f in /etc/apt/sources.list.d/*.sources; do
    [ -f "$f" ] || continue
    if grep -Eq '^Suites:.*\bbookworm\b' "$f"; then src=$f; break; fi
  done
  [ -n "$src" ] || { echo "setup: no deb822 source with the bookworm suite in /etc/apt/sources.list.d" >&2; exit 2; }
  uri=$(awk '/^Suites:.*bookworm( |$)/{found=1} /^URIs:/{u=$2} /^$/{if(found&&u!=""){print u; exit} found=0; u=""} END{if(found&&u!="")print u}' "$src" | head -n1)
  # Fall back to the first URIs line of a stanza that names the bookworm suite.
  [ -n "$uri" ] || uri=$(awk '/^URIs:/{print $2; exit}' "$src")
  keyring=$(awk '/^Signed-By:/{print $2; exit}' "$src")
  {
    echo "Types: deb"
    echo "URIs: $uri"
    echo "Suites: bookworm-backports"
    echo "Components: main"
    [ -n "$keyring" ] && echo "Signed-By: $keyring"
  } | $SUDO tee "$backports_list" >/dev/null
  echo "setup: added bookworm-backports from $uri"
fi

export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
if ! cmake_ok; then
  $SUDO apt-get install -y -qq --no-install-recommends -t bookworm-backports cmake cmake-data >/dev/null
fi
cmake_ok || { echo "setup: cmake >= 3.28 could not be installed" >&2; exit 2; }
echo "setup: done ($(cmake --version | head -n1), $(clang++-19 --version | head -n1))"
