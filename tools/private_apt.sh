# Sourced by the build's fetch scripts: apt on a private list for the archive apt already uses.
#   private_apt DEST "deb-src" | "deb [arch=arm64]"
# writes DEST/apt/sources.list with one entry for that archive (this release, main) and
# sets APT to the apt-get options that keep lists, cache and lock private to DEST, so the
# system's apt set-up is left untouched; apt checks the files against the signed index.
private_apt() {
  local dest=$1 kind=$2 uri suite opts
  uri=$(grep -hsE '^URIs:' /etc/apt/sources.list.d/*.sources | head -1 | awk '{print $2}')
  [ -n "$uri" ] || uri=$(grep -hsE '^deb +(\[[^]]*\] +)?http' /etc/apt/sources.list | head -1 \
                          | sed -E 's/^deb +(\[[^]]*\] +)?//' | awk '{print $1}')
  [ -n "$uri" ] || { echo "$(basename "$0"): no Debian archive found in /etc/apt" >&2; return 1; }
  suite=$(. /etc/os-release && echo "$VERSION_CODENAME")
  rm -rf "$dest/apt"
  mkdir -p "$dest/apt/lists/partial" "$dest/apt/cache/archives/partial"
  # "deb [arch=arm64]" -> "deb [arch=arm64 signed-by=...]"; "deb-src" -> "deb-src [signed-by=...]"
  opts="signed-by=/usr/share/keyrings/debian-archive-keyring.gpg"
  case $kind in
    *\]) echo "${kind%]} $opts] $uri $suite main" ;;
    *) echo "$kind [$opts] $uri $suite main" ;;
  esac > "$dest/apt/sources.list"
  APT=(-o Dir::Etc::SourceList="$dest/apt/sources.list" -o Dir::Etc::SourceParts=/nonexistent
       -o Dir::State::Lists="$dest/apt/lists" -o Dir::Cache="$dest/apt/cache" -o Debug::NoLocking=1)
  [ "$(id -u)" -eq 0 ] && APT+=(-o APT::Sandbox::User=root)   # root: no _apt sandbox for DEST
  APT_ARCHIVE="$uri ($suite)"
}
