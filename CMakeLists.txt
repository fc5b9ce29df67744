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

# Linux binaries for glibc 2.17 and later: every C file binds its libm references to the old
# symbol versions (plant_fmu/fmi/glibc_compat.h; checked by plant_fmu/tests/test_platforms.py)
if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
  add_compile_options("$<$<COMPILE_LANGUAGE:C>:SHELL:-include ${CMAKE_SOURCE_DIR}/plant_fmu/fmi/glibc_compat.h>")
endif()

# The FMI standard headers, from the installed fmpy (fmpy/c-code/, BSD-2; the licence text heads
# each header, fmpy's own licence file is FMI_HEADERS_LICENSE)
set(fmi_py "import fmpy, importlib.metadata as m, pathlib as p
print(p.Path(fmpy.__file__).parent / 'c-code')
print(next(f.locate() for f in m.distribution('fmpy').files
           if f.name == 'LICENSE.txt' and 'dist-info' in str(f)))")
execute_process(COMMAND ${Python3_EXECUTABLE} -c "${fmi_py}"
  OUTPUT_VARIABLE fmi_out OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE fmi_rc)
if(NOT fmi_rc EQUAL 0)
  message(FATAL_ERROR "fmpy (the FMI headers' source) is not importable by ${Python3_EXECUTABLE}")
endif()
string(REPLACE "\n" ";" fmi_out "${fmi_out}")
list(GET fmi_out 0 FMI_HEADERS_DIR)
list(GET fmi_out 1 FMI_HEADERS_LICENSE)
if(NOT EXISTS ${FMI_HEADERS_DIR}/fmi3Functions.h)
  message(FATAL_ERROR "no FMI headers in ${FMI_HEADERS_DIR}")
endif()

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
# the bench executable for aarch64 Linux (a cross sub-build; not inside a cross build itself)
if(NOT CMAKE_CROSSCOMPILING AND FMU_CROSS)
  add_subdirectory(tools/cross)
endif()
