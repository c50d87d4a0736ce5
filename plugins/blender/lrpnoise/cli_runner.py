# SPDX-License-Identifier: BSD-3-Clause
"""The project's CLI, run from the add-on: where it is, and analyse + export-osl with one-line
errors. No bpy here, so that the add-on's Blender side only arranges nodes."""
import os
import shlex
import shutil
import subprocess

# Analysis of a 256 px example takes about 3 s; a stuck or huge one must not freeze Blender.
TIMEOUT_S = 300


class LrpError(Exception):
    """A failure the user can act on, as one line (shown as a Blender report)."""


def find_cli(configured):
    """The lrpnoise executable: `configured` (the add-on's preference) when set, else on PATH."""
    if configured:
        path = os.path.abspath(os.path.expanduser(configured))
        if not (os.path.isfile(path) and os.access(path, os.X_OK)):
            raise LrpError("the lrpnoise CLI set in the add-on's preferences is not an executable file: %s" % path)
        return path
    found = shutil.which("lrpnoise")
    if not found:
        raise LrpError("the lrpnoise CLI is not on PATH; install it or set its path in the add-on's preferences")
    return found


def _run(cli, args):
    try:
        r = subprocess.run([cli, *args], capture_output=True, text=True, timeout=TIMEOUT_S,
                           stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired:
        raise LrpError("lrpnoise %s took more than %d s and was stopped" % (args[0], TIMEOUT_S)) from None
    except OSError as e:
        raise LrpError("could not run %s: %s" % (cli, e.strerror or e)) from None
    if r.returncode != 0:
        # The CLI's errors are one line "lrpnoise: error: ..." on stderr (docs/cli.md).
        lines = [line for line in r.stderr.splitlines() if line.strip()]
        message = lines[-1] if lines else "exit status %d" % r.returncode
        for prefix in ("lrpnoise: error: ", "lrpnoise: "):
            if message.startswith(prefix):
                message = message[len(prefix):]
                break
        raise LrpError(message)
    return r.stdout + r.stderr


def split_options(text):
    """The user's extra analyze options as arguments; a malformed string is the user's error."""
    try:
        return shlex.split(text or "")
    except ValueError as e:
        raise LrpError("the analysis options cannot be read (%s): %s" % (e, text)) from None


def analyse_and_export(cli, image, model, shader, max_kb, options):
    """Analyses `image` into `model` with `options` (and the size budget `max_kb`, which keeps the
    shader's literal tables practical), then writes the OSL shader `shader`. Returns the analysis'
    summary line. Both files are written by the CLI, which writes then renames."""
    args = ["analyze", image, "-o", model]
    extra = split_options(options)
    if not any(a == "--max-kb" or a.startswith("--max-kb=") for a in extra):
        args += ["--max-kb", "%g" % max_kb]
    summary = _run(cli, args + extra)
    _run(cli, ["export-osl", model, "-o", shader])
    return summary.strip().splitlines()[-1] if summary.strip() else ""
