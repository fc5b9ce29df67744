# Bench runtime: fivebar-bench (fmu / cia402 backends). One small C++ unit parses the TOML config.
enable_language(CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
pkg_check_modules(LIBXML2 REQUIRED IMPORTED_TARGET libxml-2.0)
find_package(Threads REQUIRED)

add_library(fivebar_bench_core STATIC
  src/bench_config.cpp src/bench_format.cpp src/bench_rt.c src/bench_log.c src/can_udp.c src/can_socketcan.c
  src/can_classify.c src/cia402.c src/backend_cia402.c src/backend_fmu.c src/bench_faults.c src/bench_signals.c
  src/bench_bus.c)
target_include_directories(fivebar_bench_core
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${FMI_HEADERS_DIR})
target_link_libraries(fivebar_bench_core PUBLIC fivebar_controller_static PkgConfig::LIBZIP
  PkgConfig::LIBXML2 Threads::Threads ${CMAKE_DL_LIBS} m)

add_executable(fivebar-bench src/main.c)
target_link_libraries(fivebar-bench PRIVATE fivebar_bench_core)
set_target_properties(fivebar-bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# test build: the same runtime with a SIGSEGV injectable at a trajectory time (FIVEBAR_BENCH_CRASH_AT),
# to test the fatal-signal path (tests/test_bench_failsafe.py); never installed or shipped
add_executable(fivebar-bench-crashtest src/main.c)
target_compile_definitions(fivebar-bench-crashtest PRIVATE BENCH_FAULT_INJECTION)
target_link_libraries(fivebar-bench-crashtest PRIVATE fivebar_bench_core)
set_target_properties(fivebar-bench-crashtest PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# benchmark of the log writer (make bench-runtime)
add_executable(bench_log_writer tools/bench_log_writer.c)
target_link_libraries(bench_log_writer PRIVATE fivebar_bench_core)
set_target_properties(bench_log_writer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tests/CMakeLists.txt)
  add_subdirectory(tests)
endif()
