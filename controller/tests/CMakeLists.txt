# C unit tests of the controller library (ctest).
foreach(t test_models test_trajectory test_controller test_mode)
  add_executable(${t} ${t}.c test_util.c)
  target_link_libraries(${t} PRIVATE fivebar_controller_static)
  add_test(NAME controller_${t} COMMAND ${t})
endforeach()
