# Controller library (libc + libm only): models, trajectory, multi-model CTC, supervisor.
# One object library, two products: a static archive (FMU, bench runtime) and the
# shared library of the Python binding in build/lib/.
add_library(fivebar_controller_obj OBJECT src/models.c src/trajectory.c src/controller.c
  src/mode_estimator.c)
target_include_directories(fivebar_controller_obj PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fivebar_controller_obj PUBLIC fivebar_mechanics)

add_library(fivebar_controller_static STATIC $<TARGET_OBJECTS:fivebar_controller_obj>)
target_include_directories(fivebar_controller_static PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fivebar_controller_static PUBLIC fivebar_mechanics m)

add_library(fivebar_controller SHARED $<TARGET_OBJECTS:fivebar_controller_obj>)
target_include_directories(fivebar_controller PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# the whole mechanics archive, so the binding can call fb_* (IGM, DGM, ...) too
target_link_libraries(fivebar_controller PRIVATE "$<LINK_LIBRARY:WHOLE_ARCHIVE,fivebar_mechanics>" m)
set_target_properties(fivebar_controller PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tests/CMakeLists.txt)
  add_subdirectory(tests)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()

# Benchmark of one control step (run by `make bench-controller`, not a test).
add_executable(bench_controller_step perf/bench_step.c)
target_link_libraries(bench_controller_step PRIVATE fivebar_controller_static)
set_target_properties(bench_controller_step PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# FiveBarController FMUs (FMI 2.0 CS and FMI 3.0 CS) on the plant's reusable FMI layer (plant_fmu/fmi/).
if(TARGET fmu_fmi2_obj)
  include(${CMAKE_SOURCE_DIR}/plant_fmu/fmi/FmuHelpers.cmake)
  set(FBC_GEN ${CMAKE_BINARY_DIR}/generated/controller_fmu)
  fmu_generate_variables(TABLE ${CMAKE_CURRENT_SOURCE_DIR}/fmu/variables.toml NAME FiveBarController
    HEADER controller_variables.h OUTDIR ${FBC_GEN} VAR FBC)
  add_library(fivebar_controller_fmu_model STATIC fmu/controller_model.c)
  add_dependencies(fivebar_controller_fmu_model FiveBarController_variables)
  target_include_directories(fivebar_controller_fmu_model PRIVATE ${FBC_GEN})
  target_link_libraries(fivebar_controller_fmu_model PUBLIC fmu_model_api fivebar_controller_static)
  set_target_properties(fivebar_controller_fmu_model PROPERTIES C_VISIBILITY_PRESET hidden)
  set(FBC_SOURCES
    ${CMAKE_CURRENT_SOURCE_DIR}/fmu/controller_model.c ${FBC_HEADER}
    ${CMAKE_CURRENT_SOURCE_DIR}/include/fivebar_controller.h
    ${CMAKE_CURRENT_SOURCE_DIR}/src/models.c ${CMAKE_CURRENT_SOURCE_DIR}/src/trajectory.c
    ${CMAKE_CURRENT_SOURCE_DIR}/src/controller.c ${CMAKE_CURRENT_SOURCE_DIR}/src/mode_estimator.c
    ${CMAKE_SOURCE_DIR}/mechanics/src/fivebar_mechanics.c
    ${CMAKE_SOURCE_DIR}/mechanics/include/fivebar_mechanics.h
    ${FIVEBAR_GENERATED_DIR}/fivebar_params_default.h
    ${CMAKE_SOURCE_DIR}/plant_fmu/fmi/fmu_model.h ${CMAKE_SOURCE_DIR}/plant_fmu/fmi/fmu_layer.h
    ${CMAKE_SOURCE_DIR}/plant_fmu/fmi/fmu_layer.c ${CMAKE_SOURCE_DIR}/plant_fmu/fmi/fmu_platform.h
    ${CMAKE_SOURCE_DIR}/plant_fmu/fmi/glibc_compat.h)
  # the same model library and variable table, behind the FMI 2.0 and the FMI 3.0 layers
  # (as plant_fmu/ builds FiveBar.fmu and FiveBar-fmi3.fmu); the packer has no resources,
  # add_resources.py then adds the default resources/trajectory.csv
  set(FBC_FMI2_SOURCES
    ${CMAKE_SOURCE_DIR}/plant_fmu/fmi/fmi2.c
    ${FMI_HEADERS_DIR}/fmi2Functions.h
    ${FMI_HEADERS_DIR}/fmi2FunctionTypes.h
    ${FMI_HEADERS_DIR}/fmi2TypesPlatform.h)
  set(FBC_FMI3_SOURCES
    ${CMAKE_SOURCE_DIR}/plant_fmu/fmi/fmi3.c
    ${FMI_HEADERS_DIR}/fmi3Functions.h
    ${FMI_HEADERS_DIR}/fmi3FunctionTypes.h
    ${FMI_HEADERS_DIR}/fmi3PlatformTypes.h)
  # default resources/trajectory.csv (a String parameter trajectory.file can name another)
  set(FBC_TRAJ ${CMAKE_BINARY_DIR}/controller/resources/trajectory.csv)
  add_custom_command(OUTPUT ${FBC_TRAJ}
    COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${CMAKE_SOURCE_DIR}
            FIVEBAR_CONTROLLER_LIB=$<TARGET_FILE:fivebar_controller>
            ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/fmu/default_trajectory.py ${FBC_TRAJ}
    DEPENDS fivebar_controller ${CMAKE_CURRENT_SOURCE_DIR}/fmu/default_trajectory.py
    COMMENT "Generating the controller FMU's default trajectory")
  add_custom_target(FiveBarController_trajectory DEPENDS ${FBC_TRAJ})
  foreach(v 2 3)
    if(NOT TARGET fmu_fmi${v}_obj)
      continue()
    endif()
    if(v EQUAL 2)
      set(out ${CMAKE_BINARY_DIR}/fmu/FiveBarController.fmu)
    else()
      set(out ${CMAKE_BINARY_DIR}/fmu/FiveBarController-fmi${v}.fmu)
    endif()
    set(nores ${CMAKE_BINARY_DIR}/controller/FiveBarController-fmi${v}-noresources.fmu)
    fmu_add_fmu(NAME FiveBarController FMI ${v} MODEL_LIB fivebar_controller_fmu_model
      MODEL_DESCRIPTION ${FBC_FMI${v}} OUTPUT ${nores}
      SOURCES ${FBC_SOURCES} ${FBC_FMI${v}_SOURCES} DOCS ${CMAKE_CURRENT_SOURCE_DIR}/README.md)
    # depend on the packing TARGETs, not on their output files: listing another target's
    # custom-command output would copy that rule here and run it twice in parallel
    add_custom_command(OUTPUT ${out}
      COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/fmu/add_resources.py
              ${nores} ${out} ${FBC_TRAJ}
      DEPENDS FiveBarController_fmi${v}_fmu FiveBarController_trajectory
              $<TARGET_FILE:FiveBarController_fmi${v}>
              ${CMAKE_CURRENT_SOURCE_DIR}/fmu/variables.toml ${CMAKE_CURRENT_SOURCE_DIR}/README.md
              ${CMAKE_CURRENT_SOURCE_DIR}/fmu/add_resources.py
      COMMENT "Packing ${out}")
    add_custom_target(FiveBarController_fmi${v}_fmu_packed ALL DEPENDS ${out})
  endforeach()
endif()
