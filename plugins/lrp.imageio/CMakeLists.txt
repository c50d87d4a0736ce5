# SPDX-License-Identifier: BSD-3-Clause
# lrp.imageio.so: the OpenImageIO plugin (docs/plugin.md). OIIO finds it by its file name (the
# prefix must equal the format name) in OIIO_LIBRARY_PATH or the plugin_searchpath attribute.
find_package(Threads REQUIRED)
add_library(lrp_oiio_plugin MODULE lrpinput.cpp)
set_target_properties(lrp_oiio_plugin PROPERTIES
  OUTPUT_NAME "lrp.imageio"
  PREFIX ""
  LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/plugins"
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
target_link_libraries(lrp_oiio_plugin PRIVATE lrp::lrp lrp_io PkgConfig::OIIO)
# Only the OIIO entry points leave the plugin: the core library linked into it stays private, so
# it cannot clash with anything the host has loaded.
target_link_options(lrp_oiio_plugin PRIVATE -Wl,--exclude-libs,ALL -Wl,--no-undefined)
install(TARGETS lrp_oiio_plugin LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/lrpnoise/plugins)

# Tiles per second through the ImageCache, procedural against baked (docs/plugin.md).
add_executable(lrp_plugin_bench bench/plugin_bench.cpp)
target_link_libraries(lrp_plugin_bench PRIVATE PkgConfig::OIIO Threads::Threads)
target_compile_definitions(lrp_plugin_bench PRIVATE LRP_PLUGIN_DIR="$<TARGET_FILE_DIR:lrp_oiio_plugin>")
add_dependencies(lrp_plugin_bench lrp_oiio_plugin)

if(LRP_BUILD_TESTS)
  add_subdirectory(test)
endif()
