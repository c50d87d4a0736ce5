# SPDX-License-Identifier: BSD-3-Clause
"""Models analysed once per build for the command and plugin tests.

`lrpnoise analyze` of a 512 px example takes seconds, and many tests need the same model: each is
analysed once into $LRP_TEST_CACHE (a folder of the build tree, set by CMake) and copied where a
test wants it. The key is the executable (size and time), the example (path, size and time) and
the options, so a rebuilt lrpnoise or a changed example is analysed again. Concurrent suites
write under temporary names and rename, so they never read a partial model. Analysis itself is
tested to be deterministic (cli_test.py, test_model_round_trip_and_deterministic_analysis), which
is what makes the cache sound.
"""
import hashlib
import os
import shutil
import subprocess
import tempfile

_fallback = None


def folder():
    global _fallback
    folder = os.environ.get("LRP_TEST_CACHE")
    if not folder:
        _fallback = _fallback or tempfile.mkdtemp(prefix="lrp_models_")
        folder = _fallback
    os.makedirs(folder, exist_ok=True)
    return folder


def analysed(lrpnoise, image, out, *options, env=None):
    """Copies the model of `lrpnoise analyze image *options` to `out`; returns the analysis's
    CompletedProcess when it ran (None when cached)."""
    st, si = os.stat(lrpnoise), os.stat(image)
    key = "|".join(map(str, (os.path.abspath(lrpnoise), st.st_size, st.st_mtime_ns, os.path.abspath(image),
                             si.st_size, si.st_mtime_ns) + options))
    cached = os.path.join(folder(), hashlib.sha1(key.encode()).hexdigest() + ".lrp")
    result = None
    if not os.path.exists(cached):
        tmp = cached + ".%d.tmp.lrp" % os.getpid()
        result = subprocess.run([lrpnoise, "analyze", image, "-o", tmp, *map(str, options)], capture_output=True,
                                text=True, timeout=600, stdin=subprocess.DEVNULL, env=env)
        if result.returncode != 0:
            return result
        os.replace(tmp, cached)
    shutil.copyfile(cached, out)
    return result


def produced(lrpnoise, args, out, inputs=()):
    """Copies to `out` what `lrpnoise *args` writes at the argument "{out}" (a render, an exported
    shader), made once per build as analysed() makes models: the key is the executable, the
    `inputs` files (path, size, time) and the arguments. Renders and exports are tested to be
    deterministic (cli_test.py), which is what makes the cache sound. Returns the
    CompletedProcess when it ran (None when cached)."""
    st = os.stat(lrpnoise)
    parts = [os.path.abspath(lrpnoise), st.st_size, st.st_mtime_ns]
    for f in inputs:
        sf = os.stat(f)
        parts += [os.path.abspath(f), sf.st_size, sf.st_mtime_ns]
    key = "|".join(map(str, parts + list(args)))
    suffix = os.path.splitext(out)[1]
    cached = os.path.join(folder(), hashlib.sha1(key.encode()).hexdigest() + suffix)
    result = None
    if not os.path.exists(cached):
        tmp = cached + ".%d.tmp%s" % (os.getpid(), suffix)
        result = subprocess.run([lrpnoise, *[tmp if a == "{out}" else str(a) for a in args]], capture_output=True,
                                text=True, timeout=600, stdin=subprocess.DEVNULL)
        if result.returncode != 0:
            return result
        os.replace(tmp, cached)
    shutil.copyfile(cached, out)
    return result
