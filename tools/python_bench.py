# SPDX-License-Identifier: BSD-3-Clause
"""What the Python module adds to a render (docs/python.md, "Speed"): `lrpnoise bench` (the C++
render_fast() call, into one frame it reuses) against lrpnoise.Model.render() (the same call,
into a new numpy array each time, the GIL released), on one model, size and thread count, each
timed over at least --seconds (means; the Python median too), and the binding's own cost per call
(a 1 x 1 render). Prints one JSON line. The machine should be otherwise idle: the frame times move
with its load.

    PYTHONPATH=build/python /usr/bin/python3 tools/python_bench.py build/cli/lrpnoise MODEL.lrp \\
        [--size 1200x1200] [--threads N] [--seconds S]
"""
import argparse
import json
import subprocess
import time

import lrpnoise


def python_ms(model, width, height, threads, seconds):
    """Mean and median milliseconds per render, and the number of renders."""
    model.render(width, height, threads=threads)  # warm-up: threads, pages
    times, t0 = [], time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        t = time.perf_counter()
        model.render(width, height, threads=threads)
        times.append(time.perf_counter() - t)
    times.sort()
    return 1e3 * sum(times) / len(times), 1e3 * times[len(times) // 2], len(times)


def call_ms(model, threads):
    """The binding's own cost per call: a 1 x 1 render, its view reused (only the origin moves, as
    tiles of one image) and new (another seed each time: the view's preparation, make_view)."""
    def best(calls):
        times = []
        for call in calls:
            t = time.perf_counter()
            call()
            times.append(time.perf_counter() - t)
        return 1e3 * min(times)
    model.render(1, 1, threads=threads)
    reused = best([lambda k=k: model.render(1, 1, origin=(k, 0), threads=threads) for k in range(50)])
    new = best([lambda k=k: model.render(1, 1, seed=k + 1, threads=threads) for k in range(30)])
    return reused, new


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("lrpnoise")
    parser.add_argument("model")
    parser.add_argument("--size", default="1200x1200")
    parser.add_argument("--threads", type=int, default=0)
    parser.add_argument("--seconds", type=float, default=3.0)
    args = parser.parse_args()
    width, height = map(int, args.size.lower().split("x"))
    bench = subprocess.run([args.lrpnoise, "bench", args.model, "--size", args.size, "--threads", str(args.threads),
                            "--seconds", str(args.seconds)], capture_output=True, text=True, check=True)
    cpp = json.loads(bench.stdout.strip().splitlines()[-1])
    cpp_ms = 1e3 * cpp["seconds"] / cpp["frames"]
    model = lrpnoise.Model.read(args.model)
    ms, median, frames = python_ms(model, width, height, args.threads, args.seconds)
    reused, new = call_ms(model, args.threads)
    print(json.dumps({"size": args.size, "threads": cpp["threads"], "isa": cpp["isa"], "cpp_ms": round(cpp_ms, 2),
                      "cpp_frames": cpp["frames"], "python_ms": round(ms, 2), "python_median_ms": round(median, 2),
                      "python_frames": frames, "overhead_ms": round(ms - cpp_ms, 2),
                      "overhead_percent": round(100 * (ms / cpp_ms - 1), 1), "call_ms_view_reused": round(reused, 3),
                      "call_ms_new_view": round(new, 3)}))


if __name__ == "__main__":
    main()
