# SPDX-License-Identifier: BSD-3-Clause
"""python.threads_test: render() and sample() release the GIL: while one Python thread is in a
call, another keeps running Python code (the largest pause it sees inside the call is a small
share of the call), and calls on two threads get the bits a lone call gets. Nothing is timed
against a speed: only whether the second thread is held for the whole call. ctest runs it alone
(RUN_SERIAL).

Run as: python3 -P python/threads_test.py (PYTHONPATH, LRPNOISE, LRP_DATA: see tests/support/python_support.py)
"""
import os
import sys
import threading
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "support"))
from python_support import Case, bits, example, main  # noqa: E402

import lrpnoise  # noqa: E402

# With the GIL held, the other thread stops for the whole call (a pause of 100% of it); released,
# its pauses are the scheduler's (milliseconds against a call of a quarter second).
MAX_PAUSE = 0.5


def largest_pause(call):
    """The longest stretch, as a share of `call`'s own duration, during which the calling
    thread's neighbour could not run any Python while `call()` ran on a second thread."""
    span = {}

    def work():
        span["begin"] = time.perf_counter()
        call()
        span["end"] = time.perf_counter()

    th = threading.Thread(target=work)
    ticks = []
    th.start()
    while th.is_alive():
        ticks.append(time.perf_counter())
        for _ in range(200):  # a little Python between ticks
            pass
    th.join()
    begin, end = span["begin"], span["end"]
    inside = [begin] + [t for t in ticks if begin < t < end] + [end]
    return max(b - a for a, b in zip(inside, inside[1:])) / (end - begin), end - begin


class ReleasesTheGil(Case):
    @classmethod
    def setUpClass(cls):
        # With its random phase: a call of a quarter second or so.
        cls.model = lrpnoise.analyze(example("fabric_quilted_grey_96.png"), structure=0.3)

    def check(self, what, call):
        """`call(k)` leaves the GIL to other threads, and two threads get a lone call's bits."""
        pause, seconds = largest_pause(lambda: call(0))
        print("[threads] %s: the other thread's longest pause %.1f%% of the call (%.3f s)"
              % (what, 100 * pause, seconds), file=sys.stderr)
        self.assertLess(pause, MAX_PAUSE)
        results = [None, None]

        def work(k):
            results[k] = call(k)

        threads = [threading.Thread(target=work, args=(k,)) for k in range(2)]
        for th in threads:
            th.start()
        for th in threads:
            th.join()
        for k in range(2):
            self.assertTrue(np.array_equal(bits(results[k]), bits(call(k))))

    def test_render_releases_the_gil(self):
        self.check("a 2048^2 render", lambda k: self.model.render(2048, 2048, origin=(k * 5000, 0), threads=1))

    def test_sample_releases_the_gil(self):
        points = np.random.default_rng(1).uniform(-1e4, 1e4, (2, 300000, 2))
        self.check("a sample of 300000 points", lambda k: self.model.sample(points[k], (0.5, 0.5), threads=1))


if __name__ == "__main__":
    main()
