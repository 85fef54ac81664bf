#!/usr/bin/env bash
# Installs the Debian 12 packages Terron needs (run as root). Idempotent.
#
# libvtk9-dev is only used by the tests that read our VTK files back with
# VTK's own reader; Debian's paraview package conflicts with it (through
# python3-vtk9), so where paraview is installed it is left out and those
# tests are skipped: terron itself never links VTK.
set -euo pipefail
packages=(build-essential cmake pkg-config libopenmpi-dev openmpi-bin libeigen3-dev libcgal-dev libgmp-dev libmpfr-dev
  libassimp-dev libfcl-dev libhdf5-dev libtomlplusplus-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev python3-matplotlib python3-numpy)
if dpkg-query -W -f='${Status}' paraview 2>/dev/null | grep -q "install ok installed"; then
  echo "install_deps: paraview is installed; skipping libvtk9-dev (VTK read-back tests will be skipped)" >&2
else
  packages+=(libvtk9-dev)
fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update
  # --no-install-recommends: recommended packages would drag in paraview,
  # which would make apt remove libvtk9-dev (docs/model.md).
  apt-get install -y --no-install-recommends "${missing[@]}"
fi
