# SPDX-License-Identifier: BSD-3-Clause
"""Turntables and UDIM sets on a render farm (docs/farm.md).

A farm job for `lrpnoise trace --turntable N` or `lrpnoise render --udim LIST`: one layer of frames
(or of UDIM tiles) in chunks, each task the CLI itself on its chunk, and a dependent layer that
assembles a contact sheet of the frames with oiiotool. The frames are pure functions of their
inputs and written then renamed, so tasks may run anywhere, in any order, and a killed task's retry
gives the same bits (every task runs with --resume).

    python3 -m lrpnoise.farm opencue -o JOB.xml [--chunk N] [--show S] [--service S] [--cores N] \\
        -- trace --model M.lrp --turntable 64 -o /shared/tt.####.exr
    python3 -m lrpnoise.farm tasks [--chunk N] -- render M.lrp --udim 1001-1010 --texels 1024 -o /shared/set.<UDIM>.exr

`opencue` writes an OpenCue job spec with pyoutline (PyPI opencue-pyoutline, which needs no
Cuebot to serialise); `tasks` prints each task's command line, for any other farm. The functions
plan(), opencue_job() and task_commands() are the same from Python. Errors are one line:
ValueError from the functions, exit status 2 from the command.
"""
import argparse
import math
import os
import re
import shlex
import sys
import tempfile

__all__ = ["FarmPlan", "FarmLayer", "plan", "opencue_job", "task_commands", "frame_spec", "main"]

# Cuebot's dispatch tokens (substituted in a layer's command): the first and last frame of the
# task's chunk.
FRAME_START = "#FRAME_START#"
FRAME_END = "#FRAME_END#"


class FarmLayer:
    """A layer: `frames` (ascending frame or tile numbers) in chunks of `chunk`, each task running
    `command` with FRAME_START and FRAME_END replaced by its chunk's first and last frame."""

    def __init__(self, name, frames, chunk, command, cores=None):
        self.name, self.frames, self.chunk, self.command, self.cores = name, frames, chunk, command, cores

    def chunks(self):
        """The tasks' frames, as a farm cuts them: consecutive runs of `chunk` frames."""
        return [self.frames[i:i + self.chunk] for i in range(0, len(self.frames), self.chunk)]

    def task(self, frames):
        """The command of the task over `frames` (one of chunks())."""
        return self.command.replace(FRAME_START, str(frames[0])).replace(FRAME_END, str(frames[-1]))


class FarmPlan:
    """What a job holds: the render layers, the contact sheet's layer (or None) and the files."""

    def __init__(self, kind, layers, sheet, files, sheet_path):
        self.kind, self.layers, self.sheet, self.files, self.sheet_path = kind, layers, sheet, files, sheet_path


def frame_spec(frames):
    """An ascending list of numbers as a farm's frame spec: "1-4", "1001-1003,1011"."""
    runs, start = [], None
    for i, f in enumerate(frames):
        if start is None:
            start = f
        if i + 1 == len(frames) or frames[i + 1] != f + 1:
            runs.append(str(start) if start == f else "%d-%d" % (start, f))
            start = None
    return ",".join(runs)


# Reading the CLI's own arguments -----------------------------------------------------------------

def _option(args, names):
    """(index, value) of the last of `names` in `args` (as "--x v", "--x=v" or, for a short
    name, "-xv" as CLI11 reads it), or (None, None)."""
    found = (None, None)
    for i, a in enumerate(args):
        for n in names:
            if a == n and i + 1 < len(args):
                found = (i, args[i + 1])
            elif a.startswith(n + "=") and n.startswith("--"):
                found = (i, a[len(n) + 1:])
            elif len(n) == 2 and a.startswith(n) and len(a) > 2 and not a.startswith("--"):
                found = (i, a[2:])
    return found


def _absolute(args):
    """`args` with -o's pattern and every argument that names an existing file made absolute:
    a farm's hosts run tasks in folders of their own."""
    out = []
    for i, a in enumerate(args):
        prev = args[i - 1] if i else ""
        if prev in ("-o", "--output") or (not a.startswith("-") and os.path.exists(a)):
            a = os.path.abspath(a)
        elif a.startswith("--output="):
            a = "--output=" + os.path.abspath(a[len("--output="):])
        elif a.startswith("-o") and len(a) > 2 and not a.startswith("--"):
            a = "-o" + os.path.abspath(a[2:])
        out.append(a)
    return out


def _without(args, names, flags=()):
    """`args` without the options `names` (and their values) and the flags `flags`."""
    out, skip = [], False
    for a in args:
        if skip:
            skip = False
            continue
        if a in names:
            skip = True
            continue
        if any(a.startswith(n + "=") for n in names if n.startswith("--")) or a in flags:
            continue
        out.append(a)
    return out


def _positive(text, what):
    try:
        v = int(text)
    except (TypeError, ValueError):
        v = 0
    if v < 1:
        raise ValueError("%s must be a positive integer, not %r" % (what, text))
    return v


def _udim_tiles(text):
    """The tiles of a --udim list: "1001-1010", "1001,1002,1011" or both (io/udim.h's rules)."""
    tiles = set()
    for part in text.split(","):
        m = re.fullmatch(r"\s*(\d+)\s*(?:-\s*(\d+)\s*)?", part)
        if not m:
            raise ValueError("--udim %r is not a list of tiles such as 1001-1010 or 1001,1002,1011" % text)
        a, b = int(m.group(1)), int(m.group(2) or m.group(1))
        if not (1001 <= a <= b <= 1999):
            raise ValueError("--udim %r: tiles run from 1001 to 1999, a range from low to high" % text)
        tiles.update(range(a, b + 1))
    return sorted(tiles)


def _frame_path(pattern, frame):
    """The file a frame of `pattern` goes to: the last run of '#' as the zero-padded number
    (trace), or <UDIM> as the tile (render)."""
    if "<UDIM>" in pattern:
        return pattern.replace("<UDIM>", str(frame))
    runs = list(re.finditer(r"#+", pattern))
    if not runs:
        return pattern
    r = runs[-1]
    return pattern[:r.start()] + str(frame).zfill(len(r.group(0))) + pattern[r.end():]


def _sheet_default(pattern):
    if "<UDIM>" in pattern:
        return pattern.replace("<UDIM>", "sheet")
    runs = list(re.finditer(r"#+", pattern))
    if not runs:
        base, ext = os.path.splitext(pattern)
        return base + ".sheet" + ext
    r = runs[-1]
    return pattern[:r.start()] + "sheet" + pattern[r.end():]


def plan(command, chunk=1, cores=None, lrpnoise="lrpnoise", oiiotool="oiiotool", sheet="", sheet_size=(256, 256)):
    """The layers of a farm job for the CLI arguments `command` (["trace", ...] with --turntable,
    or ["render", ...] with --udim, both with -o). `chunk`: frames or tiles per task; `cores`: the
    threads each task uses (passed as --threads unless the arguments have it); `sheet`: the contact
    sheet's path ("" for the default beside the frames, None for no sheet layer)."""
    command = [str(a) for a in command]
    if not command or command[0] not in ("trace", "render"):
        raise ValueError("the command must be trace ... or render ..., not %r" % (" ".join(command) or "nothing"))
    kind, args = command[0], _absolute(command[1:])
    chunk = _positive(chunk, "--chunk")
    if cores is not None:
        cores = _positive(cores, "--cores")
    _, output = _option(args, ["-o", "--output"])
    if not output:
        raise ValueError("the %s command has no -o: the farm needs the frames' file pattern" % kind)
    if kind == "trace":
        _, turntable = _option(args, ["--turntable"])
        count = _positive(turntable, "--turntable") if turntable is not None else 1
        _, asked = _option(args, ["--frames"])
        first, last = 1, count
        if asked is not None:
            m = re.fullmatch(r"(\d+)(?:-(\d+))?", asked.strip())
            if not m or int(m.group(2) or m.group(1)) < int(m.group(1)):
                raise ValueError("--frames %r is not A-B or A" % asked)
            first, last = int(m.group(1)), int(m.group(2) or m.group(1))
            if first < 1 or last > count:
                raise ValueError("--frames %s is outside the turntable's frames 1-%d" % (asked, count))
        if count > 1 and "#" not in output:
            raise ValueError("-o %s has no #### for the frame number of a %d-frame turntable" % (output, count))
        runs = [list(range(first, last + 1))]
        base = _without(args, ["--frames"], ["--resume"])
        token = ["--frames", FRAME_START + "-" + FRAME_END]
        layer_name = "frames"
    else:
        _, udim = _option(args, ["--udim"])
        if udim is None:
            raise ValueError("the render command has no --udim: a farm job renders a UDIM set")
        if "<UDIM>" not in output:
            raise ValueError("-o %s has no <UDIM> for the tile number" % output)
        tiles = _udim_tiles(udim)
        # A chunk's command names a range of tiles, so a layer holds one run of consecutive tiles.
        runs, run = [], []
        for t in tiles:
            if run and t != run[-1] + 1:
                runs.append(run)
                run = []
            run.append(t)
        runs.append(run)
        base = _without(args, ["--udim"], ["--resume"])
        token = ["--udim", FRAME_START + "-" + FRAME_END]
        layer_name = "tiles"
    if cores is not None and _option(base, ["--threads"])[0] is None:
        base += ["--threads", str(cores)]
    # The tokens stay bare (shlex would quote '#'), the rest is quoted for the task's shell.
    template = " ".join([shlex.join([lrpnoise, kind] + base), token[0], token[1], "--resume"])
    layers = []
    for r in runs:
        name = layer_name if len(runs) == 1 else "%s_%d_%d" % (layer_name, r[0], r[-1])
        layers.append(FarmLayer(name, r, chunk, template, cores))
    frames = [f for r in runs for f in r]
    files = [_frame_path(output, f) for f in frames]
    sheet_layer, sheet_path = None, None
    if sheet is not None:
        sheet_path = os.path.abspath(sheet or _sheet_default(output))
        # At most 64 frames, evenly spaced, so that the sheet and its command stay small.
        shown = files if len(files) <= 64 else [files[round(i * (len(files) - 1) / 63)] for i in range(64)]
        columns = max(1, math.ceil(math.sqrt(len(shown))))
        rows = math.ceil(len(shown) / columns)
        ops = [oiiotool]
        for f in shown:
            # A frame's colour is R, G, B (and A, AOVs); a UDIM tile's is R, G, B or a grey
            # model's Y (with its AOVs): its channels stay as they are.
            ops += [f] + (["--ch", "R,G,B"] if kind == "trace" else []) + ["--fit", "%dx%d" % sheet_size]
        base, ext = os.path.splitext(sheet_path)
        partial = base + ".partial" + ext
        ops += ["--mosaic", "%dx%d" % (columns, rows), "-o", partial]
        # Written then renamed, as the frames are.
        sheet_cmd = shlex.join(ops) + " && " + shlex.join(["mv", "-f", "--", partial, sheet_path])
        sheet_layer = FarmLayer("sheet", [frames[0]], 1, sheet_cmd, None)
    return FarmPlan(kind, layers, sheet_layer, files, sheet_path)


def task_commands(p):
    """Every task's command line of the plan `p`, in order (the sheet's last): what any farm runs."""
    out = [layer.task(c) for layer in p.layers for c in layer.chunks()]
    if p.sheet is not None:
        out.append(p.sheet.task(p.sheet.frames))
    return out


# OpenCue -----------------------------------------------------------------------------------------

def opencue_job(command, output=None, name=None, show="lrpnoise", shot="assets", user=None, facility="local",
                service="shell", cores=None, memory=None, chunk=1, priority=1, max_retries=2, lrpnoise="lrpnoise",
                oiiotool="oiiotool", sheet="", sheet_size=(256, 256)):
    """The OpenCue job spec (cjsl XML, as pyoutline writes it) of plan(command, ...): a layer per
    run of frames or tiles with `chunk`, `cores`, `memory` and `service`, and the contact sheet's
    layer depending on all of them. Written to `output` (then renamed) when given; returned."""
    command = [str(a) for a in command]
    p = plan(command, chunk=chunk, cores=cores, lrpnoise=lrpnoise, oiiotool=oiiotool, sheet=sheet,
             sheet_size=sheet_size)
    if name is None:
        stem = os.path.basename(_option(command[1:], ["-o", "--output"])[1])
        name = re.sub(r"[^A-Za-z0-9_.-]+", "_", stem.split(".")[0] or "lrpnoise") + "_" + p.kind
    if not re.fullmatch(r"[A-Za-z0-9_.-]+", name or ""):
        raise ValueError("--name %r: a job name is letters, digits, '_', '.' and '-'" % name)
    for what, value in (("--show", show), ("--shot", shot), ("--service", service), ("--facility", facility)):
        if not re.fullmatch(r"[A-Za-z0-9_.-]+", str(value)):
            raise ValueError("%s %r: letters, digits, '_', '.' and '-'" % (what, value))
    try:
        import logging
        import outline
        import outline.modules.shell
        from outline.cuerun import OutlineLauncher
    except ImportError as e:
        raise ValueError("pyoutline is not installed (pip install opencue-pyoutline): %s" % e) from None
    logging.getLogger("outline").setLevel(logging.ERROR)

    saved_shot = os.environ.get("SHOT")
    saved_session = outline.config.get("outline", "session_dir")
    with tempfile.TemporaryDirectory(prefix="lrpnoise_farm_") as session:
        # pyoutline sets up a session folder for pycuerun; the tasks here run the CLI itself
        # (serialize(use_pycuerun=False)), so it is a throwaway.
        outline.config.set("outline", "session_dir", session)
        try:
            all_frames = [f for layer in p.layers for f in layer.frames]
            ol = outline.Outline(name, show=show, shot=shot, user=user or None, frame_range=frame_spec(all_frames))
            renders = []
            for layer in p.layers:
                args = {"command": layer.command, "chunk": layer.chunk, "range": frame_spec(layer.frames),
                        "service": service}
                if layer.cores:
                    args["threads"] = layer.cores
                if memory:
                    args["memory"] = memory
                shell = outline.modules.shell.Shell(layer.name, **args)
                ol.add_layer(shell)
                renders.append(shell)
            if p.sheet is not None:
                sheet_layer = outline.modules.shell.Shell("sheet", command=p.sheet.command, chunk=1,
                                                          range=frame_spec(p.sheet.frames), service=service)
                sheet_layer.set_type("Util")
                for r in renders:
                    sheet_layer.depend_all(r)
                ol.add_layer(sheet_layer)
            flags = {"priority": int(priority), "maxretries": int(max_retries), "nomail": True}
            if user:
                flags["user"] = user
            launcher = OutlineLauncher(ol, **flags)
            launcher.set_flag("facility", facility)
            xml = launcher.serialize(use_pycuerun=False)
        except ValueError:
            raise
        except Exception as e:  # pyoutline's own exceptions: one line, as the others
            raise ValueError("pyoutline: %s: %s" % (type(e).__name__, e)) from None
        finally:
            outline.config.set("outline", "session_dir", saved_session)
            if saved_shot is None:
                os.environ.pop("SHOT", None)
            else:
                os.environ["SHOT"] = saved_shot
    if output:
        folder = os.path.dirname(os.path.abspath(output))
        fd, tmp = tempfile.mkstemp(prefix=".lrpnoise_job_", dir=folder)
        try:
            with os.fdopen(fd, "w") as f:
                f.write(xml)
            # mkstemp's file is the owner's only; a job spec is read by the farm's submitters.
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(tmp, 0o666 & ~umask)
            os.replace(tmp, output)
        except BaseException:
            os.unlink(tmp)
            raise
    return xml


