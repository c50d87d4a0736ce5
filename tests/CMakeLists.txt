# SPDX-License-Identifier: BSD-3-Clause
add_library(lrp_test_support STATIC support/synthetic.cpp support/fidelity.cpp)
target_include_directories(lrp_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(lrp_test_support PUBLIC lrp)

add_executable(lrp_fidelity_report fidelity_report.cpp)
target_link_libraries(lrp_fidelity_report PRIVATE lrp_test_support lrp_imageio)
