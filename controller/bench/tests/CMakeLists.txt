add_executable(test_bench_units test_bench_units.c)
target_link_libraries(test_bench_units PRIVATE fivebar_bench_core)
target_compile_definitions(test_bench_units PRIVATE BENCH_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/..")
add_test(NAME bench_units COMMAND test_bench_units)
