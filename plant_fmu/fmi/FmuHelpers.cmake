# Reusable FMU build helpers over plant_fmu/fmi/ (included by plant_fmu/CMakeLists.txt;
# CMake functions are global, so controller/ can call them too).
#
#   fmu_generate_variables(TABLE vars.toml PREFIX dir/Name OUT_HEADER var)
#       -> dir/Name_fmi2.xml, dir/Name_fmi3.xml and the C header dir/<header name>.h;
#          sets ${var}_HEADER, ${var}_FMI2, ${var}_FMI3 and target ${Name}_variables.
#   fmu_add_fmu(NAME FiveBar FMI 2|3 MODEL_LIB lib MODEL_DESCRIPTION md.xml
#               OUTPUT path.fmu [SOURCES files...] [SOURCES_AS file path ...] [DOCS files...]
#               [LICENSES NAME=file...])
#       -> a shared object of the layer's objects + the model library, exporting only
#          fmi2*/fmi3* (version script; static libraries hidden by --exclude-libs,ALL), packed with
#          plant_fmu/tools/pack_fmu.py into a staging FMU (build/fmu/stage/); from its sources/
#          alone plant_fmu/tools/build_from_sources.py compiles the other platforms' binaries
#          (FMU_CROSS_PLATFORMS_FMI2/3: win64 / x86_64-windows, aarch64-linux), and the final
#          FMU holds them all (documentation/index.html, documentation/licenses/: the FMI
#          headers' + LICENSES).
set(FMU_FMI_DIR ${CMAKE_CURRENT_LIST_DIR})
set(FMU_TOOLS_DIR ${CMAKE_CURRENT_LIST_DIR}/../tools)
# FMU_CROSS=OFF: native binaries only (the sanitizer and fuzzing trees, which test the native ones)
option(FMU_CROSS "also build the win64 and aarch64 Linux binaries of every FMU" ON)
if(FMU_CROSS)
  set(FMU_CROSS_PLATFORMS_FMI2 win64)
  set(FMU_CROSS_PLATFORMS_FMI3 x86_64-windows aarch64-linux)
  find_program(FMU_MINGW_CC x86_64-w64-mingw32-gcc REQUIRED)
  find_program(FMU_AARCH64_CC aarch64-linux-gnu-gcc REQUIRED)
else()
  set(FMU_CROSS_PLATFORMS_FMI2)
  set(FMU_CROSS_PLATFORMS_FMI3)
endif()

function(fmu_generate_variables)
  cmake_parse_arguments(G "" "TABLE;NAME;HEADER;OUTDIR;VAR" "" ${ARGN})
  set(h ${G_OUTDIR}/${G_HEADER})
  set(x2 ${G_OUTDIR}/${G_NAME}_fmi2.xml)
  set(x3 ${G_OUTDIR}/${G_NAME}_fmi3.xml)
  add_custom_command(
    OUTPUT ${h} ${x2} ${x3}
    COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${CMAKE_SOURCE_DIR}
            ${Python3_EXECUTABLE} ${FMU_TOOLS_DIR}/fmu_modeldesc.py ${G_TABLE}
            --params ${FIVEBAR_PARAMS_FILE} --fmi2 ${x2} --fmi3 ${x3} --header ${h}
    DEPENDS ${G_TABLE} ${FMU_TOOLS_DIR}/fmu_modeldesc.py ${FIVEBAR_PARAMS_FILE}
    COMMENT "Generating ${G_NAME} model descriptions and ${G_HEADER}")
  add_custom_target(${G_NAME}_variables DEPENDS ${h} ${x2} ${x3})
  set(${G_VAR}_HEADER ${h} PARENT_SCOPE)
  set(${G_VAR}_FMI2 ${x2} PARENT_SCOPE)
  set(${G_VAR}_FMI3 ${x3} PARENT_SCOPE)
endfunction()

