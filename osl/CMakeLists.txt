# SPDX-License-Identifier: BSD-3-Clause
# The OSL mirror (docs/osl.md): lrp_eval.h and lrpnoise.osl.in are OSL; lrp_osl is the exporter that
# pastes them, with a model's tables, into one shader (`lrpnoise export-osl`). The OSL files are
# assembled at build time (mirror/: the generated constants and the shared code pasted in) and
# compiled into it as strings, so each source exists once.
set(lrp_osl_generated ${CMAKE_CURRENT_BINARY_DIR}/osl_sources.cpp)
lrp_assemble_mirror(CPP ${lrp_osl_generated} HEADER osl_sources.h
                    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/lrp_eval.h ${CMAKE_CURRENT_SOURCE_DIR}/lrpnoise.osl.in
                    ASSEMBLE ${CMAKE_CURRENT_SOURCE_DIR}/lrp_eval.h=${CMAKE_CURRENT_BINARY_DIR}/lrp_eval.h
                    STRINGS osl_eval_source=${CMAKE_CURRENT_SOURCE_DIR}/lrp_eval.h
                            osl_shader_template=${CMAKE_CURRENT_SOURCE_DIR}/lrpnoise.osl.in
                    OUTPUTS ${CMAKE_CURRENT_BINARY_DIR}/lrp_eval.h)

add_library(lrp_osl STATIC osl_export.cpp ${lrp_osl_generated})
target_include_directories(lrp_osl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lrp_osl PUBLIC lrp::lrp)

install(FILES ${CMAKE_CURRENT_BINARY_DIR}/lrp_eval.h lrpnoise.osl.in DESTINATION ${CMAKE_INSTALL_DATADIR}/lrpnoise/osl)
