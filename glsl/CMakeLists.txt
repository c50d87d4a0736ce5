# SPDX-License-Identifier: BSD-3-Clause
# The GLSL mirror (docs/glsl.md): lrp.glsl (the evaluator, includable), lrp_render.comp (the GPU
# engine's compute shader), and lrp_gpu, the engine that runs it through headless EGL (libepoxy
# opens EGL and OpenGL at run time). The shaders are assembled at build time (mirror/
# lrp_assemble_mirror: the generated constants, the shared code and lrp.glsl pasted where they are
# included) into the build tree (glslangValidator checks that file; the install takes lrp.glsl
# from there) and into the library as strings, so each source exists once.
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)

set(lrp_glsl_generated ${CMAKE_CURRENT_BINARY_DIR}/glsl_sources.cpp)
lrp_assemble_mirror(CPP ${lrp_glsl_generated} HEADER glsl/glsl_sources.h
                    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/lrp.glsl ${CMAKE_CURRENT_SOURCE_DIR}/lrp_render.comp
                    ASSEMBLE ${CMAKE_CURRENT_SOURCE_DIR}/lrp.glsl=${CMAKE_CURRENT_BINARY_DIR}/lrp.glsl
                             ${CMAKE_CURRENT_SOURCE_DIR}/lrp_render.comp=${CMAKE_CURRENT_BINARY_DIR}/lrp_render.comp
                    STRINGS glsl_library_source=${CMAKE_CURRENT_SOURCE_DIR}/lrp.glsl
                            glsl_compute_source=${CMAKE_CURRENT_SOURCE_DIR}/lrp_render.comp
                    OUTPUTS ${CMAKE_CURRENT_BINARY_DIR}/lrp.glsl ${CMAKE_CURRENT_BINARY_DIR}/lrp_render.comp)

add_library(lrp_gpu STATIC gpu_pack.cpp gpu_engine.cpp ${lrp_glsl_generated})
target_link_libraries(lrp_gpu PUBLIC lrp::lrp PRIVATE PkgConfig::EPOXY ${CMAKE_DL_LIBS})

# The assembled file: a program pastes it whole (constants and shared code included).
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/lrp.glsl DESTINATION ${CMAKE_INSTALL_DATADIR}/lrpnoise/glsl)

if(LRP_BUILD_TESTS)
  find_program(LRP_GLSLANG glslangValidator)
  if(LRP_GLSLANG)
    add_test(NAME glsl.validate COMMAND ${LRP_GLSLANG} ${CMAKE_CURRENT_BINARY_DIR}/lrp_render.comp)
  else()
    lrp_note_left_out("the GLSL syntax check (glsl.validate): install glslang-tools")
  endif()
  add_executable(lrp_gpu_tests gpu_engine_test.cpp)
  target_link_libraries(lrp_gpu_tests PRIVATE lrp_gpu lrp_test_synthetic GTest::gtest_main)
  target_compile_definitions(lrp_gpu_tests PRIVATE LRP_GOLDEN_DIR="${PROJECT_SOURCE_DIR}/tests/ref")
  # The GPU is Mesa's llvmpipe where there is no other: the tests must find a device.
  gtest_discover_tests(lrp_gpu_tests TEST_PREFIX "glsl." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900 ENVIRONMENT "LRP_REQUIRE_GPU=1")
endif()

# The example of a program drawing with lrp.glsl (docs/glsl.md, "In your own program").
if(LRP_WITH_OIIO)
  add_executable(lrp_glsl_example lrp_glsl_example.cpp)
  target_link_libraries(lrp_glsl_example PRIVATE lrp_gpu lrp_io PkgConfig::EPOXY)
  if(LRP_BUILD_TESTS)
    add_test(NAME glsl.example COMMAND ${CMAKE_COMMAND} -DEXAMPLE=$<TARGET_FILE:lrp_glsl_example>
             -DMODEL=${PROJECT_SOURCE_DIR}/tests/ref/colour_hist_auto.lrp -DOUT=${CMAKE_CURRENT_BINARY_DIR}/example.png
             -P ${CMAKE_CURRENT_SOURCE_DIR}/example_test.cmake)
  endif()
endif()

# The commands on the GPU engine (gpu_command_test.py): render and bench --engine gpu, info --gpu.
lrp_command_test(glsl.command ${CMAKE_CURRENT_SOURCE_DIR}/gpu_command_test.py)
