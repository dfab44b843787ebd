#!/usr/bin/env bash
# Installs the Debian 12 packages sdslam needs (only those missing). Run as root or with sudo.
set -euo pipefail
PKGS=(
  build-essential cmake pkg-config
  libeigen3-dev libceres-dev
  libopencv-dev
  libcgal-dev libosmesa6-dev libgl-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev nlohmann-json3-dev libyaml-cpp-dev
  python3-numpy python3-opencv python3-yaml python3-matplotlib
  slurm-wlm munge
)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#PKGS[@]} packages present"
  exit 0
fi
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
echo "install_deps: installing ${missing[*]}"
$SUDO apt-get update -q
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
