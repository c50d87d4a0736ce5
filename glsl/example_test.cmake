# SPDX-License-Identifier: BSD-3-Clause
# glsl.example: lrp_glsl_example draws a model and writes a PNG of the size asked, which OIIO
# reads back with texture in it (a standard deviation of a code value or more, not a constant).
file(REMOVE ${OUT})
execute_process(COMMAND ${EXAMPLE} ${MODEL} ${OUT} 160 96 RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "lrp_glsl_example failed (${rc})")
endif()
execute_process(COMMAND oiiotool ${OUT} --printstats OUTPUT_VARIABLE stats RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR NOT stats MATCHES "160 x +96")
  message(FATAL_ERROR "the PNG is not 160 x 96: ${stats}")
endif()
string(REGEX MATCH "Stats StdDev: ([0-9.]+) ([0-9.]+) ([0-9.]+)" sd "${stats}")
if(NOT sd OR CMAKE_MATCH_1 LESS 1)
  message(FATAL_ERROR "the PNG shows no texture: ${stats}")
endif()
