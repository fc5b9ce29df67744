#!/usr/bin/env bash
# Installs the Debian packages the build needs, only those missing.
# Usage: tools/setup_system.sh   (idempotent; a no-op when all are present)
set -euo pipefail
PACKAGES=(build-essential cmake pkg-config libsundials-dev libzip-dev libxml2-dev valgrind
          clang libclang-rt-14-dev iproute2 libtomlplusplus-dev g++
          # SUNDIALS' sources (apt-get source, dpkg-source) and the other platforms' FMU binaries:
          # win64 (MinGW-w64, run by wine64) and aarch64 Linux (run by qemu-user)
          dpkg-dev xz-utils gcc-mingw-w64-x86-64 wine64 gcc-aarch64-linux-gnu g++-aarch64-linux-gnu
          libc6-dev-arm64-cross
          qemu-user)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
echo "setup: installing Debian packages: ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "setup: need root (or sudo) to install: ${missing[*]}" >&2; exit 1; }
  SUDO=sudo
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get -o DPkg::Lock::Timeout=600 update -qq
$SUDO apt-get -o DPkg::Lock::Timeout=600 install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
# Not installed here (no project dependency): the third-party FMI tools built outside the
# repository to check the FMUs (plant_fmu/README.md, "Known limits per tool") also need
# libxerces-c-dev (OMSimulator 2.1.3) and libminizip-dev (fmusim).
