# SPDX-License-Identifier: BSD-3-Clause
add_executable(lrpnoise main.cpp common.cpp analyze_command.cpp render_command.cpp
               info_command.cpp bench_command.cpp progress.cpp)
target_link_libraries(lrpnoise PRIVATE lrp lrp_imageio CLI11::CLI11 nlohmann_json::nlohmann_json)
install(TARGETS lrpnoise RUNTIME DESTINATION bin)
