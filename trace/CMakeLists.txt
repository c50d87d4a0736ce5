# SPDX-License-Identifier: BSD-3-Clause
# The Embree renderer of `lrpnoise trace` (docs/trace.md): meshes through assimp (OBJ, PLY,
# glTF 2, FBX, Collada) or built-in shapes, an Embree 3 scene, and frames shaded with the point
# evaluator's texture.
find_package(embree 3 CONFIG REQUIRED)
find_package(assimp CONFIG REQUIRED)

# One unit a concept: meshes and their reader, the scene and its hit refinement, the camera and
# samples, the footprints, shading and lights, the AOVs, the frame that uses them (render), the
# options' table (trace_request) and the frames of one trace (trace_job), which the command and
# the Python module share. io/ only for the spelling of sizes (view_text.h).
add_library(lrp_trace STATIC aovs.cpp camera.cpp footprint.cpp mesh.cpp mesh_limits.cpp mesh_reader.cpp render.cpp scene.cpp
            shading.cpp shapes.cpp trace_job.cpp trace_request.cpp)
target_link_libraries(lrp_trace PUBLIC lrp::lrp embree PRIVATE lrp_io assimp::assimp TBB::tbb nlohmann_json::nlohmann_json)

if(LRP_BUILD_TESTS)
  add_executable(lrp_trace_tests aovs_test.cpp camera_test.cpp footprint_test.cpp mesh_test.cpp shading_test.cpp
                 trace_request_test.cpp)
  target_link_libraries(lrp_trace_tests PRIVATE lrp_trace GTest::gtest_main)
  gtest_discover_tests(lrp_trace_tests TEST_PREFIX "trace." DISCOVERY_TIMEOUT 60)
endif()

# The command on hostile meshes (limits, references, the reader's lifetime): a script test run by
# the tests' Python (lrp_test_python, CMakeLists.txt) on the Release executable (not in the sanitizer
# builds, which build no lrpnoise: tools/sanitize.sh runs the command tests of its own).
if(LRP_BUILD_TESTS AND lrp_test_python AND LRP_WITH_OIIO AND NOT LRP_SANITIZE AND NOT LRP_BUILD_FUZZERS)
  add_test(NAME trace.mesh_reader
           COMMAND ${lrp_test_python} ${CMAKE_CURRENT_SOURCE_DIR}/mesh_reader_test.py $<TARGET_FILE:lrpnoise>
                   ${PROJECT_SOURCE_DIR}/data)
  set_tests_properties(trace.mesh_reader PROPERTIES TIMEOUT 300
                       ENVIRONMENT "LRP_TEST_CACHE=${CMAKE_BINARY_DIR}/tests/model_cache")
endif()

# The command as a user runs it (trace_command_test.py): stills, turntables, AOVs, --resume.
lrp_command_test(trace.command ${CMAKE_CURRENT_SOURCE_DIR}/trace_command_test.py)
