# SPDX-License-Identifier: BSD-3-Clause
# The Blender add-on (lrpnoise/, an extension for Blender 4.2+) is Python: nothing to build here.
# `lrp_blender_addon` makes its zip with Blender's own extension tool when a bpy Python is known;
# the test (test/addon_test.py) builds, validates and installs the zip itself.
if(lrp_bpy)
  get_filename_component(lrp_bpy_site ${lrp_bpy} DIRECTORY)
  file(GLOB lrp_blender_ext ${lrp_bpy_site}/../lib/python3*/site-packages/bpy/*/scripts/addons_core/bl_pkg/cli/blender_ext.py)
  if(lrp_blender_ext)
    list(GET lrp_blender_ext 0 lrp_blender_ext)
    add_custom_target(lrp_blender_addon
      COMMAND ${lrp_bpy} ${lrp_blender_ext} build --source-dir ${CMAKE_CURRENT_SOURCE_DIR}/lrpnoise
              --output-filepath ${CMAKE_CURRENT_BINARY_DIR}/lrpnoise-blender.zip
      COMMENT "The Blender add-on's zip: ${CMAKE_CURRENT_BINARY_DIR}/lrpnoise-blender.zip")
  endif()
  if(LRP_BUILD_TESTS)
    add_test(NAME blender.addon COMMAND ${lrp_bpy} ${CMAKE_CURRENT_SOURCE_DIR}/test/addon_test.py
                                        $<TARGET_FILE:lrpnoise> --artifacts ${CMAKE_BINARY_DIR}/test_artifacts/blender)
    set_tests_properties(blender.addon PROPERTIES TIMEOUT 600)
  endif()
endif()
