# CMake toolchain: aarch64 Linux with Debian's cross compilers; libraries the build links
# (libzip, libxml2 and their dependencies) from the arm64 sysroot FIVEBAR_ARM64_SYSROOT that
# tools/cross/arm64_sysroot.sh unpacks (Debian's arm64 packages, extracted, not installed).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_FIND_ROOT_PATH ${FIVEBAR_ARM64_SYSROOT} /usr/aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
# (pkg-config: the caller sets PKG_CONFIG_LIBDIR and PKG_CONFIG_SYSROOT_DIR to the sysroot)
# the sysroot's libraries need each other (libxml2 -> libicu, libzip -> libssl) at link time
set(CMAKE_EXE_LINKER_FLAGS_INIT
  "-Wl,-rpath-link,${FIVEBAR_ARM64_SYSROOT}/usr/lib/aarch64-linux-gnu -Wl,-rpath-link,${FIVEBAR_ARM64_SYSROOT}/lib/aarch64-linux-gnu")
