# Plant FMU: one model (model/, fivebar_plant.h lists its parts) on SUNDIALS IDA and ARKODE, two FMUs
# (build/fmu/FiveBar.fmu FMI 2.0 CS, build/fmu/FiveBar-fmi3.fmu FMI 3.0 CS).
add_subdirectory(fmi)
include(fmi/FmuHelpers.cmake)

# SUNDIALS IDA and ARKODE (ERKStep), static, from the Debian source package's files
# (target fmu_sundials; FMU_SUNDIALS_SOURCES_AS puts the same files into sources/)
add_subdirectory(sundials)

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
target_include_directories(fivebar_plant_model PUBLIC model ${FB_GEN})
target_link_libraries(fivebar_plant_model PUBLIC fmu_model_api fivebar_mechanics fmu_sundials m)
set_target_properties(fivebar_plant_model PROPERTIES C_VISIBILITY_PRESET hidden)

list(TRANSFORM FB_MODEL_C PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/ OUTPUT_VARIABLE FB_MODEL_SOURCES)
list(TRANSFORM FB_MODEL_H PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/ OUTPUT_VARIABLE FB_MODEL_HEADERS)
list(APPEND FB_MODEL_SOURCES ${FB_MODEL_HEADERS})
# what goes into sources/ of both FMUs (with SUNDIALS' files: FMU_SUNDIALS_SOURCES_AS)
set(FB_SOURCES
  ${FB_MODEL_SOURCES}
  ${FB_HEADER}
  ${CMAKE_SOURCE_DIR}/mechanics/src/fivebar_mechanics.c
  ${CMAKE_SOURCE_DIR}/mechanics/include/fivebar_mechanics.h
  ${FIVEBAR_GENERATED_DIR}/fivebar_params_default.h
  ${CMAKE_CURRENT_SOURCE_DIR}/fmi/fmu_model.h ${CMAKE_CURRENT_SOURCE_DIR}/fmi/fmu_layer.h
  ${CMAKE_CURRENT_SOURCE_DIR}/fmi/fmu_layer.c ${CMAKE_CURRENT_SOURCE_DIR}/fmi/fmu_platform.h
  ${CMAKE_CURRENT_SOURCE_DIR}/fmi/glibc_compat.h)
set(FB_DOCS ${CMAKE_CURRENT_SOURCE_DIR}/README.md)
# SUNDIALS (BSD-3-Clause) is compiled in from the Debian source package: its own LICENSE file
set(FB_LICENSES SUNDIALS.txt=${SUNDIALS_LICENSE_FILE})

fmu_add_fmu(NAME FiveBar FMI 2 MODEL_LIB fivebar_plant_model MODEL_DESCRIPTION ${FB_FMI2}
  OUTPUT ${CMAKE_BINARY_DIR}/fmu/FiveBar.fmu
  SOURCES ${FB_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/fmi/fmi2.c
          ${FMI_HEADERS_DIR}/fmi2Functions.h
          ${FMI_HEADERS_DIR}/fmi2FunctionTypes.h
          ${FMI_HEADERS_DIR}/fmi2TypesPlatform.h
  SOURCES_AS ${FMU_SUNDIALS_SOURCES_AS}
  DOCS ${FB_DOCS} LICENSES ${FB_LICENSES})
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fmi/fmi3.c)
  fmu_add_fmu(NAME FiveBar FMI 3 MODEL_LIB fivebar_plant_model MODEL_DESCRIPTION ${FB_FMI3}
    OUTPUT ${CMAKE_BINARY_DIR}/fmu/FiveBar-fmi3.fmu
    SOURCES ${FB_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/fmi/fmi3.c
            ${FMI_HEADERS_DIR}/fmi3Functions.h
            ${FMI_HEADERS_DIR}/fmi3FunctionTypes.h
            ${FMI_HEADERS_DIR}/fmi3PlatformTypes.h
    SOURCES_AS ${FMU_SUNDIALS_SOURCES_AS}
    DOCS ${FB_DOCS} LICENSES ${FB_LICENSES})
endif()

# ---- benchmark drivers and C tests ----------------------------------------------------
add_executable(fivebar_fmu_driver bench/fmu_driver.c)
add_dependencies(fivebar_fmu_driver FiveBar_variables)
target_include_directories(fivebar_fmu_driver PRIVATE ${FB_GEN} fmi ${FMI_HEADERS_DIR})
target_link_libraries(fivebar_fmu_driver PRIVATE ${CMAKE_DL_LIBS} m)

add_executable(fmu_stress tests/fmu_stress.c)
add_dependencies(fmu_stress FiveBar_variables)
target_include_directories(fmu_stress PRIVATE ${FB_GEN} fmi ${FMI_HEADERS_DIR})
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
target_link_libraries(test_plant_model PRIVATE fivebar_plant_model fmu_fmi2)
add_test(NAME plant_fmu_model COMMAND test_plant_model)

# ---- the platform driver: one C file, built for every shipped platform (test_platforms.py) --
add_executable(platform_driver tests/platform_driver.c)
add_dependencies(platform_driver FiveBar_variables FiveBarController_variables)
set(FBC_GEN_DIR ${CMAKE_BINARY_DIR}/generated/controller_fmu)
target_include_directories(platform_driver PRIVATE ${FB_GEN} ${FBC_GEN_DIR} fmi ${FMI_HEADERS_DIR})
target_link_libraries(platform_driver PRIVATE ${CMAKE_DL_LIBS} m)
set_target_properties(platform_driver PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
if(FMU_CROSS)
  # the generated headers as files too: a target name alone never re-runs these commands
  set(drv_src ${CMAKE_CURRENT_SOURCE_DIR}/tests/platform_driver.c)
  set(drv_flags -std=c11 -O2 -Wall -Wextra -Werror -I${FB_GEN} -I${FBC_GEN_DIR} -I${FMI_HEADERS_DIR}
    -I${CMAKE_CURRENT_SOURCE_DIR}/fmi)
  add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/bin/x86_64-windows/platform_driver.exe
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/bin/x86_64-windows
    COMMAND ${FMU_MINGW_CC} ${drv_flags} -D__USE_MINGW_ANSI_STDIO=1 -static ${drv_src}
            -o ${CMAKE_BINARY_DIR}/bin/x86_64-windows/platform_driver.exe
    DEPENDS ${drv_src} ${FB_HEADER} ${FBC_GEN_DIR}/controller_variables.h FiveBarController_variables
    COMMENT "Cross-compiling the win64 platform driver")
  add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/bin/aarch64-linux/platform_driver
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/bin/aarch64-linux
    COMMAND ${FMU_AARCH64_CC} ${drv_flags} ${drv_src} -o ${CMAKE_BINARY_DIR}/bin/aarch64-linux/platform_driver
            -ldl -lm
    DEPENDS ${drv_src} ${FB_HEADER} ${FBC_GEN_DIR}/controller_variables.h FiveBarController_variables
    COMMENT "Cross-compiling the aarch64 platform driver")
  add_custom_target(platform_drivers ALL DEPENDS ${CMAKE_BINARY_DIR}/bin/x86_64-windows/platform_driver.exe
    ${CMAKE_BINARY_DIR}/bin/aarch64-linux/platform_driver)
endif()
