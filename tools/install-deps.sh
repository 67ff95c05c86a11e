#!/usr/bin/env bash
# Installs drumsim's build and test dependencies from Debian 12 packages.
# Idempotent: skips apt entirely when every package is already installed.
set -euo pipefail
pkgs=(build-essential cmake pkg-config libbullet-dev libosmesa6-dev
      libpng-dev libgtest-dev libtomlplusplus-dev nlohmann-json3-dev libcli11-dev
      python3-matplotlib
      liggghts)  # the LIGGGHTS backend's engine; pulls in mpi-default-bin (mpirun, Open MPI)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO=sudo
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -q
  $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi
