# SPDX-License-Identifier: BSD-3-Clause
cmake_minimum_required(VERSION 3.25)
project(lrpnoise VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Optional parts. The core library, the CLI and their tests build without any of them.
option(LRP_BUILD_TESTS "Build the test suite (GoogleTest + command tests)" ON)
option(LRP_BUILD_BENCHMARKS "Build the Google Benchmark kernels" OFF)
option(LRP_BUILD_OIIO_PLUGIN "Build the OpenImageIO plugin lrp.imageio.so (plugins/)" ON)

# No -ffast-math anywhere, and no implicit FMA contraction: the evaluator must be reproducible
# bit for bit (a vector loop and its scalar remainder must round alike) and mirrored in GLSL/OSL.
# Kernels that want FMA say so with std::fma.
add_compile_definitions(LRP_VERSION="${PROJECT_VERSION}")
add_compile_options(-Wall -Wextra -Wno-unused-parameter -Wno-missing-field-initializers -ffp-contract=off)

find_package(PkgConfig REQUIRED)
find_package(TBB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(CLI11 CONFIG REQUIRED)

# OpenImageIO's CMake target lists /usr/include/opencv4, absent without libopencv-dev, and the
# generate step fails on it: use pkg-config instead (see ../shared/ENVIRONMENT.md).
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO>=2.4)
# kissfft's CMake config needs a datatype component and a shared/static choice; pkg-config is plain.
pkg_check_modules(KISSFFT REQUIRED IMPORTED_TARGET kissfft-float)

if(LRP_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
endif()

add_subdirectory(src)
add_subdirectory(cli)
if(LRP_BUILD_OIIO_PLUGIN)
  add_subdirectory(plugins)
endif()

if(LRP_BUILD_TESTS)
  add_subdirectory(tests)
endif()

if(LRP_BUILD_BENCHMARKS)
  if(NOT LRP_BUILD_TESTS)
    message(FATAL_ERROR "LRP_BUILD_BENCHMARKS needs LRP_BUILD_TESTS (it uses the test support)")
  endif()
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
