#!/usr/bin/env bash
# The arm64 libraries fivebar-bench links (libzip, libxml2, toml++ and what they need), from
# Debian's arm64 packages of the archive apt already uses, extracted (dpkg-deb -x, not
# installed) into DEST/sysroot; a no-op once DEST/.stamp exists.
# Usage: tools/cross/arm64_sysroot.sh DEST
# apt's lists and cache are private to DEST (-o Dir::...), the system's apt set-up is untouched.
set -euo pipefail
PKGS=(libzip-dev libzip4 libxml2-dev libxml2 libicu72 liblzma5 zlib1g libbz2-1.0 libssl3
      libzstd1 libtomlplusplus-dev)
DEST=$(mkdir -p "$1" && cd "$1" && pwd)
STAMP=$DEST/.stamp
[ -f "$STAMP" ] && exit 0

uri=$(grep -hsE '^URIs:' /etc/apt/sources.list.d/*.sources | head -1 | awk '{print $2}')
[ -n "$uri" ] || uri=$(grep -hsE '^deb +(\[[^]]*\] +)?http' /etc/apt/sources.list | head -1 \
                        | sed -E 's/^deb +(\[[^]]*\] +)?//' | awk '{print $1}')
[ -n "$uri" ] || { echo "arm64_sysroot: no Debian archive found in /etc/apt" >&2; exit 1; }
suite=$(. /etc/os-release && echo "$VERSION_CODENAME")

rm -rf "$DEST/apt" "$DEST/debs" "$DEST/sysroot"
mkdir -p "$DEST/apt/lists/partial" "$DEST/apt/cache/archives/partial" "$DEST/debs" "$DEST/sysroot"
echo "deb [arch=arm64 signed-by=/usr/share/keyrings/debian-archive-keyring.gpg] $uri $suite main" \
  > "$DEST/apt/sources.list"
APT=(-o Dir::Etc::SourceList="$DEST/apt/sources.list" -o Dir::Etc::SourceParts=/nonexistent
     -o Dir::State::Lists="$DEST/apt/lists" -o Dir::Cache="$DEST/apt/cache" -o Debug::NoLocking=1
     -o Dir::State::status=/dev/null -o APT::Architecture=arm64 -o APT::Architectures::=arm64)
[ "$(id -u)" -eq 0 ] && APT+=(-o APT::Sandbox::User=root)   # root: no _apt sandbox for DEST
echo "arm64 sysroot: fetching ${PKGS[*]} (arm64) from $uri ($suite)"
apt-get -qq "${APT[@]}" update
(cd "$DEST/debs" && apt-get -qq "${APT[@]}" download "${PKGS[@]}")
for d in "$DEST"/debs/*.deb; do dpkg-deb -x "$d" "$DEST/sysroot"; done
rm -rf "$DEST/apt" "$DEST/debs"
touch "$STAMP"
