# Plant FMU: one model (model/, fivebar_plant.h lists its parts) on SUNDIALS IDA and ARKODE, two FMUs
# (build/fmu/FiveBar.fmu FMI 2.0 CS, build/fmu/FiveBar-fmi3.fmu FMI 3.0 CS).
add_subdirectory(fmi)
include(fmi/FmuHelpers.cmake)

# SUNDIALS IDA and ARKODE (ERKStep), static; each archive holds the same core, serial N_Vector
# and dense objects, the linker takes them once
find_library(SUNDIALS_IDA_STATIC NAMES libsundials_ida.a REQUIRED)
find_library(SUNDIALS_ARKODE_STATIC NAMES libsundials_arkode.a REQUIRED)
find_path(SUNDIALS_INCLUDE_DIR ida/ida.h REQUIRED)

set(FB_GEN ${CMAKE_BINARY_DIR}/generated/plant_fmu)
fmu_generate_variables(TABLE ${CMAKE_CURRENT_SOURCE_DIR}/model/variables.toml NAME FiveBar
  HEADER fivebar_variables.h OUTDIR ${FB_GEN} VAR FB)

# the model's C sources (equations, integrators, variables/state): the one list to extend
set(FB_MODEL_C model/fivebar_equations.c model/fivebar_ida.c model/fivebar_erk.c
  model/fivebar_model.c model/small_dense_ls.c)
set(FB_MODEL_H model/fivebar_equations.h model/fivebar_plant.h model/fivebar_model.h
  model/small_dense_ls.h)
add_library(fivebar_plant_model STATIC ${FB_MODEL_C})
# sin and cos of one angle in one libm call (sincos): the compiler merges them only when they
# need not set errno (the arguments are finite angles); speed only, the results are the same
if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(model/fivebar_equations.c PROPERTIES COMPILE_OPTIONS -fno-math-errno)
endif()
add_dependencies(fivebar_plant_model FiveBar_variables)
target_include_directories(fivebar_plant_model PUBLIC model ${FB_GEN} PRIVATE ${SUNDIALS_INCLUDE_DIR})
target_link_libraries(fivebar_plant_model PUBLIC fmu_model_api fivebar_mechanics ${SUNDIALS_IDA_STATIC} ${SUNDIALS_ARKODE_STATIC} m)
set_target_properties(fivebar_plant_model PROPERTIES C_VISIBILITY_PRESET hidden)

list(TRANSFORM FB_MODEL_C PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/ OUTPUT_VARIABLE FB_MODEL_SOURCES)
list(TRANSFORM FB_MODEL_H PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/ OUTPUT_VARIABLE FB_MODEL_HEADERS)
list(APPEND FB_MODEL_SOURCES ${FB_MODEL_HEADERS})
# what goes into sources/ of both FMUs (builds with SUNDIALS 6 IDA + ARKODE installed)
set(FB_SOURCES
  ${FB_MODEL_SOURCES}
  ${FB_HEADER}
  ${CMAKE_SOURCE_DIR}/mechanics/src/fivebar_mechanics.c
  ${CMAKE_SOURCE_DIR}/mechanics/include/fivebar_mechanics.h
  ${FIVEBAR_GENERATED_DIR}/fivebar_params_default.h
  ${CMAKE_CURRENT_SOURCE_DIR}/fmi/fmu_model.h ${CMAKE_CURRENT_SOURCE_DIR}/fmi/fmu_layer.h
  ${CMAKE_CURRENT_SOURCE_DIR}/fmi/fmu_layer.c ${CMAKE_CURRENT_SOURCE_DIR}/fmi/headers/LICENSE.txt)
set(FB_DOCS ${CMAKE_CURRENT_SOURCE_DIR}/README.md)

fmu_add_fmu(NAME FiveBar FMI 2 MODEL_LIB fivebar_plant_model MODEL_DESCRIPTION ${FB_FMI2}
  OUTPUT ${CMAKE_BINARY_DIR}/fmu/FiveBar.fmu
  SOURCES ${FB_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/fmi/fmi2.c
          ${CMAKE_CURRENT_SOURCE_DIR}/fmi/headers/fmi2Functions.h
          ${CMAKE_CURRENT_SOURCE_DIR}/fmi/headers/fmi2FunctionTypes.h
          ${CMAKE_CURRENT_SOURCE_DIR}/fmi/headers/fmi2TypesPlatform.h
  DOCS ${FB_DOCS})
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fmi/fmi3.c)
  fmu_add_fmu(NAME FiveBar FMI 3 MODEL_LIB fivebar_plant_model MODEL_DESCRIPTION ${FB_FMI3}
    OUTPUT ${CMAKE_BINARY_DIR}/fmu/FiveBar-fmi3.fmu
    SOURCES ${FB_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/fmi/fmi3.c
            ${CMAKE_CURRENT_SOURCE_DIR}/fmi/headers/fmi3Functions.h
            ${CMAKE_CURRENT_SOURCE_DIR}/fmi/headers/fmi3FunctionTypes.h
            ${CMAKE_CURRENT_SOURCE_DIR}/fmi/headers/fmi3PlatformTypes.h
    DOCS ${FB_DOCS})
endif()

# ---- benchmark drivers and C tests ----------------------------------------------------
add_executable(fivebar_fmu_driver bench/fmu_driver.c)
add_dependencies(fivebar_fmu_driver FiveBar_variables)
target_include_directories(fivebar_fmu_driver PRIVATE ${FB_GEN} fmi fmi/headers)
target_link_libraries(fivebar_fmu_driver PRIVATE ${CMAKE_DL_LIBS} m)

add_executable(fmu_stress tests/fmu_stress.c)
add_dependencies(fmu_stress FiveBar_variables)
target_include_directories(fmu_stress PRIVATE ${FB_GEN} fmi fmi/headers)
find_package(Threads REQUIRED)
target_link_libraries(fmu_stress PRIVATE ${CMAKE_DL_LIBS} Threads::Threads m)
set(FB_SO2 ${CMAKE_BINARY_DIR}/fmu/FiveBar_fmi2/FiveBar.so)
add_test(NAME plant_fmu_threads COMMAND fmu_stress ${FB_SO2} threads)
find_program(VALGRIND valgrind)
if(VALGRIND)
  # 1000 instantiate/free cycles (with error paths) and no leak, no invalid access
  add_test(NAME plant_fmu_cycles_valgrind COMMAND ${VALGRIND} --quiet --leak-check=full
    --errors-for-leak-kinds=definite,indirect,possible --error-exitcode=1
    $<TARGET_FILE:fmu_stress> ${FB_SO2} cycles 1000)
else()
  message(WARNING "valgrind not found: plant_fmu_cycles_valgrind runs without leak checking")
  add_test(NAME plant_fmu_cycles_valgrind COMMAND fmu_stress ${FB_SO2} cycles 1000)
endif()

add_executable(fivebar_residual_bench bench/residual_bench.c)
target_link_libraries(fivebar_residual_bench PRIVATE fivebar_plant_model fmu_fmi2)

add_executable(test_plant_model tests/test_model.c)
target_include_directories(test_plant_model PRIVATE ${SUNDIALS_INCLUDE_DIR})
target_link_libraries(test_plant_model PRIVATE fivebar_plant_model fmu_fmi2)
add_test(NAME plant_fmu_model COMMAND test_plant_model)
