#!/usr/bin/env bash
# The SUNDIALS sources that Debian packages (libsundials-dev), from Debian's source package,
# unpacked with Debian's patches into DEST/src; a no-op once DEST/.stamp-VERSION exists.
# Usage: plant_fmu/sundials/fetch_sources.sh DEST
# The deb-src entry names the archive apt already uses (from /etc/apt); apt's lists and cache
# for it are private to DEST (-o Dir::...), so the system's apt set-up is left untouched.
# apt checks the files against the archive's signed index, as for any package.
set -euo pipefail
VERSION=6.4.1+dfsg1-3
DEST=$(mkdir -p "$1" && cd "$1" && pwd)
STAMP=$DEST/.stamp-$VERSION
[ -f "$STAMP" ] && exit 0

# the archive apt uses for bookworm main (deb822 sources or a one-line sources.list)
uri=$(grep -hsE '^URIs:' /etc/apt/sources.list.d/*.sources | head -1 | awk '{print $2}')
[ -n "$uri" ] || uri=$(grep -hsE '^deb +(\[[^]]*\] +)?http' /etc/apt/sources.list | head -1 \
                        | sed -E 's/^deb +(\[[^]]*\] +)?//' | awk '{print $1}')
[ -n "$uri" ] || { echo "fetch_sources: no Debian archive found in /etc/apt" >&2; exit 1; }
suite=$(. /etc/os-release && echo "$VERSION_CODENAME")

rm -rf "$DEST/apt" "$DEST/src" "$DEST/dl"
mkdir -p "$DEST/apt/lists/partial" "$DEST/apt/cache/archives/partial" "$DEST/dl"
echo "deb-src [signed-by=/usr/share/keyrings/debian-archive-keyring.gpg] $uri $suite main" \
  > "$DEST/apt/sources.list"
APT=(-o Dir::Etc::SourceList="$DEST/apt/sources.list" -o Dir::Etc::SourceParts=/nonexistent
     -o Dir::State::Lists="$DEST/apt/lists" -o Dir::Cache="$DEST/apt/cache" -o Debug::NoLocking=1)
[ "$(id -u)" -eq 0 ] && APT+=(-o APT::Sandbox::User=root)   # root: no _apt sandbox for DEST
echo "sundials: fetching the Debian source package sundials=$VERSION from $uri ($suite)"
apt-get -qq "${APT[@]}" update
(cd "$DEST/dl" && apt-get -qq "${APT[@]}" source --download-only "sundials=$VERSION")
dpkg-source --no-check -x "$DEST/dl/sundials_$VERSION.dsc" "$DEST/src" >/dev/null
rm -rf "$DEST/apt"
touch "$STAMP"
