# SPDX-License-Identifier: BSD-3-Clause
# A C++ user of an installed lrpnoise: find_package(lrpnoise), link lrp::lrp (the test
# package.find_package builds and runs this against a fresh install).
cmake_minimum_required(VERSION 3.25)
project(lrpnoise_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(lrpnoise 0.2 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE lrp::lrp)
