"""Fig. 7: the ratcheting rate against the period of the cycles t0/t_s."""
import math

import numpy as np

from _common import (FAIL, INCONCLUSIVE, INFO, NOT_MEASURED, PASS, Target, colour, done, fmt, label, models_of,
                     plt, rate_fit, save, seed_mean, common_cycles, window_text)

TITLE = "Fig. 7 — ratcheting rate against the period t0/t_s"
PAPER = [
    "“Damping and inertial effects can be evaluated by performing the same test with different loading "
    "frequencies. Fig. 7 shows that as the frequency is reduced, the ratcheting tends to a constant value. From "
    "this result one can conclude that damping or inertial effects do not affect the appearance of ratcheting in "
    "the sample, so that this is a purely quasistatic effect.”",
    "Fig. 7 caption: “Permanent deviatoric strain versus the number of cycles for different periods t0 of cyclic "
    "loading. The inset shows the plastic deformation per cycle averaged over the last 1000 cycles. Each symbol in "
    "the inset corresponds to a value of t0/t_s, where t_s = √(m/k_n), with m being the averaged mass of the "
    "polygons.”",
]

TOLERANCE = 0.10


def by_period(cases, model):
    by = {}
    for c in done(cases, tag="fig07", kind="ratchet", model=model):
        by.setdefault(c.params["t0_ts"], []).append(c)
    return dict(sorted(by.items()))


def plot(cases, out_dir):
    targets = []
    models = [m for m in models_of(cases) if any("fig07" in c.tags for c in cases if c.model == m)]
    fig, ax = plt.subplots(1, 2, figsize=(13, 4.8))
    styles = ["-", "--", ":", "-."]
    for mi, m in enumerate(models):
        per = by_period(cases, m)
        if not per:
            targets.append(Target("fig07.converged", "the rate converges as t0 grows", NOT_MEASURED,
                                  "no finished case", model=m))
            continue
        cmap = plt.get_cmap("plasma")
        ts = list(per)
        shared = common_cycles([x for cs in per.values() for x in cs])
        window = window_text(per[ts[0]], shared)
        rates = {}
        for k, (t0, cs) in enumerate(per.items()):
            c = cs[0]
            cy = c.cycles()
            ax[0].plot(np.concatenate([[0], cy["N"]]), np.concatenate([[0], cy["gamma_N"]]),
                       styles[mi % len(styles)], color=cmap(k / max(1, len(ts) - 1) * 0.85),
                       label=f"{label(m)}, t0/t_s = {t0:g}")
            fits = [rate_fit(x, cycles=shared) for x in cs]
            r, se = seed_mean([f.slope for f in fits])
            if len(fits) == 1:
                se = fits[0].slope_error
            rates[t0] = (r, se)
        x = np.array(ts, float)
        y = np.array([rates[t][0] for t in ts])
        e = np.array([rates[t][1] for t in ts])
        ax[1].errorbar(x, y, yerr=np.where(np.isfinite(e), e, 0), fmt="o-", color=colour(m), capsize=3,
                       label=f"{label(m)}, {window}")
        targets += _targets(m, rates, window)
    ax[0].set_xlabel("N (cycles)")
    ax[0].set_ylabel("γ_N")
    ax[0].ticklabel_format(axis="y", style="sci", scilimits=(-3, 3))
    ax[0].set_title("permanent strain for each period (seed of the first case)", fontsize=9)
    ax[1].set_xscale("log")
    ax[1].set_xlabel("t0 / t_s   (t_s = √(m/k_n), m = ρℓ² the mean grain mass)")
    ax[1].set_ylabel("Δγ/ΔN (last half of the cycles all periods have)")
    ax[1].axhline(0, color="k", lw=0.5)
    ax[1].set_title("rate against the period (mean ± s.e.)", fontsize=9)
    for a in ax:
        if a.get_legend_handles_labels()[0]:
            a.legend(fontsize=7)
        a.grid(True, alpha=0.3)
    fig.suptitle("Fig. 7", fontsize=11)
    fig.tight_layout()
    save(fig, out_dir, "fig07")
    return targets


def _targets(m, rates, window):
    ts = sorted(rates)
    if len(ts) < 2:
        return [Target("fig07.converged", "the rate converges as t0 grows", NOT_MEASURED, "fewer than 2 periods",
                       model=m)]
    (r1, s1), (r2, s2) = rates[ts[-2]], rates[ts[-1]]
    diff = abs(r2 - r1)
    rel = diff / abs(r2) if r2 else math.inf
    sd = math.hypot(s1 if math.isfinite(s1) else 0, s2 if math.isfinite(s2) else 0)
    if rel <= TOLERANCE:
        st = PASS
    elif diff <= 2 * sd:
        st = INCONCLUSIVE
    else:
        st = FAIL
    changes = []
    for a, b in zip(ts, ts[1:]):
        ra, rb = rates[a][0], rates[b][0]
        changes.append(f"{a:g}→{b:g}: {100 * (rb - ra) / abs(rb):+.0f} %" if rb else f"{a:g}→{b:g}: n/a")
    return [
        Target("fig07.converged", "the rate converges as t0 grows (the two longest periods agree)", st,
               f"t0/t_s = {ts[-2]:g}: {fmt(r1)} ± {fmt(s1, 2)}; {ts[-1]:g}: {fmt(r2)} ± {fmt(s2, 2)}; "
               f"change {100 * rel:.0f} % (2 σ of the difference: {fmt(2 * sd, 2)}); every period over {window}",
               f"|r(t_max) − r(t_prev)| ≤ {100 * TOLERANCE:.0f} % of r(t_max); INCONCLUSIVE when larger but within "
               "2 σ of the difference",
               "10 %: looser than the paper's Δt criterion (3 %), which is a smaller effect than a doubling of the "
               "period; a difference inside the rates' own noise can be told neither way", model=m, value=rel),
        Target("fig07.trend", "change of the rate between successive periods", INFO, "; ".join(changes),
               "none (the changes should shrink as t0 grows)", "—", model=m),
    ]
