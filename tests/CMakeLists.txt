# SPDX-License-Identifier: BSD-3-Clause
include(GoogleTest)

# The includes of every folder against docs/layout.md's table (each folder only what its row
# names, quoted includes from the repository root, the layers of src/ in order, no cycle):
# tools/check_layers.py fails otherwise; check_layers_test.py checks that it finds each.
if(Python3_Interpreter_FOUND)
  add_test(NAME layout.layers COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/check_layers.py
                                      ${PROJECT_SOURCE_DIR})
  add_test(NAME layout.check_layers COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/check_layers_test.py)
endif()

# The C++ sources as .clang-format says (tools/check_format.sh), with clang-format 14: another
# version formats otherwise, so the check is left out there.
find_program(LRP_CLANG_FORMAT NAMES clang-format-14 clang-format)
set(lrp_clang_format_version "")
if(LRP_CLANG_FORMAT)
  execute_process(COMMAND ${LRP_CLANG_FORMAT} --version OUTPUT_VARIABLE lrp_clang_format_version ERROR_QUIET)
endif()
if(lrp_clang_format_version MATCHES "version 14\\.")
  add_test(NAME layout.clang_format COMMAND bash ${PROJECT_SOURCE_DIR}/tools/check_format.sh ${PROJECT_SOURCE_DIR}
                                            ${LRP_CLANG_FORMAT})
else()
  lrp_note_left_out("the format check (layout.clang_format): install clang-format (version 14, Debian 12's)")
endif()

# The golden vectors' writer (tests/ref/README.md): lrp_golden write|check DIR.
add_executable(lrp_golden golden_tool.cpp)
target_link_libraries(lrp_golden PRIVATE lrp lrp_test_synthetic)

# A C++ user of the install: find_package(lrpnoise) and lrp::lrp (tests/consumer/).
add_test(NAME package.find_package COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.sh ${CMAKE_BINARY_DIR}
                                           ${PROJECT_SOURCE_DIR})
set_tests_properties(package.find_package PROPERTIES TIMEOUT 600)

if(NOT LRP_WITH_OIIO)
  return()
endif()

# Other CPUs. The core library linked for aarch64, configured without OpenImageIO, and its engine
# tests run under qemu-user (tests/aarch64_build.sh), where the cross compiler, qemu and the
# arm64 libraries are installed; io/ and the plugin (and, without that build, the core too)
# through the cross compiler's front end (tests/aarch64_syntax.sh).
find_program(LRP_AARCH64_CXX aarch64-linux-gnu-g++)
find_program(LRP_QEMU_AARCH64 qemu-aarch64)
set(lrp_aarch64_linked OFF)
if(LRP_AARCH64_CXX AND LRP_QEMU_AARCH64 AND EXISTS /usr/lib/aarch64-linux-gnu/libtbb.so
   AND EXISTS /usr/lib/aarch64-linux-gnu/libgtest.a AND EXISTS /usr/lib/aarch64-linux-gnu/pkgconfig/kissfft-float.pc)
  set(lrp_aarch64_linked ON)
  add_test(NAME build.aarch64 COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/aarch64_build.sh ${PROJECT_SOURCE_DIR})
  # COST: the longest tests start first, so that none is left running alone at the end (-j2).
  set_tests_properties(build.aarch64 PROPERTIES TIMEOUT 1200 COST 150)
else()
  lrp_note_left_out(
    "the aarch64 build and its tests under qemu (build.aarch64): install qemu-user and, after dpkg --add-architecture arm64, libtbb-dev:arm64 libgtest-dev:arm64 libkissfft-dev:arm64 zlib1g-dev:arm64")
endif()
if(LRP_AARCH64_CXX)
  set(lrp_syntax_parts all)
  if(lrp_aarch64_linked)
    set(lrp_syntax_parts io)  # the core is compiled for real by build.aarch64
  endif()
  add_test(NAME build.aarch64_syntax COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/aarch64_syntax.sh ${PROJECT_SOURCE_DIR}
                                             ${CMAKE_BINARY_DIR} ${LRP_AARCH64_CXX} ${lrp_syntax_parts})
  set_tests_properties(build.aarch64_syntax PROPERTIES TIMEOUT 600 COST 70)
