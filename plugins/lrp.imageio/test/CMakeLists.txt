# SPDX-License-Identifier: BSD-3-Clause
# The plugin in real clients (iinfo, oiiotool, maketx, idiff, TextureSystem from Python and C++).
set(lrp_plugin_suites Info Pixels Mip Cut Maketx TextureLookups Errors)
if(NOT lrp_test_python)
  set(lrp_plugin_suites "")  # no Python with numpy and OpenImageIO (CMakeLists.txt's summary)
endif()
foreach(suite ${lrp_plugin_suites})
  add_test(NAME plugin.${suite}
           COMMAND ${lrp_test_python} ${CMAKE_CURRENT_SOURCE_DIR}/plugin_test.py $<TARGET_FILE:lrpnoise>
                   $<TARGET_FILE_DIR:lrp_oiio_plugin> ${PROJECT_SOURCE_DIR}/data ${suite})
  set_tests_properties(plugin.${suite} PROPERTIES TIMEOUT 600
                       ENVIRONMENT "LRP_TEST_CACHE=${CMAKE_BINARY_DIR}/tests/model_cache")
endforeach()

include(GoogleTest)
add_executable(lrp_texture_system_tests texture_system_test.cpp)
target_link_libraries(lrp_texture_system_tests PRIVATE lrp lrp_test_support lrp_engine PkgConfig::OIIO
                      GTest::gtest_main)
target_compile_definitions(lrp_texture_system_tests PRIVATE
  LRP_PLUGIN_DIR="$<TARGET_FILE_DIR:lrp_oiio_plugin>")
add_dependencies(lrp_texture_system_tests lrp_oiio_plugin)
gtest_discover_tests(lrp_texture_system_tests TEST_PREFIX "plugin." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
