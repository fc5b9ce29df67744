# The reusable FMI layers over fmu_model.h (static, PIC, hidden visibility).
#   fmu_fmi2: FMI 2.0 Co-Simulation;  fmu_fmi3: FMI 3.0 Co-Simulation.
# A model library defines `const fmu_model_desc FMU_MODEL` (see fmu_model.h) and links
# `fmu_model_api` for the include paths.
add_library(fmu_model_api INTERFACE)
target_include_directories(fmu_model_api INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}
  ${CMAKE_CURRENT_SOURCE_DIR}/headers)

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
