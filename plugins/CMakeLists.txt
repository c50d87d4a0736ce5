# SPDX-License-Identifier: BSD-3-Clause
# Plugins, one folder each, named as OpenImageIO names its own (<format>.imageio/).
add_subdirectory(lrp.imageio)
