#!/usr/bin/env bash
# Installs the Debian 12 packages sdslam needs (only those missing). Run as root or with sudo.
# libjs-three: `sdslam report` inlines it; chromium, chromium-driver, python3-selenium: the
# report's browser test; slurm-wlm, munge: the sweep's Slurm test.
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
  libjs-three chromium chromium-driver python3-selenium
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
