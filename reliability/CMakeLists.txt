# Reliability: FMI call-sequence drivers (ctest; under ASan+UBSan in build/asan, under
# valgrind in the normal tree) and, with -DRELIABILITY_FUZZ=ON and clang, libFuzzer harnesses.
option(RELIABILITY_SANITIZED "this tree is built with -fsanitize (no valgrind runs)" OFF)
option(RELIABILITY_FUZZ "build the libFuzzer harnesses (clang only)" OFF)
# the controller FMU's resources/ folder (trajectory.csv), made by controller/CMakeLists.txt
set(RELIABILITY_CONTROLLER_RESOURCES ${CMAKE_BINARY_DIR}/controller/resources/)

set(REL_FMI_HEADERS ${FMI_HEADERS_DIR} ${CMAKE_SOURCE_DIR}/plant_fmu/fmi)
set(FB_SO2 ${CMAKE_BINARY_DIR}/fmu/FiveBar_fmi2/FiveBar.so)
set(FB_SO3 ${CMAKE_BINARY_DIR}/fmu/FiveBar_fmi3/FiveBar.so)
set(FBC_SO ${CMAKE_BINARY_DIR}/fmu/FiveBarController_fmi2/FiveBarController.so)
find_program(VALGRIND valgrind)
set(REL_VALGRIND ${VALGRIND} --quiet --leak-check=full --errors-for-leak-kinds=definite,indirect,possible
    --error-exitcode=1)

if(TARGET FiveBar_variables AND TARGET FiveBarController_variables)
  add_executable(fmi2_sequence drivers/fmi2_sequence.c)
  add_dependencies(fmi2_sequence FiveBar_variables FiveBarController_variables FiveBar_fmi2
                   FiveBarController_fmi2)
  target_include_directories(fmi2_sequence PRIVATE ${REL_FMI_HEADERS}
    ${CMAKE_BINARY_DIR}/generated/plant_fmu ${CMAKE_BINARY_DIR}/generated/controller_fmu)
  target_link_libraries(fmi2_sequence PRIVATE ${CMAKE_DL_LIBS} m)
  add_test(NAME reliability_fmi2_plant_sequence COMMAND fmi2_sequence plant ${FB_SO2} 2000)
  add_test(NAME reliability_fmi2_controller_sequence COMMAND fmi2_sequence controller ${FBC_SO}
           ${RELIABILITY_CONTROLLER_RESOURCES} 2000)
  if(VALGRIND AND NOT RELIABILITY_SANITIZED)
    add_test(NAME reliability_fmi2_plant_valgrind COMMAND ${REL_VALGRIND}
             $<TARGET_FILE:fmi2_sequence> plant ${FB_SO2} 1000)
    add_test(NAME reliability_fmi2_controller_valgrind COMMAND ${REL_VALGRIND}
             $<TARGET_FILE:fmi2_sequence> controller ${FBC_SO} ${RELIABILITY_CONTROLLER_RESOURCES} 1000)
  endif()
endif()

if(TARGET FiveBar_fmi3)
  add_executable(fmi3_sequence drivers/fmi3_sequence.c)
  add_dependencies(fmi3_sequence FiveBar_variables FiveBar_fmi3)
  target_include_directories(fmi3_sequence PRIVATE ${REL_FMI_HEADERS} ${CMAKE_BINARY_DIR}/generated/plant_fmu)
  target_link_libraries(fmi3_sequence PRIVATE ${CMAKE_DL_LIBS} m)
  add_test(NAME reliability_fmi3_plant_sequence COMMAND fmi3_sequence ${FB_SO3} 2000)
  if(VALGRIND AND NOT RELIABILITY_SANITIZED)
    add_test(NAME reliability_fmi3_plant_valgrind COMMAND ${REL_VALGRIND}
             $<TARGET_FILE:fmi3_sequence> ${FB_SO3} 1000)
  endif()
endif()

if(RELIABILITY_FUZZ AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/CMakeLists.txt)
  add_subdirectory(fuzz)
endif()

# Fault-injection stand-in for the plant binary (reliability/fault_fmu/fault_shim.c); the
# tests pack it with the real plant into a copy of FiveBar.fmu.
if(TARGET FiveBar_variables)
  add_library(fivebar_fault_shim SHARED fault_fmu/fault_shim.c)
  add_dependencies(fivebar_fault_shim FiveBar_variables)
  target_include_directories(fivebar_fault_shim PRIVATE ${REL_FMI_HEADERS} ${CMAKE_BINARY_DIR}/generated/plant_fmu)
  target_link_libraries(fivebar_fault_shim PRIVATE ${CMAKE_DL_LIBS} m)
  set_target_properties(fivebar_fault_shim PROPERTIES OUTPUT_NAME FiveBar PREFIX ""
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/reliability/fault_fmu C_VISIBILITY_PRESET hidden)
endif()
