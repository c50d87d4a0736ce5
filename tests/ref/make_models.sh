#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Writes the golden models of tests/ref/README.md from the bundled examples with the lrpnoise
# of a build: bash tests/ref/make_models.sh BUILD_DIR. Run only when the model format or the
# analysis is meant to change them; then `BUILD_DIR/tests/lrp_golden write tests/ref`.
set -euo pipefail
build="$(cd "$1" && pwd)"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
data="$here/../../data"
lrp="$build/cli/lrpnoise"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
crop() { oiiotool "$1" --cut "$2" --origin +0+0 --fullpixels -o "$3"; }
/usr/bin/python3 "$here/../../tools/colour_example.py" "$data" "$tmp/composite.png"
crop "$data/gravel.png" 96x80+200+150 "$tmp/gravel.png"
crop "$data/grass.png" 128x128+64+32 "$tmp/grass.png"
crop "$tmp/composite.png" 112x112+300+280 "$tmp/colour.png"
crop "$data/brick.png" 128x128+100+100 "$tmp/brick.png"
crop "$data/textures/tiles_subway_green_160.png" 112x112+8+8 "$tmp/subway.png"
"$lrp" analyze "$tmp/gravel.png" -o "$here/grey_r0.lrp" --structure 0 --histogram off --seed 7
"$lrp" analyze "$tmp/grass.png" -o "$here/grey_r03_turbulence.lrp" --structure 0.3 --histogram off --seed 7
"$lrp" analyze "$tmp/colour.png" -o "$here/colour_r03.lrp" --structure 0.3 --histogram off --seed 7
"$lrp" analyze "$tmp/brick.png" -o "$here/grey_hist_auto.lrp" --seed 7
"$lrp" analyze "$tmp/colour.png" -o "$here/colour_hist_auto.lrp" --seed 7
"$lrp" analyze "$tmp/subway.png" -o "$here/lattice_r1.lrp" --structure 1 --seed 7
# Stress models: a steep table (6 grey levels), a strongly skewed table at r = 0 (a crop cubed:
# mostly dark, sparse highlights), a palette with coordinate tables, noise and turbulence
# (r = 0.5), a lattice shift grid of large, unequal cells (r = 1).
crop "$data/gravel.png" 96x96+300+300 "$tmp/gravel2.png"
oiiotool "$tmp/gravel2.png" --mulc 0.0196078431 -d uint8 -o "$tmp/levels.png"
oiiotool "$tmp/levels.png" --mulc 51 -d uint8 -o "$tmp/steps.png"
oiiotool "$data/brick.png" --cut 96x96+200+200 --origin +0+0 --fullpixels --powc 3 --mulc 2 -d uint8 -o "$tmp/skewed.png"
crop "$data/textures/marble_dark_veins_128.png" 112x112+8+8 "$tmp/marble.png"
crop "$data/textures/tiles_mosaic_128.png" 128x128+0+0 "$tmp/mosaic.png"
"$lrp" analyze "$tmp/steps.png" -o "$here/grey_steep_table.lrp" --structure 0.3 --histogram on --seed 7
"$lrp" analyze "$tmp/skewed.png" -o "$here/grey_skewed.lrp" --structure 0 --histogram on --seed 7
"$lrp" analyze "$tmp/marble.png" -o "$here/colour_tables_turbulence.lrp" --structure 0.5 --seed 7
"$lrp" analyze "$tmp/mosaic.png" -o "$here/shift_large.lrp" --structure 1 --seed 7
