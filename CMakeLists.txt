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

# Optional parts. The core library (src/: core, eval, analysis, engine) and its unit tests build
# without any of them; io/, the CLI, the plugin and the command tests need OpenImageIO.
option(LRP_BUILD_TESTS "Build the test suite (GoogleTest + command tests)" ON)
option(LRP_BUILD_BENCHMARKS "Build the Google Benchmark kernels" OFF)
option(LRP_WITH_OIIO "Build io/ and the lrpnoise CLI (needs OpenImageIO and OpenColorIO)" ON)
option(LRP_BUILD_OIIO_PLUGIN "Build the OpenImageIO plugin lrp.imageio.so (plugins/)" ON)

# No -ffast-math anywhere, and no implicit FMA contraction: the evaluator must be reproducible
# bit for bit (a vector loop and its scalar remainder, and every ISA path, must round alike) and
# mirrored in GLSL/OSL. Kernels that want FMA say so with std::fma.
add_compile_definitions(LRP_VERSION="${PROJECT_VERSION}")
add_compile_options(-Wall -Wextra -Wno-unused-parameter -Wno-missing-field-initializers -ffp-contract=off)

find_package(PkgConfig REQUIRED)
find_package(TBB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(ZLIB REQUIRED)
# kissfft's CMake config needs a datatype component and a shared/static choice; pkg-config is plain.
pkg_check_modules(KISSFFT REQUIRED IMPORTED_TARGET kissfft-float)
find_package(Python3 COMPONENTS Interpreter)

if(LRP_WITH_OIIO)
  find_package(CLI11 CONFIG REQUIRED)
  # OpenImageIO's CMake target lists /usr/include/opencv4, absent without libopencv-dev, and the
  # generate step fails on it: use pkg-config instead (see docs/layout.md).
  pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO>=2.4)
else()
  set(LRP_BUILD_OIIO_PLUGIN OFF)
endif()

if(LRP_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests/support)
endif()

add_subdirectory(src)
if(LRP_WITH_OIIO)
  add_subdirectory(cli)
endif()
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

# The CMake package for C++ users: find_package(lrpnoise) gives lrp::lrp.
include(CMakePackageConfigHelpers)
install(EXPORT lrpnoiseTargets NAMESPACE lrp:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lrpnoise)
configure_package_config_file(cmake/lrpnoiseConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/lrpnoiseConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lrpnoise)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/lrpnoiseConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/lrpnoiseConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/lrpnoiseConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lrpnoise)
