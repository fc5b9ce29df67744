#!/usr/bin/env bash
# The SUNDIALS sources that Debian packages (libsundials-dev), from Debian's source package,
# unpacked with Debian's patches into DEST/src; a no-op once DEST/.stamp-VERSION exists.
# Usage: plant_fmu/sundials/fetch_sources.sh DEST
# The deb-src entry names the archive apt already uses, on private lists (tools/private_apt.sh).
set -euo pipefail
VERSION=6.4.1+dfsg1-3
DEST=$(mkdir -p "$1" && cd "$1" && pwd)
STAMP=$DEST/.stamp-$VERSION
[ -f "$STAMP" ] && exit 0

. "$(dirname "$0")/../../tools/private_apt.sh"
rm -rf "$DEST/src" "$DEST/dl"
mkdir -p "$DEST/dl"
private_apt "$DEST" "deb-src"
echo "sundials: fetching the Debian source package sundials=$VERSION from $APT_ARCHIVE"
apt-get -qq "${APT[@]}" update
(cd "$DEST/dl" && apt-get -qq "${APT[@]}" source --download-only "sundials=$VERSION")
dpkg-source --no-check -x "$DEST/dl/sundials_$VERSION.dsc" "$DEST/src" >/dev/null
rm -rf "$DEST/apt"
touch "$STAMP"
