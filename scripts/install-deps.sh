#!/usr/bin/env bash
# Installs the Debian packages quadcrust needs; a no-op when all are present.
set -euo pipefail

PACKAGES=(
  cmake g++ make pkg-config
  libtbb-dev libeigen3-dev libpcl-dev libpng-dev libopenvdb-dev
  libopenmesh-dev libsuitesparse-dev coinor-libipopt-dev
  libcli11-dev nlohmann-json3-dev libgtest-dev
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then
    SUDO="sudo"
  else
    echo "install-deps: not root and no sudo; run as root: apt-get install -y --no-install-recommends ${missing[*]}" >&2
    exit 1
  fi
fi
$SUDO apt-get update
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