# The command -------------------------------------------------------------------------------------

def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    if "--" in argv:
        i = argv.index("--")
        own, command = argv[:i], argv[i + 1:]
    else:
        own, command = argv, []
    ap = argparse.ArgumentParser(prog="python3 -m lrpnoise.farm",
                                 description="Farm jobs for lrpnoise trace --turntable and render --udim (docs/farm.md)")
    sub = ap.add_subparsers(dest="farm", required=True)
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--chunk", default=1, help="frames or tiles per task (default 1)")
    common.add_argument("--cores", default=None, help="cores a task takes (its --threads)")
    common.add_argument("--lrpnoise", default="lrpnoise", help="the CLI as the farm's hosts find it")
    common.add_argument("--oiiotool", default="oiiotool", help="oiiotool as the farm's hosts find it")
    common.add_argument("--sheet", default="", help="the contact sheet's path (default: beside the frames)")
    common.add_argument("--no-sheet", action="store_true", help="no contact sheet layer")
    cue = sub.add_parser("opencue", parents=[common], help="write an OpenCue job spec (pyoutline)")
    cue.add_argument("-o", "--output", required=True, help="the job spec to write (.xml)")
    cue.add_argument("--name", default=None, help="the job's name (default: from -o of the command)")
    cue.add_argument("--show", default="lrpnoise")
    cue.add_argument("--shot", default="assets")
    cue.add_argument("--user", default=None, help="default: the current user")
    cue.add_argument("--facility", default="local")
    cue.add_argument("--service", default="shell", help="the layers' OpenCue service")
    cue.add_argument("--memory", default=None, help="memory a task reserves, as OpenCue writes it (e.g. 4g)")
    cue.add_argument("--priority", default=1, type=int)
    cue.add_argument("--max-retries", default=2, type=int)
    sub.add_parser("tasks", parents=[common], help="print each task's command line")
    try:
        a = ap.parse_args(own)
    except SystemExit as e:
        return int(e.code or 0)
    sheet = None if a.no_sheet else a.sheet
    try:
        if a.farm == "tasks":
            for line in task_commands(plan(command, chunk=a.chunk, cores=a.cores, lrpnoise=a.lrpnoise,
                                           oiiotool=a.oiiotool, sheet=sheet)):
                print(line)
        else:
            opencue_job(command, a.output, name=a.name, show=a.show, shot=a.shot, user=a.user, facility=a.facility,
                        service=a.service, cores=a.cores, memory=a.memory, chunk=a.chunk, priority=a.priority,
                        max_retries=a.max_retries, lrpnoise=a.lrpnoise, oiiotool=a.oiiotool, sheet=sheet)
            print("%s: OpenCue job for lrpnoise %s" % (a.output, command[0]))
    except (ValueError, OSError) as e:
        print("lrpnoise.farm: error: %s" % e, file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
