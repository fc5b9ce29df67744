# The reusable FMI layers over fmu_model.h (static, PIC, hidden visibility).
#   fmu_fmi2: FMI 2.0 Co-Simulation;  fmu_fmi3: FMI 3.0 Co-Simulation.
# A model library defines `const fmu_model_desc FMU_MODEL` (see fmu_model.h) and links
# `fmu_model_api` for the include paths.
add_library(fmu_model_api INTERFACE)
target_include_directories(fmu_model_api INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}
  ${FMI_HEADERS_DIR})

foreach(v 2 3)
  if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fmi${v}.c)
    continue()
  endif()
  # objects (what fmu_add_fmu links: -Wl,--exclude-libs,ALL would hide an archive's fmi* too)
  add_library(fmu_fmi${v}_obj OBJECT fmi${v}.c fmu_layer.c)
  target_link_libraries(fmu_fmi${v}_obj PUBLIC fmu_model_api)
  set_target_properties(fmu_fmi${v}_obj PROPERTIES C_VISIBILITY_PRESET hidden POSITION_INDEPENDENT_CODE ON)
  # the same as a static library, for drivers and tests that link a model in-process
  add_library(fmu_fmi${v} STATIC $<TARGET_OBJECTS:fmu_fmi${v}_obj>)
  target_link_libraries(fmu_fmi${v} PUBLIC fmu_model_api m)
endforeach()

# Unit test of String variables in both layers (a tiny in-process model), under valgrind when
# available so that the layer's copies are checked for leaks and invalid accesses (not in the
# sanitizer tree: ASan and valgrind cannot run together).
if(TARGET fmu_fmi2 AND TARGET fmu_fmi3)
  add_executable(test_fmu_layer_strings tests/test_strings.c)
  target_link_libraries(test_fmu_layer_strings PRIVATE fmu_fmi2 fmu_fmi3)
  find_program(FMU_VALGRIND valgrind)
  if(FMU_VALGRIND AND NOT RELIABILITY_SANITIZED)
    add_test(NAME plant_fmu_layer_strings COMMAND ${FMU_VALGRIND} --quiet --leak-check=full
      --errors-for-leak-kinds=definite,indirect,possible --error-exitcode=1
      $<TARGET_FILE:test_fmu_layer_strings>)
  else()
    add_test(NAME plant_fmu_layer_strings COMMAND test_fmu_layer_strings)
  endif()
endif()
