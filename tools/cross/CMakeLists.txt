# fivebar-bench for aarch64 Linux (lab benches on ARM boards): the same project configured in
# build/aarch64 with Debian's cross compilers (aarch64-linux.cmake) against an arm64 sysroot
# of the bench's libraries (arm64_sysroot.sh, once per build tree); only the target
# fivebar-bench is built, copied to build/bin/aarch64-linux/fivebar-bench (build_aarch64_bench.sh).
find_program(FIVEBAR_AARCH64_CXX aarch64-linux-gnu-g++ REQUIRED)
# always run: the sub-build decides what is out of date (nothing: a few seconds)
add_custom_target(aarch64_bench ALL
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/build_aarch64_bench.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}
          ${CMAKE_BUILD_TYPE} ${Python3_EXECUTABLE} ${FMU_SUNDIALS_CACHE}
          ${CMAKE_BINARY_DIR}/bin/aarch64-linux/fivebar-bench
  COMMENT "fivebar-bench for aarch64 Linux (build/aarch64, logs in build/arm64/)")
