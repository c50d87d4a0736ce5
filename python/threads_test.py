# SPDX-License-Identifier: BSD-3-Clause
"""python.threads_test: render() and sample() release the GIL: two Python threads, each asking
for one worker thread, finish two calls faster than one thread does them in turn, and get the
bits a lone call gets. ctest runs it alone (RUN_SERIAL), on a machine of 2 cores or more.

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

# With the GIL held the two threads would take as long as the serial calls (1.0); released,
# about 0.5 on two idle cores. 0.8 leaves room for a busy machine, not for a held GIL.
MAX_RATIO = 0.8


def timed_pair(call):
    """(serial seconds, concurrent seconds, the results of the concurrent pair), best of 3."""
    serial = concurrent = float("inf")
    results = [None, None]

    def work(k):
        results[k] = call(k)

    for _ in range(3):
        t = time.perf_counter()
        call(0), call(1)
        serial = min(serial, time.perf_counter() - t)
        threads = [threading.Thread(target=work, args=(k,)) for k in range(2)]
        t = time.perf_counter()
        for th in threads:
            th.start()
        for th in threads:
            th.join()
        concurrent = min(concurrent, time.perf_counter() - t)
    return serial, concurrent, results


class ReleasesTheGil(Case):
    @classmethod
    def setUpClass(cls):
        # With its random phase: a render long enough (0.1 s) to time against threads starting.
        cls.model = lrpnoise.analyze(example("fabric_quilted_grey_96.png"), structure=0.3)

    def setUp(self):
        super().setUp()
        if (os.cpu_count() or 1) < 2:
            self.skipTest("one core: nothing can run concurrently")

    def check(self, what, call):
        """`call(k)` on two Python threads against twice in turn: faster, and the same bits."""
        serial, concurrent, results = timed_pair(call)
        print("[threads] %s, threads=1: serial %.3f s, on two Python threads %.3f s (%.2fx)"
              % (what, serial, concurrent, concurrent / serial), file=sys.stderr)
        self.assertLess(concurrent, MAX_RATIO * serial)
        for k in range(2):
            self.assertTrue(np.array_equal(bits(results[k]), bits(call(k))))

    def test_two_threads_render_concurrently(self):
        self.check("two 1024^2 renders", lambda k: self.model.render(1024, 1024, origin=(k * 5000, 0), threads=1))

    def test_two_threads_sample_concurrently(self):
        points = np.random.default_rng(1).uniform(-1e4, 1e4, (2, 150000, 2))
        self.check("two samples of 150000 points", lambda k: self.model.sample(points[k], (0.5, 0.5), threads=1))

if __name__ == "__main__":
    main()
