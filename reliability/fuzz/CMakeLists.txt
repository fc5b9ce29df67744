# libFuzzer harnesses (clang; configured by `make fuzz-build` with -fsanitize=fuzzer-no-link,
# address,undefined for the whole tree, so the parsers' own code is instrumented).
enable_language(CXX)  # the config reader is C++ (toml++): link with the C++ driver
foreach(t fuzz_trajectory fuzz_bench_config fuzz_modeldesc fuzz_fmu_zip)
  add_executable(${t} ${t}.c)
  target_link_options(${t} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
target_link_libraries(fuzz_trajectory PRIVATE fivebar_controller_static)
target_link_libraries(fuzz_bench_config PRIVATE fivebar_bench_core)
set_target_properties(fuzz_bench_config PROPERTIES LINKER_LANGUAGE CXX)
find_package(PkgConfig REQUIRED)
pkg_check_modules(REL_ZIP REQUIRED IMPORTED_TARGET libzip)
pkg_check_modules(REL_XML REQUIRED IMPORTED_TARGET libxml-2.0)
# backend_fmu.c is compiled inside the harnesses: its include paths and libraries
foreach(t fuzz_modeldesc fuzz_fmu_zip)
  target_include_directories(${t} PRIVATE ${CMAKE_SOURCE_DIR}/controller/bench/include
    ${FMI_HEADERS_DIR})
  target_link_libraries(${t} PRIVATE fivebar_controller_static PkgConfig::REL_ZIP
    PkgConfig::REL_XML ${CMAKE_DL_LIBS} m)
endforeach()
