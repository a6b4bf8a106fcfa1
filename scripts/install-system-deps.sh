#!/usr/bin/env bash
# The one list of Debian packages baxter2048 needs. Idempotent: installs only what is missing.
set -euo pipefail
PKGS=(
  build-essential cmake pkg-config
  libeigen3-dev libopencv-dev liborocos-kdl-dev liburdfdom-dev
  libmujoco-dev libosmesa6-dev libgtest-dev fonts-clear-sans
)
missing=()
for p in "${PKGS[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-system-deps: all ${#PKGS[@]} Debian packages present"
  exit 0
fi
echo "install-system-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
