# SPDX-License-Identifier: BSD-3-Clause
add_executable(lrpnoise main.cpp common.cpp analyze_command.cpp report.cpp render_command.cpp
               info_command.cpp bench_command.cpp gpu_run.cpp progress.cpp signals.cpp)
target_link_libraries(lrpnoise PRIVATE lrp::lrp lrp_io CLI11::CLI11 nlohmann_json::nlohmann_json TBB::tbb)
if(LRP_BUILD_OSL)
  target_sources(lrpnoise PRIVATE export_osl_command.cpp)
  target_link_libraries(lrpnoise PRIVATE lrp_osl)
  target_compile_definitions(lrpnoise PRIVATE LRP_HAVE_OSL)
endif()
if(LRP_BUILD_GLSL)
  target_link_libraries(lrpnoise PRIVATE lrp_gpu)
  target_compile_definitions(lrpnoise PRIVATE LRP_HAVE_GPU)
endif()
install(TARGETS lrpnoise RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
