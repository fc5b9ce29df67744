# Five-bar mechanics shared by the plant FMU and the controller (libc + libm only).
add_library(fivebar_mechanics STATIC src/fivebar_mechanics.c)
add_dependencies(fivebar_mechanics fivebar_params_header)
target_include_directories(fivebar_mechanics
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${FIVEBAR_GENERATED_DIR})
target_link_libraries(fivebar_mechanics PUBLIC m)

add_executable(test_mechanics tests/test_mechanics.c)
target_link_libraries(test_mechanics PRIVATE fivebar_mechanics)
add_test(NAME mechanics COMMAND test_mechanics)
