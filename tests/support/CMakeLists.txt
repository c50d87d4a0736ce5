# SPDX-License-Identifier: BSD-3-Clause
# Test support. lrp_test_synthetic: synthetic textures, image metrics and the golden vectors, on
# core, eval and analysis only (the unit tests of every layer use it). lrp_test_support: the fidelity
# measurement (fast engine) and the bundled examples (OpenImageIO).
add_library(lrp_test_synthetic STATIC synthetic.cpp metrics.cpp golden.cpp)
target_link_libraries(lrp_test_synthetic PUBLIC lrp_analysis GTest::gtest PRIVATE PkgConfig::KISSFFT)

if(LRP_WITH_OIIO)
  add_library(lrp_test_support STATIC fidelity.cpp examples.cpp)
  target_link_libraries(lrp_test_support PUBLIC lrp lrp_io lrp_test_synthetic)
  target_compile_definitions(lrp_test_support PRIVATE LRP_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
endif()
