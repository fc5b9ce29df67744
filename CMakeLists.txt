cmake_minimum_required(VERSION 3.25)
project(fivebar C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra -Werror)

find_package(Python3 3.11 REQUIRED COMPONENTS Interpreter)
enable_testing()

# The one parameter file -> a C header of defaults (never typed twice).
set(FIVEBAR_PARAMS_FILE ${CMAKE_SOURCE_DIR}/fivebar_params/fivebar.toml)
set(FIVEBAR_GENERATED_DIR ${CMAKE_BINARY_DIR}/generated)
add_custom_command(
  OUTPUT ${FIVEBAR_GENERATED_DIR}/fivebar_params_default.h
  COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${CMAKE_SOURCE_DIR}
          ${Python3_EXECUTABLE} -m fivebar_params c-header
          ${FIVEBAR_GENERATED_DIR}/fivebar_params_default.h --params ${FIVEBAR_PARAMS_FILE}
  DEPENDS ${FIVEBAR_PARAMS_FILE} ${CMAKE_SOURCE_DIR}/fivebar_params/__init__.py
  COMMENT "Generating C parameter defaults from fivebar.toml")
add_custom_target(fivebar_params_header DEPENDS ${FIVEBAR_GENERATED_DIR}/fivebar_params_default.h)

foreach(dir mechanics plant_fmu controller reliability)
  if(EXISTS ${CMAKE_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
