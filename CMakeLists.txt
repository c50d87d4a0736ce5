# SPDX-License-Identifier: BSD-3-Clause
cmake_minimum_required(VERSION 3.25)
project(lrpnoise VERSION 0.2.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
include(GNUInstallDirs)
# The tree's one include root: a quoted include is a path from the repository root
# ("src/core/text.h", "trace/mesh.h"), for every target here; no library exports it (theirs is
# src/include, the public <lrp/...> headers: docs/layout.md).
include_directories(${PROJECT_SOURCE_DIR})

# Optional parts. The core library (src/: core, eval, analysis, engine) and its unit tests build
# without any of them; io/, the CLI, the plugin and the command tests need OpenImageIO.
option(LRP_BUILD_TESTS "Build the test suite (GoogleTest + command tests)" ON)
option(LRP_BUILD_BENCHMARKS "Build the Google Benchmark kernels" OFF)
option(LRP_WITH_OIIO "Build io/ and the lrpnoise CLI (needs OpenImageIO and OpenColorIO)" ON)
option(LRP_BUILD_OIIO_PLUGIN "Build the OpenImageIO plugin lrp.imageio.so (plugins/)" ON)
option(LRP_BUILD_OSL "Build the OSL exporter (osl/, lrpnoise export-osl); its Cycles tests need LRP_BPY_PYTHON" ON)
option(LRP_BUILD_GLSL "Build the GLSL mirror and the GPU engine (glsl/, --engine gpu; needs libepoxy-dev)" ON)
option(LRP_BUILD_BLENDER_ADDON "Test the Blender add-on (plugins/blender/; its tests need LRP_BPY_PYTHON)" ON)
option(LRP_BUILD_TRACE "Build the Embree renderer (trace/, lrpnoise trace; needs libembree-dev and libassimp-dev)" ON)
set(LRP_BPY_PYTHON "" CACHE FILEPATH "A Python with the bpy wheel (Blender's Cycles, OSL) for the OSL tests; empty: <build>/bpy-venv if there")

# No -ffast-math anywhere, and no implicit FMA contraction: the evaluator must be reproducible
# bit for bit (a vector loop and its scalar remainder, and every ISA path, must round alike) and
# mirrored in GLSL/OSL. Kernels that want FMA say so with std::fma.
add_compile_definitions(LRP_VERSION="${PROJECT_VERSION}")
add_compile_options(-Wall -Wextra -Wno-unused-parameter -Wno-missing-field-initializers -ffp-contract=off)

# Sanitizers (tools/sanitize.sh, docs/layout.md): -DLRP_SANITIZE=address,undefined or thread
# compiles and links every target below with -fsanitize=...; a UBSan finding aborts the program
# (so it fails its test) instead of printing and going on. The options above stay as they are.
set(LRP_SANITIZE "" CACHE STRING "Sanitizers for every target, as -fsanitize= takes them (address,undefined; thread); empty: none")
if(LRP_SANITIZE)
  set(lrp_sanitize_options -fsanitize=${LRP_SANITIZE} -fno-omit-frame-pointer)
  if(LRP_SANITIZE MATCHES "undefined")
    list(APPEND lrp_sanitize_options -fno-sanitize-recover=all)
  endif()
  add_compile_options(${lrp_sanitize_options})
  add_link_options(${lrp_sanitize_options})
  message(STATUS "lrpnoise: sanitizers ${LRP_SANITIZE}")
endif()

# Fuzzers (tests/fuzz, tools/fuzz.sh): clang and libFuzzer. Every target is built with coverage
# for libFuzzer and with ASan + UBSan, so that a finding in the project's code stops the fuzzer.
option(LRP_BUILD_FUZZERS "Build the libFuzzer targets (tests/fuzz; needs clang and libclang-rt-14-dev)" OFF)
if(LRP_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "LRP_BUILD_FUZZERS needs clang: configure with CXX=clang++ (tools/fuzz.sh does)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
find_package(TBB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(ZLIB REQUIRED)
# kissfft's CMake config needs a datatype component and a shared/static choice; pkg-config is plain.
pkg_check_modules(KISSFFT REQUIRED IMPORTED_TARGET kissfft-float)
find_package(Python3 COMPONENTS Interpreter OPTIONAL_COMPONENTS Development.Module NumPy)

# Optional parts are built where what they need is found. An option that is on but whose
# dependency is missing is turned off for this configure (a plain variable over the cache's
# option, so a later configure finds the package once it is installed), and the summary at the
# end names the package to install.
set(lrp_left_out "")
macro(lrp_leave_out option what packages)
  set(${option} OFF)
  list(APPEND lrp_left_out "${what}: install ${packages}")
endmacro()
# A line of that summary from any folder (a test or check left out, and what to install).
function(lrp_note_left_out line)
  set_property(GLOBAL APPEND PROPERTY LRP_LEFT_OUT "${line}")
endfunction()

if(LRP_WITH_OIIO)
  find_package(CLI11 CONFIG QUIET)
  # OpenImageIO's CMake target lists /usr/include/opencv4, absent without libopencv-dev, and the
  # generate step fails on it: use pkg-config instead (see docs/layout.md).
  pkg_check_modules(OIIO QUIET IMPORTED_TARGET OpenImageIO>=2.4)
  if(NOT (OIIO_FOUND AND CLI11_FOUND))
    lrp_leave_out(LRP_WITH_OIIO "io/, the CLI, the plugin and the command tests (LRP_WITH_OIIO)"
                  "libopenimageio-dev libopencolorio-dev libcli11-dev")
  endif()
endif()
if(NOT LRP_WITH_OIIO)
  set(LRP_BUILD_OIIO_PLUGIN OFF)
  set(LRP_BUILD_TRACE OFF)  # its options are read with io/'s spellings, and only the CLI runs it
endif()
if(LRP_BUILD_GLSL)
  pkg_check_modules(EPOXY QUIET IMPORTED_TARGET epoxy)
  if(NOT EPOXY_FOUND)
    lrp_leave_out(LRP_BUILD_GLSL "the GPU engine and the GLSL mirror (LRP_BUILD_GLSL)" "libepoxy-dev")
  endif()
endif()
if(LRP_BUILD_TRACE)
  find_package(embree 3 CONFIG QUIET)
  find_package(assimp CONFIG QUIET)
  if(NOT (embree_FOUND AND assimp_FOUND))
    lrp_leave_out(LRP_BUILD_TRACE "lrpnoise trace (LRP_BUILD_TRACE)" "libembree-dev libassimp-dev")
  endif()
endif()
if(LRP_BUILD_TESTS)
  find_package(GTest QUIET)
  if(NOT GTest_FOUND)
    lrp_leave_out(LRP_BUILD_TESTS "the tests (LRP_BUILD_TESTS)" "libgtest-dev")
  endif()
endif()
if(LRP_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  if(NOT benchmark_FOUND)
    lrp_leave_out(LRP_BUILD_BENCHMARKS "the kernel benchmarks (LRP_BUILD_BENCHMARKS)" "libbenchmark-dev")
  endif()
endif()

# The script tests (command, plugin) run a Python with numpy and OpenImageIO's bindings: the one
# CMake found, else Debian's /usr/bin/python3 (where python3-numpy and python3-openimageio go);
# without one they are left out.
set(LRP_TEST_PYTHON "" CACHE FILEPATH "A Python with numpy and OpenImageIO for the command and plugin tests; empty: found")
set(lrp_test_python "")
if(LRP_BUILD_TESTS AND LRP_WITH_OIIO)
  foreach(candidate ${LRP_TEST_PYTHON} ${Python3_EXECUTABLE} /usr/bin/python3)
    if(NOT lrp_test_python AND EXISTS ${candidate})
      execute_process(COMMAND ${candidate} -c "import numpy, OpenImageIO" RESULT_VARIABLE lrp_rc OUTPUT_QUIET ERROR_QUIET)
      if(lrp_rc EQUAL 0)
        set(lrp_test_python ${candidate})
      endif()
    endif()
  endforeach()
  if(NOT lrp_test_python)
    list(APPEND lrp_left_out
         "the command and plugin tests (no Python with numpy and OpenImageIO): install python3-numpy python3-openimageio, or set LRP_TEST_PYTHON")
  endif()
endif()

# A command test beside the code it tests: SCRIPT (a unittest file on tests/support/command_case.py)
# run by that Python on lrpnoise and data/, the arguments after it naming its suites (all by
# default).
function(lrp_command_test name script)
  # Not in the sanitizer and fuzzer builds, which build no lrpnoise (tools/sanitize.sh runs the
  # command tests of its own).
  if(lrp_test_python AND NOT LRP_SANITIZE AND NOT LRP_BUILD_FUZZERS)
    add_test(NAME ${name} COMMAND ${lrp_test_python} ${script} $<TARGET_FILE:lrpnoise> ${PROJECT_SOURCE_DIR}/data ${ARGN})
    set_tests_properties(${name} PROPERTIES TIMEOUT 600
                         ENVIRONMENT "LRP_TEST_CACHE=${CMAKE_BINARY_DIR}/tests/model_cache")
  endif()
endfunction()

# The Python module (python/, docs/python.md): on by default where it can be built and loaded
# into a plain Python: Python 3's headers, numpy, pybind11 and io/ (OpenImageIO), and no
# sanitizer or fuzzer instrumentation (which a Python without their runtime cannot load).
find_package(pybind11 2.6 CONFIG QUIET)
set(lrp_python_default OFF)
if(Python3_Development.Module_FOUND AND Python3_NumPy_FOUND AND pybind11_FOUND AND LRP_WITH_OIIO
   AND NOT LRP_SANITIZE AND NOT LRP_BUILD_FUZZERS)
  set(lrp_python_default ON)
endif()
option(LRP_BUILD_PYTHON "Build the Python module lrpnoise (python/; needs Python 3 headers, numpy, pybind11-dev)"
       ${lrp_python_default})
if(LRP_BUILD_PYTHON AND NOT (Python3_Development.Module_FOUND AND Python3_NumPy_FOUND AND pybind11_FOUND
                             AND LRP_WITH_OIIO))
  message(FATAL_ERROR "LRP_BUILD_PYTHON needs LRP_WITH_OIIO, and for ${Python3_EXECUTABLE}: its headers "
                      "(Debian: python3-dev), numpy (python3-numpy) and pybind11 (pybind11-dev)")
endif()

if(LRP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/support)
  # The tests in Blender (OSL in Cycles, the add-on): a Python with the bpy wheel, given or in the
  # venv tools/quickstart.sh makes.
  set(lrp_bpy "${LRP_BPY_PYTHON}")
  if(NOT lrp_bpy AND EXISTS ${CMAKE_BINARY_DIR}/bpy-venv/bin/python)
    set(lrp_bpy ${CMAKE_BINARY_DIR}/bpy-venv/bin/python)
  endif()
endif()

add_subdirectory(src)
if(LRP_SANITIZE MATCHES "thread")
  # GCC 12 instruments the resolver of a target_clones function with TSan's function entry hook,
  # and the dynamic loader runs that resolver (an IRELATIVE relocation) before the TSan runtime is
  # set up: every program that links it segfaults before main. Sources that declare clones keep
  # their memory accesses instrumented but lose the entry/exit hooks (their frames are missing
  # from TSan's stacks).
  file(GLOB_RECURSE lrp_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*.cpp)
  foreach(f ${lrp_sources})
    file(STRINGS ${f} clones REGEX "target_clones *\\(")
    if(clones)
      set_property(SOURCE ${f} DIRECTORY ${PROJECT_SOURCE_DIR}/src APPEND PROPERTY COMPILE_OPTIONS
                   --param=tsan-instrument-func-entry-exit=0)
    endif()
  endforeach()
endif()
if(LRP_BUILD_OSL OR LRP_BUILD_GLSL)
  add_subdirectory(mirror)  # what the two mirrors share, and their constants from the C++
endif()
if(LRP_BUILD_OSL)
  add_subdirectory(osl)
endif()
if(LRP_BUILD_GLSL)
  if(LRP_BUILD_TESTS)
    include(GoogleTest)
  endif()
  add_subdirectory(glsl)
endif()
if(LRP_BUILD_TRACE)
  if(LRP_BUILD_TESTS)
    include(GoogleTest)
  endif()
  add_subdirectory(trace)
endif()
if(LRP_WITH_OIIO)
  add_subdirectory(cli)
endif()
if(LRP_BUILD_OIIO_PLUGIN OR (LRP_BUILD_BLENDER_ADDON AND LRP_BUILD_OSL AND LRP_WITH_OIIO))
  add_subdirectory(plugins)
endif()
if(LRP_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(LRP_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(LRP_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()

if(LRP_BUILD_BENCHMARKS)
  if(NOT LRP_BUILD_TESTS)
    message(FATAL_ERROR "LRP_BUILD_BENCHMARKS needs LRP_BUILD_TESTS (it uses the test support)")
  endif()
  add_subdirectory(bench)
endif()

# The CMake package for C++ users: find_package(lrpnoise) gives lrp::lrp.
include(CMakePackageConfigHelpers)
install(EXPORT lrpnoiseTargets NAMESPACE lrp:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lrpnoise)
configure_package_config_file(cmake/lrpnoiseConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/lrpnoiseConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lrpnoise)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/lrpnoiseConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/lrpnoiseConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/lrpnoiseConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lrpnoise)

# What this configure builds, and what it left out and why.
set(lrp_built "the core library")
foreach(pair "LRP_WITH_OIIO;io/ and the CLI" "LRP_BUILD_OIIO_PLUGIN;the OpenImageIO plugin" "LRP_BUILD_OSL;the OSL and MaterialX exporters"
             "LRP_BUILD_GLSL;the GPU engine" "LRP_BUILD_TRACE;lrpnoise trace" "LRP_BUILD_PYTHON;the Python module"
             "LRP_BUILD_TESTS;the tests" "LRP_BUILD_BENCHMARKS;the kernel benchmarks")
  list(GET pair 0 option)
  list(GET pair 1 what)
  if(${option})
    string(APPEND lrp_built ", ${what}")
  endif()
endforeach()
if(NOT LRP_BUILD_PYTHON AND NOT LRP_SANITIZE AND NOT LRP_BUILD_FUZZERS)
  list(APPEND lrp_left_out
       "the Python module (LRP_BUILD_PYTHON, for ${Python3_EXECUTABLE}): install python3-dev python3-numpy pybind11-dev, or pass -DPython3_EXECUTABLE=/usr/bin/python3")
endif()
if(LRP_BUILD_TESTS AND NOT lrp_bpy)
  list(APPEND lrp_left_out
       "the tests in Blender's Cycles (OSL, MaterialX, the add-on): bash tools/quickstart.sh test makes <build>/bpy-venv, or set LRP_BPY_PYTHON")
endif()
get_property(lrp_left_out_parts GLOBAL PROPERTY LRP_LEFT_OUT)
list(APPEND lrp_left_out ${lrp_left_out_parts})
message(STATUS "lrpnoise: building ${lrp_built}")
foreach(line ${lrp_left_out})
  message(STATUS "lrpnoise: left out ${line}")
endforeach()
