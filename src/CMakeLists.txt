# SPDX-License-Identifier: BSD-3-Clause
# The core library, one static library per layer (docs/layout.md): core <- eval <- {analysis,
# engine}; io (OpenImageIO) on top for the CLI and the plugin. lrp::lrp is all but io.
# Public headers: include/lrp (installed, included as <lrp/...>), the only include folder the
# libraries export. Internal headers are included by their path from the repository root
# ("src/core/hash.h", "src/eval/prefilter.h"), the tree's one include root (CMakeLists.txt).

function(lrp_layer name)
  add_library(${name} STATIC ${ARGN})
  target_include_directories(${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
endfunction()

# core: the model, its file and its figures (info), hashing, the window, FFTs, atomic files.
lrp_layer(lrp_core core/assert.cpp core/atomic_file.cpp core/fft.cpp core/model.cpp core/model_file.cpp core/model_info.cpp core/text.cpp
          core/window.cpp)
target_link_libraries(lrp_core PRIVATE PkgConfig::KISSFFT nlohmann_json::nlohmann_json ZLIB::ZLIB)

# eval: the reference evaluator and what every engine and mirror shares (the contract).
lrp_layer(lrp_eval eval/evaluate.cpp eval/palette_eval.cpp eval/prefilter.cpp eval/prepare.cpp
          eval/random_phase.cpp eval/render_reference.cpp eval/structure_table.cpp eval/structure_value.cpp
          eval/turbulence.cpp eval/value_table.cpp)
target_link_libraries(lrp_eval PUBLIC lrp_core PRIVATE TBB::tbb)

# analysis: example -> model.
lrp_layer(lrp_analysis analysis/analysis.cpp analysis/example_file.cpp analysis/histogram_fit.cpp analysis/palette_fit.cpp analysis/random_phase_fit.cpp
          analysis/shift_fit.cpp analysis/spectral_distance.cpp analysis/strata.cpp analysis/structure_fit.cpp
          analysis/texture_statistics.cpp analysis/welch.cpp)

# engine: the fast engine, its SIMD kernels and the ISA dispatcher.
lrp_layer(lrp_engine engine/fast_engine.cpp engine/fma_roof.cpp engine/isa.cpp engine/palette_kernels.cpp engine/point_engine.cpp engine/random_phase_tile.cpp
          engine/structure_sites.cpp engine/structure_tile.cpp engine/tile.cpp engine/tile_kernels.cpp engine/value_kernels.cpp)
target_link_libraries(lrp_engine PUBLIC lrp_eval PRIVATE TBB::tbb)
# analysis renders its candidate models with the fast engine (`--structure auto`).
target_link_libraries(lrp_analysis PUBLIC lrp_eval PRIVATE lrp_engine TBB::tbb)
# The kernels' selects (octant, fold, clamp) are if-converted only when the compiler may evaluate
# both sides of an FP select: with trapping math GCC 12 keeps them as branches on AVX2 and SSE2,
# and those loops stay scalar (AVX-512 masks them either way). No value changes: rounding,
# contraction (off) and association are untouched, and no code reads the FP exception flags.
set_source_files_properties(engine/tile_kernels.cpp engine/palette_kernels.cpp engine/value_kernels.cpp PROPERTIES
                            COMPILE_OPTIONS -fno-trapping-math)

add_library(lrp INTERFACE)
target_link_libraries(lrp INTERFACE lrp_core lrp_eval lrp_analysis lrp_engine)
add_library(lrp::lrp ALIAS lrp)

install(TARGETS lrp lrp_core lrp_eval lrp_analysis lrp_engine EXPORT lrpnoiseTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/lrp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# io: image input and output, colourspaces, the view shared by the CLI and the plugin.
if(LRP_WITH_OIIO)
  lrp_layer(lrp_io io/colour_spaces.cpp io/image_input.cpp io/image_output.cpp io/render_options.cpp io/rest_arguments.cpp io/udim.cpp
            io/view_spec.cpp io/view_text.cpp)
  target_link_libraries(lrp_io PUBLIC lrp_eval PkgConfig::OIIO)
  target_compile_definitions(lrp_io PRIVATE LRP_SOURCE_OCIO_CONFIG="${PROJECT_SOURCE_DIR}/data/ocio/config.ocio")
  install(FILES ${PROJECT_SOURCE_DIR}/data/ocio/config.ocio DESTINATION share/lrpnoise/ocio)
endif()

if(LRP_BUILD_TESTS)
  include(GoogleTest)
  # One test program per layer; eval's links neither the engine nor io.
  add_executable(lrp_core_tests core/atomic_file_test.cpp core/fft_test.cpp core/hash_test.cpp core/model_file_test.cpp core/text_test.cpp
                 core/window_test.cpp)
  # The FFT test compares with kissfft's own 2D transform.
  target_link_libraries(lrp_core_tests PRIVATE lrp_core lrp_analysis lrp_test_synthetic PkgConfig::KISSFFT GTest::gtest_main)
  add_executable(lrp_analysis_tests analysis/analysis_test.cpp analysis/histogram_fit_test.cpp analysis/strata_test.cpp analysis/welch_test.cpp)
  target_link_libraries(lrp_analysis_tests PRIVATE lrp_analysis lrp_test_synthetic GTest::gtest_main)
  add_executable(lrp_eval_tests eval/evaluate_test.cpp eval/golden_test.cpp eval/palette_eval_test.cpp
                 eval/prefilter_test.cpp eval/structure_table_test.cpp eval/value_table_test.cpp)
  target_link_libraries(lrp_eval_tests PRIVATE lrp_eval lrp_analysis lrp_test_synthetic GTest::gtest_main TBB::tbb)
  target_compile_definitions(lrp_eval_tests PRIVATE LRP_GOLDEN_DIR="${PROJECT_SOURCE_DIR}/tests/ref")
  add_executable(lrp_engine_tests engine/contract_test.cpp engine/fast_engine_test.cpp engine/golden_fast_test.cpp engine/isa_test.cpp
                 engine/point_engine_test.cpp engine/tile_kernels_test.cpp)
  target_link_libraries(lrp_engine_tests PRIVATE lrp_engine lrp_analysis lrp_test_synthetic GTest::gtest_main TBB::tbb)
  target_compile_definitions(lrp_engine_tests PRIVATE LRP_GOLDEN_DIR="${PROJECT_SOURCE_DIR}/tests/ref")
  set(lrp_layer_tests lrp_core_tests lrp_analysis_tests lrp_eval_tests lrp_engine_tests)
  if(LRP_WITH_OIIO)
    add_executable(lrp_io_tests io/rest_arguments_test.cpp io/udim_test.cpp)
    target_link_libraries(lrp_io_tests PRIVATE lrp_io GTest::gtest_main)
    list(APPEND lrp_layer_tests lrp_io_tests)
  endif()
  # Each program's tests are named after its layer (core.AtomicFile.*, engine.FastEngine.*, ...),
  # as the script tests are after their part (trace.command, plugin.Pixels).
  foreach(t ${lrp_layer_tests})
    string(REGEX REPLACE "^lrp_(.*)_tests$" "\\1" layer ${t})
    gtest_discover_tests(${t} TEST_PREFIX "${layer}." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  endforeach()
endif()
