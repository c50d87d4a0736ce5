# SPDX-License-Identifier: BSD-3-Clause
# Plugins, one folder each: the OpenImageIO reader (named as OpenImageIO names its own,
# <format>.imageio/) and the Blender add-on (blender/).
if(LRP_BUILD_OIIO_PLUGIN)
  add_subdirectory(lrp.imageio)
endif()
if(LRP_BUILD_BLENDER_ADDON AND LRP_BUILD_OSL AND LRP_WITH_OIIO)
  add_subdirectory(blender)
endif()
