#!/usr/bin/env bash
# The arm64 libraries fivebar-bench links (libzip, libxml2, toml++ and what they need), from
# Debian's arm64 packages of the archive apt already uses, extracted (dpkg-deb -x, not
# installed) into DEST/sysroot; a no-op once DEST/.stamp exists.
# Usage: tools/cross/arm64_sysroot.sh DEST
# apt's lists and cache are private to DEST (tools/private_apt.sh).
set -euo pipefail
PKGS=(libzip-dev libzip4 libxml2-dev libxml2 libicu72 liblzma5 zlib1g libbz2-1.0 libssl3
      libzstd1 libtomlplusplus-dev)
DEST=$(mkdir -p "$1" && cd "$1" && pwd)
STAMP=$DEST/.stamp
[ -f "$STAMP" ] && exit 0

. "$(dirname "$0")/../private_apt.sh"
rm -rf "$DEST/debs" "$DEST/sysroot"
mkdir -p "$DEST/debs" "$DEST/sysroot"
private_apt "$DEST" "deb [arch=arm64]"
APT+=(-o Dir::State::status=/dev/null -o APT::Architecture=arm64 -o APT::Architectures::=arm64)
echo "arm64 sysroot: fetching ${PKGS[*]} (arm64) from $APT_ARCHIVE"
apt-get -qq "${APT[@]}" update
(cd "$DEST/debs" && apt-get -qq "${APT[@]}" download "${PKGS[@]}")
for d in "$DEST"/debs/*.deb; do dpkg-deb -x "$d" "$DEST/sysroot"; done
rm -rf "$DEST/apt" "$DEST/debs"
touch "$STAMP"
