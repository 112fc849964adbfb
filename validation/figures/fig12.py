"""Fig. 12: the fraction of sliding contacts n_s(t), short and long time, for several amplitudes."""
import math

import numpy as np

from _common import (FAIL, NOT_MEASURED, PASS, Target, done, fmt, label, models_of, phases,
                     plt, save)

TITLE = "Fig. 12 — fraction of sliding contacts n_s(t)"
PAPER = [
    "“During each loading phase, the number of sliding contacts increases […]. The abrupt reduction in the number "
    "of sliding contacts at the transition from load to unload is reflected by the typical discontinuity in the "
    "stiffness observed under reversal loading. During cyclic loading the number of sliding contacts tends to "
    "decrease, which produces a narrowing of the hysteresis loops. In the long time behavior one can also see that "
    "some contacts reach almost periodically the sliding state even for extremely small loading cycles, leading to "
    "a constant amount of plastic deformation per cycle. Note also that the number of contacts reaching the sliding "
    "conditions is almost the same in both loading and unloading phase.”",
    "Fig. 12 caption: “Fraction of sliding contacts n_s in the short (left) and long time (right) behavior for "
    "different values of Δσ_y/p0: 0.424, 0.0707, 0.00707 and 0.000707.”",
]

PERIODIC = 0.8     # mean correlation of consecutive cycles' n_s profiles
SYMMETRIC = 1.25   # loading/unloading peak ratio within [1/1.25, 1.25]


def profiles(c):
    """n_s(phase) of every complete cycle: a (cycles × rows) array and the cycle numbers."""
    ts = c.timeseries()
    ph = phases(c)
    rows = {}
    for n in range(1, int(ph.cycle.max()) + 1):
        rows[n] = ts["n_s"][ph.cycle == n]
    if not rows:
        return np.zeros((0, 0)), []
    width = max(len(v) for v in rows.values())
    full = [n for n, v in rows.items() if len(v) == width]
    return np.array([rows[n] for n in full]), full


def periodicity(c):
    """Mean Pearson correlation of consecutive cycles' n_s profiles over the fit window (the last half)."""
    prof, ns = profiles(c)
    if len(ns) < 3:
        return math.nan
    start = c.params.get("fit_from", 0.5) * c.params["cycles"]
    sel = [k for k, n in enumerate(ns) if n > start]
    corr = []
    for a, b in zip(sel, sel[1:]):
        x, y = prof[a], prof[b]
        if x.std() > 0 and y.std() > 0:
            corr.append(float(np.corrcoef(x, y)[0, 1]))
    return float(np.mean(corr)) if corr else math.nan


def plot(cases, out_dir):
    targets = []
    models = [m for m in models_of(cases) if done(cases, tag="fig06", kind="ratchet", model=m)]
    if not models:
        return [Target("fig12.periodic", "periodic n_s in the ratcheting regime", NOT_MEASURED, "no finished case")]
    fig, ax = plt.subplots(len(models), 2, figsize=(13, 3.6 * len(models)), squeeze=False)
    styles = ["-", "--", ":", "-."]
    for mi, m in enumerate(models):
        cs = sorted([c for c in done(cases, tag="fig06", kind="ratchet", model=m)], key=lambda c: -c.params["amplitude"])
        first_seed = min(c.seed for c in cs)
        shown = [c for c in cs if c.seed == first_seed]
        for k, c in enumerate(shown):
            ts = c.timeseries()
            x = ts["t"] / (2 * c.params["t0"])
            short = x <= 2
            ax[mi, 0].plot(x[short], ts["n_s"][short], styles[k % 4], lw=1, label=f"Δσ/p0 = {c.params['amplitude']:g}")
            ax[mi, 1].plot(x, ts["n_s"], styles[k % 4], lw=0.7, label=f"Δσ/p0 = {c.params['amplitude']:g}")
        for j, what in enumerate(["short time (cycles 1–2)", "all cycles"]):
            ax[mi, j].set_xlabel("t / 2t0 (cycles)")
            ax[mi, j].set_ylabel("n_s")
            ax[mi, j].set_title(f"{label(m)}, seed {first_seed}: {what}", fontsize=9)
            if ax[mi, j].get_legend_handles_labels()[0]:
                ax[mi, j].legend(fontsize=7)
        # targets: periodicity at every amplitude, the headline at the largest
        per = {}
        for c in cs:
            per.setdefault(c.params["amplitude"], []).append(periodicity(c))
        amps = sorted(per, reverse=True)
        vals = {a: float(np.nanmean(v)) if np.isfinite(v).any() else math.nan for a, v in per.items()}
        head = vals[amps[0]]
        st = NOT_MEASURED if not math.isfinite(head) else (PASS if head >= PERIODIC else FAIL)
        targets.append(Target("fig12.periodic", "n_s periodic in the ratcheting regime", st,
                              "mean correlation of consecutive cycles' n_s(t) over the last half of the cycles: "
                              + ", ".join(f"Δσ/p0 = {a:g}: {fmt(vals[a])}" for a in amps)
                              + f" (verdict at Δσ = {amps[0]:g} p0)",
                              f"correlation ≥ {PERIODIC} at the largest amplitude",
                              "“almost periodically”: 80 % of one cycle's n_s pattern repeats in the next; at small "
                              "amplitudes a few sliding contacts make n_s a noisy step signal, so those are reported "
                              "only", model=m, value=head))
        # decrease of n_s during cycling
        dec = []
        for c in cs:
            prof, ns = profiles(c)
            if len(ns) >= 2 and prof[0].mean() > 0:
                dec.append(prof[-1].mean() / prof[0].mean())
        if dec:
            q = float(np.mean(dec))
            targets.append(Target("fig12.decrease", "n_s tends to decrease during cyclic loading",
                                  PASS if q < 1 else FAIL,
                                  f"mean n_s of the last cycle / of the first: {q:.3f} (mean over {len(dec)} "
                                  "case(s), every amplitude)", "ratio < 1",
                                  "the paper's statement is qualitative; averaged over amplitudes and seeds",
                                  model=m, value=q))
        # loading and unloading reach about the same n_s
        ratios = []
        for c in cs:
            if c.params["amplitude"] != amps[0]:
                continue
            prof, ns = profiles(c)
            if not len(ns):
                continue
            half = prof.shape[1] // 2
            start = c.params.get("fit_from", 0.5) * c.params["cycles"]
            for row, n in zip(prof, ns):
                if n > start and row[half:].max() > 0:
                    ratios.append(row[:half].max() / row[half:].max())
        if ratios:
            q = float(np.mean(ratios))
            targets.append(Target("fig12.symmetric", "as many sliding contacts in loading as in unloading",
                                  PASS if 1 / SYMMETRIC <= q <= SYMMETRIC else FAIL,
                                  f"peak n_s loading / unloading {q:.3f} (Δσ = {amps[0]:g} p0, last half of the cycles)",
                                  f"ratio within [{1 / SYMMETRIC:.2f}, {SYMMETRIC}]",
                                  "“almost the same”: within 25 %", model=m, value=q))
    fig.suptitle("Fig. 12: fraction of sliding contacts", fontsize=11)
    fig.tight_layout()
    save(fig, out_dir, "fig12")
    return targets
