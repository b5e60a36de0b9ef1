#!/usr/bin/env bash
# Installs the Debian 12 packages hogel needs, only those missing (idempotent). Run as root, or
# with sudo available.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libembree-dev libopenimageio-dev libopenexr-dev libimath-dev libtiff-dev libpng-dev
  libtbb-dev libglm-dev libassimp-dev libmeshoptimizer-dev libtomlplusplus-dev nlohmann-json3-dev
  libcli11-dev
  libxxhash-dev libgtest-dev libbenchmark-dev
  libopenmpi-dev openmpi-bin slurm-wlm munge
  assimp-testmodels openimageio-tools chromium gnuplot-nox
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

as_root=()
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null; then
    as_root=(sudo)
  else
    echo "hogel: these packages are missing and you are not root: ${missing[*]}" >&2
    exit 1
  fi
fi
echo "hogel: installing ${missing[*]}" >&2
"${as_root[@]}" apt-get update -qq
DEBIAN_FRONTEND=noninteractive "${as_root[@]}" apt-get install -y -qq --no-install-recommends \
  "${missing[@]}" >/dev/null