else()
  lrp_note_left_out("the aarch64 compile check (build.aarch64_syntax): install g++-aarch64-linux-gnu")
endif()

# The core library and its eval tests, configured and built without OpenImageIO (2 cores), where
# build.aarch64 does not already: it configures without OpenImageIO, checks that the
# configuration never looked for it, and builds and runs the layers' tests without it.
if(NOT lrp_aarch64_linked)
  add_test(NAME build.without_oiio COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/build_without_oiio.sh
                                           ${PROJECT_SOURCE_DIR} ${Python3_EXECUTABLE})
  set_tests_properties(build.without_oiio PROPERTIES TIMEOUT 900 PROCESSORS 2 COST 60)
endif()

add_executable(lrp_fidelity_report fidelity_report.cpp)
target_link_libraries(lrp_fidelity_report PRIVATE lrp_test_support)

add_executable(lrp_fidelity_tests fidelity_test.cpp)
target_link_libraries(lrp_fidelity_tests PRIVATE lrp_test_support GTest::gtest_main)
gtest_discover_tests(lrp_fidelity_tests TEST_PREFIX "fidelity." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# Command tests: the real executable on real files.
set(lrp_cli_suites AnalyzeErrors RenderErrors Render Udim Colour Aov Isa Hardening Histogram Report CliReference)
# (trace's, the GPU engine's and the exporters' are beside their code: lrp_command_test.)
# Run by a Python with numpy and OpenImageIO's bindings (lrp_test_python, CMakeLists.txt).
if(NOT lrp_test_python)
  set(lrp_cli_suites "")
endif()
foreach(suite ${lrp_cli_suites})
  add_test(NAME cli.${suite}
           COMMAND ${lrp_test_python} ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.py $<TARGET_FILE:lrpnoise>
                   ${PROJECT_SOURCE_DIR}/data ${suite})
  set_tests_properties(cli.${suite} PROPERTIES TIMEOUT 600
                       ENVIRONMENT "LRP_TEST_CACHE=${CMAKE_BINARY_DIR}/tests/model_cache")
endforeach()

add_executable(lrp_structure_tests structure_test.cpp)
target_link_libraries(lrp_structure_tests PRIVATE lrp_test_support GTest::gtest_main)
gtest_discover_tests(lrp_structure_tests TEST_PREFIX "structure." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

add_executable(lrp_structure_report structure_report.cpp)
target_link_libraries(lrp_structure_report PRIVATE lrp_test_support)

add_executable(lrp_colour_tests colour_test.cpp)
target_link_libraries(lrp_colour_tests PRIVATE lrp_test_support lrp_engine GTest::gtest_main)
gtest_discover_tests(lrp_colour_tests TEST_PREFIX "colour." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# The OSL mirror in a host (tests/osl_test.py): exported shaders compiled and rendered by Blender's
# Cycles, from the bpy wheel in a venv (tools/quickstart.sh makes <build>/bpy-venv). One Cycles
# thread each: a 96 px frame of one sample is mostly serial set-up (measured: 2 threads gain 10%),
# so two suites share the cores instead of one holding both.
if(LRP_BUILD_OSL)
  if(lrp_bpy)
    foreach(t OslShaderFile OslParity.test_unfiltered_every_layer OslParity.test_unfiltered_far_from_the_origin
              OslParity.test_normal_follows_the_gradient
              OslParity.test_normal_through_the_derivatives OslParity.test_filtered_by_the_footprint)
      string(REGEX REPLACE "^.*\\.test_" "" short ${t})
      add_test(NAME osl.${short} COMMAND ${lrp_bpy} ${CMAKE_CURRENT_SOURCE_DIR}/osl_test.py $<TARGET_FILE:lrpnoise>
                                          ${CMAKE_CURRENT_SOURCE_DIR}/ref ${t})
      set_tests_properties(osl.${short} PROPERTIES TIMEOUT 900
                           ENVIRONMENT "LRP_TEST_CACHE=${CMAKE_BINARY_DIR}/tests/model_cache")
    endforeach()
  endif()
endif()
