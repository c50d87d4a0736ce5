# SPDX-License-Identifier: BSD-3-Clause
"""The build step of `pip install .` (pyproject.toml): CMake builds the target lrpnoise_python
(python/CMakeLists.txt), and the package is its build-tree folder <build>/python/lrpnoise plus the
shipped OCIO config (lrpnoise/ocio/config.ocio, found beside the module: io/colour_spaces.h).

LRP_PYTHON_BUILD_DIR=DIR: a configured build tree (LRP_BUILD_PYTHON=ON, the same Python) is
brought up to date for that target only, so nothing is compiled twice. Unset: a tree of its own
in build-pip/ (the module and the libraries it links, no tests, no plugin; the Embree renderer for Model.trace() where its packages are found), configured with this
Python. Setuptools' own files go under that tree, not into the sources.
"""
import os
import re
import shutil
import subprocess
import sys
import sysconfig

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = os.path.dirname(os.path.abspath(__file__))


def version():
    with open(os.path.join(ROOT, "CMakeLists.txt"), encoding="utf-8") as f:
        return re.search(r"project\(lrpnoise VERSION ([0-9.]+)", f.read()).group(1)


def cmake_tree():
    """The build tree to use, and whether it is the caller's (reused) or this build's own."""
    given = os.environ.get("LRP_PYTHON_BUILD_DIR")
    if given:
        return os.path.abspath(given), True
    return os.path.join(ROOT, "build-pip"), False


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        tree, reused = cmake_tree()
        if reused:
            cache = os.path.join(tree, "CMakeCache.txt")
            if not os.path.exists(cache):
                sys.exit("setup.py: LRP_PYTHON_BUILD_DIR=%s is not a configured build tree" % tree)
            with open(cache, encoding="utf-8") as f:
                if not re.search(r"^LRP_BUILD_PYTHON:BOOL=ON$", f.read(), re.M):
                    sys.exit("setup.py: %s is configured with LRP_BUILD_PYTHON off" % tree)
        else:
            subprocess.check_call(["cmake", "-S", ROOT, "-B", tree, "-G", "Ninja", "-DCMAKE_BUILD_TYPE=Release",
                                   "-DLRP_BUILD_PYTHON=ON", "-DLRP_BUILD_TESTS=OFF", "-DLRP_BUILD_OIIO_PLUGIN=OFF",
                                   "-DLRP_BUILD_GLSL=OFF", "-DLRP_BUILD_OSL=OFF",
                                   "-DPython3_EXECUTABLE=" + sys.executable])
        jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL", "2")
        subprocess.check_call(["cmake", "--build", tree, "--target", "lrpnoise_python", "-j", jobs])
        built = os.path.join(tree, "python", "lrpnoise")
        suffix = sysconfig.get_config_var("EXT_SUFFIX")
        module = os.path.join(built, "_lrpnoise" + suffix)
        if not os.path.exists(module):
            sys.exit("setup.py: %s has no _lrpnoise%s: was it configured for another Python than %s?"
                     % (built, suffix, sys.executable))
        target = self.get_ext_fullpath(ext.name)
        os.makedirs(os.path.dirname(target), exist_ok=True)
        shutil.copyfile(module, target)
        # The shipped config, where the module looks first (its folder's ocio/).
        ocio = os.path.join(os.path.dirname(target), "ocio")
        os.makedirs(ocio, exist_ok=True)
        shutil.copyfile(os.path.join(ROOT, "data", "ocio", "config.ocio"), os.path.join(ocio, "config.ocio"))


tree, _ = cmake_tree()
work = os.path.join(tree, "python", "setuptools")
os.makedirs(work, exist_ok=True)
setup(
    version=version(),
    packages=["lrpnoise"],
    package_dir={"lrpnoise": "python/lrpnoise"},
    package_data={"lrpnoise": ["__init__.pyi", "py.typed"]},
    ext_modules=[Extension("lrpnoise._lrpnoise", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    options={"build": {"build_base": work}, "egg_info": {"egg_base": work}},
    zip_safe=False,
)
