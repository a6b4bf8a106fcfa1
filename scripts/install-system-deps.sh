#!/usr/bin/env bash
# The one list of Debian packages baxter2048 needs, Python included: on a bare Debian 12 (git, make
# and ca-certificates only) `make test` needs nothing else. Idempotent: installs only what is missing.
set -euo pipefail
PKGS=(
  python3 python3-venv python3-dev
  build-essential cmake pkg-config
  libeigen3-dev libopencv-dev liborocos-kdl-dev liburdfdom-dev
  libmujoco-dev libosmesa6-dev libgtest-dev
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
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
timed="$(dirname "$0")/timed.sh"
"$timed" "install-system-deps: apt-get update" $SUDO apt-get update -qq
"$timed" --quiet "install-system-deps: apt-get install ${missing[*]}" \
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
