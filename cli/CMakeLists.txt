# SPDX-License-Identifier: BSD-3-Clause
add_executable(lrpnoise main.cpp common.cpp analyze_command.cpp report.cpp render_command.cpp
               info_command.cpp bench_command.cpp progress.cpp signals.cpp)
target_link_libraries(lrpnoise PRIVATE lrp::lrp lrp_io CLI11::CLI11 nlohmann_json::nlohmann_json TBB::tbb)
install(TARGETS lrpnoise RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
