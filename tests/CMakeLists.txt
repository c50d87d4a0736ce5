# SPDX-License-Identifier: BSD-3-Clause
include(GoogleTest)
add_library(lrp_test_support STATIC support/synthetic.cpp support/fidelity.cpp support/metrics.cpp
            support/examples.cpp)
target_include_directories(lrp_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(lrp_test_support PUBLIC lrp lrp_imageio)
target_compile_definitions(lrp_test_support PRIVATE LRP_DATA_DIR="${PROJECT_SOURCE_DIR}/data")

add_executable(lrp_fidelity_report fidelity_report.cpp)
target_link_libraries(lrp_fidelity_report PRIVATE lrp_test_support)

add_executable(lrp_fidelity_tests fidelity_test.cpp)
target_link_libraries(lrp_fidelity_tests PRIVATE lrp_test_support GTest::gtest_main)
gtest_discover_tests(lrp_fidelity_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# Command tests: the real executable on real files (Debian's python3 has numpy and OIIO).
foreach(suite AnalyzeErrors RenderErrors Render Colour)
  add_test(NAME cli.${suite}
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.py $<TARGET_FILE:lrpnoise>
                   ${PROJECT_SOURCE_DIR}/data ${suite})
  set_tests_properties(cli.${suite} PROPERTIES TIMEOUT 600)
endforeach()

add_executable(lrp_structure_tests structure_test.cpp)
target_link_libraries(lrp_structure_tests PRIVATE lrp_test_support GTest::gtest_main)
gtest_discover_tests(lrp_structure_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

add_executable(lrp_structure_report structure_report.cpp)
target_link_libraries(lrp_structure_report PRIVATE lrp_test_support)

add_executable(lrp_colour_tests colour_test.cpp)
target_link_libraries(lrp_colour_tests PRIVATE lrp_test_support GTest::gtest_main)
gtest_discover_tests(lrp_colour_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
