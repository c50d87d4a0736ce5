# SPDX-License-Identifier: BSD-3-Clause
add_executable(lrp_kernels_bench kernels_bench.cpp)
target_link_libraries(lrp_kernels_bench PRIVATE lrp_test_support benchmark::benchmark)