function(fmu_add_fmu)
  cmake_parse_arguments(F "" "NAME;FMI;MODEL_LIB;MODEL_DESCRIPTION;OUTPUT" "SOURCES;SOURCES_AS;DOCS;LICENSES" ${ARGN})
  if(F_FMI STREQUAL "2")
    set(layer fmu_fmi2)
    set(platform linux64)
  else()
    set(layer fmu_fmi3)
    set(platform x86_64-linux)
  endif()
  set(tgt ${F_NAME}_fmi${F_FMI})
  add_library(${tgt} SHARED $<TARGET_OBJECTS:${layer}_obj>)
  set_target_properties(${tgt} PROPERTIES OUTPUT_NAME ${F_NAME} PREFIX ""
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fmu/${tgt}
    C_VISIBILITY_PRESET hidden LINK_DEPENDS ${FMU_FMI_DIR}/exports.map)
  target_link_libraries(${tgt} PRIVATE fmu_model_api ${F_MODEL_LIB} m)
  target_link_options(${tgt} PRIVATE -Wl,--exclude-libs,ALL
    -Wl,--version-script=${FMU_FMI_DIR}/exports.map -Wl,--no-undefined)
  set(srcargs)
  foreach(s ${F_SOURCES})
    list(APPEND srcargs --source ${s})
  endforeach()
  set(srcfiles)
  list(LENGTH F_SOURCES_AS n_as)
  if(n_as GREATER 0)
    math(EXPR last "${n_as} - 1")
    foreach(i RANGE 0 ${last} 2)
      math(EXPR j "${i} + 1")
      list(GET F_SOURCES_AS ${i} f)
      list(GET F_SOURCES_AS ${j} n)
      list(APPEND srcargs --source-as ${f} ${n})
      list(APPEND srcfiles ${f})
    endforeach()
  endif()
  foreach(d ${F_DOCS})
    list(APPEND srcargs --doc ${d})
  endforeach()
  set(licfiles)
  foreach(l ${F_LICENSES})
    list(APPEND srcargs --license ${l})
    string(REGEX REPLACE "^[^=]*=" "" lf ${l})
    list(APPEND licfiles ${lf})
  endforeach()
  set(packargs --model-description ${F_MODEL_DESCRIPTION} --binary $<TARGET_FILE:${tgt}>
      --platform ${platform} --identifier ${F_NAME} ${srcargs})
  set(deps ${tgt} ${F_MODEL_DESCRIPTION} ${F_SOURCES} ${srcfiles} ${F_DOCS} ${licfiles}
      ${FMU_TOOLS_DIR}/pack_fmu.py ${FMU_TOOLS_DIR}/fmu_docs.py)
  # the native FMU with sources/, from which the other platforms' binaries are compiled
  set(stage ${CMAKE_BINARY_DIR}/fmu/stage/${tgt}.fmu)
  add_custom_command(OUTPUT ${stage}
    COMMAND ${Python3_EXECUTABLE} ${FMU_TOOLS_DIR}/pack_fmu.py --out ${stage} ${packargs}
    DEPENDS ${deps} COMMENT "Packing ${stage}")
  set(extra)
  set(extradeps)
  foreach(p ${FMU_CROSS_PLATFORMS_FMI${F_FMI}})
    if(p MATCHES "windows|win64")
      set(bin ${CMAKE_BINARY_DIR}/fmu/${tgt}/${p}/${F_NAME}.dll)
    else()
      set(bin ${CMAKE_BINARY_DIR}/fmu/${tgt}/${p}/${F_NAME}.so)
    endif()
    add_custom_command(OUTPUT ${bin}
      COMMAND ${Python3_EXECUTABLE} ${FMU_TOOLS_DIR}/build_from_sources.py --fmu ${stage}
              --platform ${p} --out ${bin}
      DEPENDS ${stage} ${FMU_TOOLS_DIR}/build_from_sources.py
      COMMENT "Compiling the ${p} binary of ${F_NAME} (FMI ${F_FMI}) from its sources/")
    list(APPEND extra --extra-binary ${p} ${bin})
    list(APPEND extradeps ${bin})
  endforeach()
  add_custom_command(
    OUTPUT ${F_OUTPUT}
    COMMAND ${Python3_EXECUTABLE} ${FMU_TOOLS_DIR}/pack_fmu.py --out ${F_OUTPUT} ${packargs} ${extra}
    DEPENDS ${deps} ${extradeps}
    COMMENT "Packing ${F_OUTPUT}")
  add_custom_target(${tgt}_fmu ALL DEPENDS ${F_OUTPUT})
endfunction()
