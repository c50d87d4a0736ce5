# SPDX-License-Identifier: BSD-3-Clause
# What the two shading-language mirrors (glsl/, osl/) share (docs/changing-the-method.md): the
# code both compile (lrp_shared.h) and lrp_mirror_constants, the program that writes their
# constants from the C++ (lrp_constants.h). lrp_assemble_mirror() runs both in the folder that
# calls it: the generated header, then cmake/assemble_sources.cmake pasting it and the shared
# code into that folder's sources.
add_executable(lrp_mirror_constants mirror_constants.cpp)
target_link_libraries(lrp_mirror_constants PRIVATE lrp::lrp)

set(LRP_MIRROR_DIR ${CMAKE_CURRENT_SOURCE_DIR} CACHE INTERNAL "")

# lrp_assemble_mirror(CPP out.cpp HEADER name.h SOURCES files... ASSEMBLE in=out... STRINGS fn=in...)
function(lrp_assemble_mirror)
  cmake_parse_arguments(A "" "CPP;HEADER" "SOURCES;ASSEMBLE;STRINGS;OUTPUTS" ${ARGN})
  set(constants ${CMAKE_CURRENT_BINARY_DIR}/lrp_constants.h)
  add_custom_command(OUTPUT ${constants}
                     COMMAND lrp_mirror_constants ${constants}
                     DEPENDS lrp_mirror_constants
                     COMMENT "Writing the mirrors' constants from the C++"
                     VERBATIM)
  string(REPLACE ";" "|" assemble "${A_ASSEMBLE}")
  string(REPLACE ";" "|" strings "${A_STRINGS}")
  add_custom_command(OUTPUT ${A_CPP} ${A_OUTPUTS}
                     COMMAND ${CMAKE_COMMAND} "-DINCLUDE_DIRS=${CMAKE_CURRENT_SOURCE_DIR}|${LRP_MIRROR_DIR}|${CMAKE_CURRENT_BINARY_DIR}"
                             "-DASSEMBLE=${assemble}" "-DSTRINGS=${strings}" -DHEADER=${A_HEADER} -DCPP=${A_CPP}
                             -P ${PROJECT_SOURCE_DIR}/cmake/assemble_sources.cmake
                     DEPENDS ${constants} ${LRP_MIRROR_DIR}/lrp_shared.h ${A_SOURCES}
                             ${PROJECT_SOURCE_DIR}/cmake/assemble_sources.cmake
                     COMMENT "Assembling ${A_CPP}"
                     VERBATIM)
endfunction()

if(LRP_BUILD_TESTS AND Python3_Interpreter_FOUND)
  # Every mirror function names a live C++ counterpart, no mirror retypes a constant.
  add_test(NAME mirror.counterparts
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/check_mirrors.py ${PROJECT_SOURCE_DIR}
                   --run $<TARGET_FILE:lrp_mirror_constants>)
endif()
