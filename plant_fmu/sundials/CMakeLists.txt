# SUNDIALS 6.4.1 for the FMUs, compiled from the Debian source package's files (fetch_sources.sh
# unpacks it once into build/sundials/src): only what the plant links (ARKODE ERKStep, IDA, serial
# N_Vector, dense/band matrix, dense linear solver, Newton solver, core), with the hand-written
# configuration headers of include/sundials/. The same files go into the FMUs' sources/ and are
# compiled there by every cross target (plant_fmu/tools/build_from_sources.py).
# other build trees of the same checkout (build/asan, build/fuzz) reuse build/sundials
set(FMU_SUNDIALS_CACHE ${CMAKE_BINARY_DIR}/sundials CACHE PATH
  "where fetch_sources.sh unpacks Debian's SUNDIALS source package (once)")
set(SUNDIALS_SRC_ROOT ${FMU_SUNDIALS_CACHE}/src)
execute_process(COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fetch_sources.sh ${FMU_SUNDIALS_CACHE}
  RESULT_VARIABLE fetch_rc)
if(NOT fetch_rc EQUAL 0)
  message(FATAL_ERROR "plant_fmu/sundials/fetch_sources.sh failed (${fetch_rc}): no SUNDIALS sources")
endif()

# Every SUNDIALS file the FMUs use, relative to the source package (ONE list: sources and headers).
set(FMU_SUNDIALS_FILES
  src/sundials/sundials_band.c src/sundials/sundials_context.c src/sundials/sundials_dense.c
  src/sundials/sundials_futils.c src/sundials/sundials_linearsolver.c src/sundials/sundials_logger.c
  src/sundials/sundials_math.c src/sundials/sundials_matrix.c src/sundials/sundials_memory.c
  src/sundials/sundials_nonlinearsolver.c src/sundials/sundials_nvector.c
  src/sundials/sundials_nvector_senswrapper.c src/sundials/sundials_version.c
  src/ida/ida.c src/ida/ida_ic.c src/ida/ida_io.c src/ida/ida_ls.c src/ida/ida_nls.c
  src/arkode/arkode.c src/arkode/arkode_adapt.c src/arkode/arkode_butcher.c
  src/arkode/arkode_butcher_erk.c src/arkode/arkode_erkstep.c src/arkode/arkode_erkstep_io.c
  src/arkode/arkode_interp.c src/arkode/arkode_io.c src/arkode/arkode_root.c
  src/nvector/serial/nvector_serial.c src/sunmatrix/dense/sunmatrix_dense.c
  src/sunmatrix/band/sunmatrix_band.c src/sunlinsol/dense/sunlinsol_dense.c
  src/sunnonlinsol/newton/sunnonlinsol_newton.c
  src/arkode/arkode_adapt_impl.h src/arkode/arkode_butcher_erk.def src/arkode/arkode_erkstep_impl.h
  src/arkode/arkode_impl.h src/arkode/arkode_interp_impl.h src/arkode/arkode_root_impl.h
  src/ida/ida_impl.h src/ida/ida_ls_impl.h src/sundials/sundials_context_impl.h
  src/sundials/sundials_debug.h src/sundials/sundials_hashmap.h src/sundials/sundials_logger_impl.h
  src/sundials/sundials_utils.h
  include/arkode/arkode.h include/arkode/arkode_butcher.h include/arkode/arkode_butcher_dirk.h
  include/arkode/arkode_butcher_erk.h include/arkode/arkode_erkstep.h include/ida/ida.h
  include/ida/ida_ls.h include/nvector/nvector_serial.h include/sundials/sundials_band.h
  include/sundials/sundials_context.h include/sundials/sundials_dense.h
  include/sundials/sundials_direct.h include/sundials/sundials_futils.h
  include/sundials/sundials_iterative.h include/sundials/sundials_linearsolver.h
  include/sundials/sundials_logger.h include/sundials/sundials_math.h
  include/sundials/sundials_matrix.h include/sundials/sundials_memory.h
  include/sundials/sundials_nonlinearsolver.h include/sundials/sundials_nvector.h
  include/sundials/sundials_nvector_senswrapper.h include/sundials/sundials_profiler.h
  include/sundials/sundials_types.h include/sundials/sundials_version.h
  include/sunlinsol/sunlinsol_dense.h include/sunmatrix/sunmatrix_band.h
  include/sunmatrix/sunmatrix_dense.h include/sunmatrix/sunmatrix_sparse.h
  include/sunnonlinsol/sunnonlinsol_newton.h)
set(SUNDIALS_CONFIG_HEADERS ${CMAKE_CURRENT_SOURCE_DIR}/include/sundials/sundials_config.h
  ${CMAKE_CURRENT_SOURCE_DIR}/include/sundials/sundials_export.h)
# SUNDIALS' BSD-3 licence (for documentation/licenses/ and sources/)
set(SUNDIALS_LICENSE_FILE ${SUNDIALS_SRC_ROOT}/LICENSE CACHE INTERNAL "")

# (file, path inside sources/) pairs for fmu_add_fmu SOURCES_AS: public headers keep their
# include path under sources/,
# the .c files and private headers go flat into sources/sundials_src/ (quoted includes resolve
# from the including file's folder), the configuration headers into sources/sundials/
set(args)
set(csrc)
foreach(f ${FMU_SUNDIALS_FILES})
  if(f MATCHES "^include/(.*)$")
    list(APPEND args ${SUNDIALS_SRC_ROOT}/${f} ${CMAKE_MATCH_1})
  else()
    get_filename_component(n ${f} NAME)
    list(APPEND args ${SUNDIALS_SRC_ROOT}/${f} sundials_src/${n})
    if(f MATCHES "\\.c$")
      list(APPEND csrc ${SUNDIALS_SRC_ROOT}/${f})
    endif()
  endif()
endforeach()
foreach(h ${SUNDIALS_CONFIG_HEADERS})
  get_filename_component(n ${h} NAME)
  list(APPEND args ${h} sundials/${n})
endforeach()
list(APPEND args ${SUNDIALS_LICENSE_FILE} sundials_src/LICENSE)
set(FMU_SUNDIALS_SOURCES_AS ${args} CACHE INTERNAL "file, path in sources/ pairs of SUNDIALS. files")

# the native static library (the same files and configuration as in sources/)
add_library(fmu_sundials STATIC ${csrc})
target_include_directories(fmu_sundials SYSTEM BEFORE PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  ${SUNDIALS_SRC_ROOT}/include)
target_include_directories(fmu_sundials PRIVATE ${SUNDIALS_SRC_ROOT}/src/sundials)
# third-party code: compiled as shipped, its own warnings are not this project's
target_compile_options(fmu_sundials PRIVATE -w)
target_link_libraries(fmu_sundials PUBLIC m)
set_target_properties(fmu_sundials PROPERTIES C_VISIBILITY_PRESET hidden)
