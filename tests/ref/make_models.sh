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
