#!/usr/bin/env bash
# Builds fivebar-bench for aarch64 Linux in a sub-build (called by tools/cross/CMakeLists.txt).
# Usage: build_aarch64_bench.sh SOURCE_DIR BUILD_DIR BUILD_TYPE PYTHON SUNDIALS_CACHE OUT
# The sysroot (arm64_sysroot.sh) and the sub-build live in BUILD_DIR/arm64 and BUILD_DIR/aarch64;
# their output goes to BUILD_DIR/arm64/*.log (shown on failure).
set -euo pipefail
SRC=$1 BUILD=$2 TYPE=$3 PY=$4 SUNDIALS=$5 OUT=$6
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$BUILD/arm64 SUB=$BUILD/aarch64 SYSROOT=$BUILD/arm64/sysroot
"$HERE/arm64_sysroot.sh" "$ROOT"
run() {  # run "$@" with its output in a log, shown when it fails
  local log=$1; shift
  "$@" > "$log" 2>&1 || { cat "$log" >&2; echo "aarch64 bench: failed, see $log" >&2; exit 1; }
}
run "$ROOT/configure.log" env \
  PKG_CONFIG_LIBDIR="$SYSROOT/usr/lib/aarch64-linux-gnu/pkgconfig:$SYSROOT/usr/share/pkgconfig" \
  PKG_CONFIG_SYSROOT_DIR="$SYSROOT" \
  cmake -S "$SRC" -B "$SUB" -DCMAKE_TOOLCHAIN_FILE="$HERE/aarch64-linux.cmake" \
  -DFIVEBAR_ARM64_SYSROOT="$SYSROOT" -DCMAKE_BUILD_TYPE="$TYPE" -DFMU_CROSS=OFF \
  -DFMU_SUNDIALS_CACHE="$SUNDIALS" -DPython3_EXECUTABLE="$PY"
run "$ROOT/build.log" cmake --build "$SUB" --target fivebar-bench
mkdir -p "$(dirname "$OUT")"
cmp -s "$SUB/bin/fivebar-bench" "$OUT" 2>/dev/null || cp "$SUB/bin/fivebar-bench" "$OUT"
