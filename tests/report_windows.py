#!/usr/bin/env python3
"""Rates compared across load cases are fitted over the cycles all of them have.

A report may hold a 100-cycle case beside a 20-cycle one (an extended case, or
one law run longer). Each fitted over the last half of its own cycles, a
decayed creep (cycles 51-100) would stand beside a transient (cycles 11-20).
Synthetic cases with known γ_N(N) check Fig. 6's law-B-over-law-A ratio and
Fig. 7's convergence verdict against the values of the shared window.

usage: report_windows.py OUT_DIR   (exit 0 = pass)
"""
import math
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "validation", "figures"))
import _common  # noqa: E402
import fig06  # noqa: E402
import fig07  # noqa: E402


class FakeCase:
    """What the figure modules read of a finished load case: γ_N rises by `early` per cycle up to cycle 20 and
    by `late` per cycle after it."""

    def __init__(self, model, tags, amplitude, cycles, early, late, t0_ts=4000.0, seed=1):
        self.model, self.tags, self.seed = model, set(tags), seed
        self.kind, self.done = "ratchet", True
        self.params = {"amplitude": amplitude, "cycles": cycles, "t0_ts": t0_ts, "cells": 20, "fit_from": 0.5}
        n = np.arange(1, cycles + 1, dtype=float)
        gamma = early * np.minimum(n, 20) + late * np.maximum(n - 20, 0)
        self._cycles = {"N": n, "gamma_N": gamma + 1e-15 * np.sin(n)}  # not exactly straight: a finite s.e.

    def cycles(self):
        return self._cycles


def target(targets, key, model):
    return next(t for t in targets if t.key == key and t.model == model)


def main():
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    failures = []

    def check(ok, what):
        print(("ok   " if ok else "FAIL ") + what)
        if not ok:
            failures.append(what)

    # rate_fit: a shared window of 20 cycles fits cycles 11-20 of a 100-cycle case
    long = FakeCase("lawA-cs", {"fig06"}, 0.424, 100, 1e-6, 1e-9)
    check(math.isclose(_common.rate_fit(long, cycles=20).slope, 1e-6, rel_tol=1e-6),
          "rate_fit(cycles=20) of a 100-cycle case is its rate over cycles 11-20")
    check(math.isclose(_common.rate_fit(long).slope, 1e-9, rel_tol=1e-4),
          "rate_fit() of a 100-cycle case is its rate over cycles 51-100")
    check(_common.rate_fit(long, cycles=20).window == (11.0, 20.0), "the shared window is cycles 11-20")

    # Fig. 6: law B (20 cycles, 2e-6 per cycle) over law A (100 cycles: 1e-6 per cycle up to 20, then 1e-9)
    cases = [long, FakeCase("lawA-cs", {"fig06"}, 0.1, 100, 1e-7, 1e-10),
             FakeCase("lawB-cs", {"fig06"}, 0.424, 20, 2e-6, 0.0), FakeCase("lawB-cs", {"fig06"}, 0.1, 20, 2e-7, 0.0)]
    t6 = fig06.plot(cases, out)
    ratio = target(t6, "fig06.ratio", "lawB-cs").measured
    check("0.424: 2 " in ratio + " " and "cycles 11–20" in ratio,
          f"Fig. 6 law B / law A at 0.424 p0 is 2 over cycles 11-20 (measured: {ratio})")
    mono = target(t6, "fig06.monotonic", "lawA-cs").measured
    check("cycles 51–100" in mono, f"law A's own amplitudes (all 100 cycles) share cycles 51-100 ({mono})")

    # Fig. 7: t0/t_s 2000 run 20 cycles, 4000 run 100; over cycles 11-20 both creep at 1e-6: converged
    cases = [FakeCase("lawA-cs", {"fig07"}, 0.424, 20, 1e-6, 0.0, t0_ts=2000.0),
             FakeCase("lawA-cs", {"fig07"}, 0.424, 100, 1e-6, 1e-9, t0_ts=4000.0)]
    conv = target(fig07.plot(cases, out), "fig07.converged", "lawA-cs")
    check(conv.status == _common.PASS and "cycles 11–20" in conv.measured,
          f"Fig. 7 compares the periods over cycles 11-20: {conv.status} ({conv.measured})")

    print(f"{len(failures)} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
