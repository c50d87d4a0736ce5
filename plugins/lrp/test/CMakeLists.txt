# SPDX-License-Identifier: BSD-3-Clause
# The plugin in real clients (iinfo, oiiotool, maketx, idiff, TextureSystem from Python and C++).
foreach(suite Info Pixels Mip Cut Maketx TextureLookups Errors)
  add_test(NAME plugin.${suite}
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/plugin_test.py $<TARGET_FILE:lrpnoise>
                   $<TARGET_FILE_DIR:lrp_oiio_plugin> ${PROJECT_SOURCE_DIR}/data ${suite})
  set_tests_properties(plugin.${suite} PROPERTIES TIMEOUT 600)
endforeach()
