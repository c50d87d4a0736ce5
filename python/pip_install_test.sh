#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# python.pip_install: `pip install .` into a fresh venv, offline (--no-index, --no-build-isolation:
# pip, setuptools, wheel and numpy are Debian's, seen through --system-site-packages), reusing the build
# tree (LRP_PYTHON_BUILD_DIR: only the module's target is brought up to date). Then, from a
# folder that is neither the sources nor the build tree, the installed package must be the one
# imported (its module, its OCIO config) and render what the build tree's module renders.
#   bash pip_install_test.sh SOURCE_DIR BUILD_DIR PYTHON
set -euo pipefail
source="$1" build="$2" python="$3"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
# Without a pip of its own (ensurepip takes 4 s): Debian's (python3-pip) installs into the venv.
"$python" -m venv --system-site-packages --without-pip "$tmp/venv"
LRP_PYTHON_BUILD_DIR="$build" "$tmp/venv/bin/python" -m pip install --quiet --no-build-isolation --no-index \
  --disable-pip-version-check "$source" > "$tmp/pip.log" 2>&1 || { cat "$tmp/pip.log"; exit 1; }
cd "$tmp"
# -P: the current folder is not put on sys.path (nor is PYTHONPATH set): only the venv serves.
env -u PYTHONPATH "$tmp/venv/bin/python" -P - "$tmp/venv" "$source/data/textures/fabric_quilted_grey_96.png" \
  "$tmp/installed.npy" <<'PY'
import os, sys
import numpy as np
import lrpnoise
venv, example, out = sys.argv[1:]
where = os.path.realpath(lrpnoise.__file__)
assert where.startswith(os.path.realpath(venv) + os.sep), "imported from " + where
module = os.path.realpath(lrpnoise._lrpnoise.__file__)
assert module.startswith(os.path.realpath(venv) + os.sep), "module from " + module
config = os.path.realpath(lrpnoise.ocio_config())
assert config == os.path.join(os.path.dirname(module), "ocio", "config.ocio"), "OCIO config " + config
assert os.path.exists(os.path.join(os.path.dirname(where), "__init__.pyi")), "no type stubs installed"
model = lrpnoise.analyze(example, cosines=30)
image = model.render(48, 40, origin=(3, 5))
assert image.shape == (40, 48, 1) and image.dtype == np.float32 and np.isfinite(image).all()
np.save(out, image)
print("installed: %s, config %s" % (where, config))
PY
# The same analysis and render by the build tree's module: the same bits.
PYTHONPATH="$build/python" "$python" -P - "$source/data/textures/fabric_quilted_grey_96.png" "$tmp/installed.npy" <<'PY'
import sys
import numpy as np
import lrpnoise
example, installed = sys.argv[1:]
image = lrpnoise.analyze(example, cosines=30).render(48, 40, origin=(3, 5))
assert np.array_equal(image.view(np.uint32), np.load(installed).view(np.uint32)), "the installed module differs"
print("build tree: the same %s pixels" % (image.shape,))
PY
