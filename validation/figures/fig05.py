"""Fig. 5: stress–deformation loops and the permanent deformation per cycle at Δσ = 0.424 p0."""
import math

import numpy as np

from _common import (FAIL, INFO, INCONCLUSIVE, NOT_MEASURED, PASS, Target, colour, done, fit_line, fmt, label,
                     models_of, phases, plt, rate_fit, save, seed_mean, common_cycles, cycles_run,
                     window_text)

TITLE = "Fig. 5 — hysteresis loops, permanent strain, compaction and vorticity (Δσ = 0.424 p0)"
PAPER = [
    "“Fig. 5(a) shows the relation between the stress q = (σ1 − σ2)/2 and the shear strain γ in the case of a "
    "loading amplitude Δσ = 0.424 p0. This relation consists of open hysteresis loops which narrow as consecutive "
    "load–unload cycles are applied. This hysteresis produces an accumulation of strain with the number of cycles "
    "which is represented by γ_N in Fig. 5(d). We observe that γ_N consists of short time regimes, with rapid "
    "accumulation of plastic strain, and long time ratcheting regimes, with a constant accumulation rate of plastic "
    "strain of around 10⁻⁶ per cycle.”",
    "“The relation between the stress and the volume fraction is shown in Fig. 5(b). This consists of asymmetric "
    "compaction–dilation cycles leading to compaction during cyclic loading.”",
    "“We observe clockwise vorticity in the loading stage, followed by counterclockwise vorticity in the unloading "
    "stage. […] The vorticity evolves slowly during ratcheting regimes; and rapidly during the transition between "
    "two ratcheting regimes.”",
]

AMPLITUDE = 0.424


def _cases(cases, model):
    return sorted([c for c in done(cases, tag="fig05", kind="ratchet", model=model)
                   if abs(c.params["amplitude"] - AMPLITUDE) < 1e-12], key=lambda c: c.seed)


def _preparation_cases(cases, model, tag="fig05_preparation"):
    """Fig. 5's load case (or, with tag fig05_preparation_baseline, the no-load one) started from a sample
    prepared at another friction."""
    amplitude = 0.0 if tag.endswith("baseline") else AMPLITUDE
    return [c for c in done(cases, tag=tag, kind="ratchet", model=model, unfinished=True)
            if abs(c.params["amplitude"] - amplitude) < 1e-12]


def _preparation_targets(cases, m, main):
    """The rate on each other preparation beside the main case's, over the cycles both have, each also net of
    its sample's no-load drift when that no-load case has those cycles."""
    t = []
    base = [c for c in done(cases, tag="fig06_baseline", kind="ratchet", model=m) if c.seed == main.seed]
    for v in _preparation_cases(cases, m):
        vbase = [b for b in _preparation_cases(cases, m, "fig05_preparation_baseline")
                 if b.params["preparation_mu"] == v.params["preparation_mu"] and b.seed == v.seed]
        pair = [(main, base[0] if base else None), (v, vbase[0] if vbase else None)]
        shared = common_cycles([main, v])
        parts, fits = [], [rate_fit(c, cycles=shared) for c, _ in pair]
        for (c, b), f in zip(pair, fits):
            text = (f"{fmt(f.slope)} ± {fmt(f.slope_error, 2)} per cycle (z = "
                    f"{c.prepare_case.prepared()['coordination']:.2f} over the whole sample, R² = {f.r2:.3f}")
            if b is not None and cycles_run(b) >= shared:
                fb = rate_fit(b, cycles=shared)
                text += f"; no-load drift {fmt(fb.slope)} ± {fmt(fb.slope_error, 2)}, net {fmt(f.slope - fb.slope)}"
            elif b is not None:
                text += f"; its no-load case has {cycles_run(b)} cycles only"
            parts.append(text + ")")
        t.append(Target("fig05.preparation", f"the rate on a sample compressed at μ = {v.params['preparation_mu']:g} "
                        "(the coordination the preparation leaves)", INFO,
                        f"{parts[1]} against {parts[0]} on the load cases' preparation, both over "
                        f"{window_text([main], shared)}",
                        "none: the paper does not say how its samples were compressed (its z is 4.4)", "—",
                        model=m, value=fits[1].slope))
    return t


def _with_start(c, col):
    cy = c.cycles()
    start = {"gamma_N": 0.0, "omega_N": 0.0, "phi_N": c.prepare_case.prepared()["phi"]}[col]
    return np.concatenate([[0], cy["N"]]), np.concatenate([[start], cy[col]])


def loop_areas(c):
    """|∮ q dγ| of every complete cycle (J/m² per unit volume: N/m × strain), from the time series."""
    ts = c.timeseries()
    ph = phases(c)
    areas = []
    for n in range(1, int(ph.cycle.max()) + 1):
        sel = ph.cycle == n
        if sel.sum() < 4:
            continue
        g, q = ts["gamma"][sel], ts["q"][sel]
        g = np.concatenate([g, g[:1]])
        q = np.concatenate([q, q[:1]])
        areas.append(abs(float(np.sum(0.5 * (q[1:] + q[:-1]) * np.diff(g)))))
    return np.array(areas)


def plot(cases, out_dir):
    targets = []
    models = [m for m in models_of(cases) if any("fig05" in c.tags for c in cases if c.model == m)]
    for m in models:
        cs = _cases(cases, m)
        if not cs:
            targets.append(Target("fig05.linear", "linear γ_N regime", NOT_MEASURED,
                                  "no finished Δσ = 0.424 p0 case", model=m))
            continue
        main = cs[0]
        ts = main.timeseries()
        ph = phases(main)
        p0 = main.scene["loading"].get("p0", 1.6e5)
        fig, ax = plt.subplots(2, 3, figsize=(15, 8.5))
        cmap = plt.get_cmap("viridis")
        ncyc = max(1, int(ph.cycle.max()))
        for k, (col, xl) in enumerate([("gamma", "γ"), ("phi", "Φ"), ("omega", "ω")]):
            a = ax[0, k]
            for n in range(1, ncyc + 1):
                sel = ph.cycle == n
                a.plot(ts[col][sel], ts["q"][sel] / p0, "-", lw=0.8, color=cmap((n - 1) / max(1, ncyc - 1)))
            a.set_xlabel(xl)
            a.set_ylabel("q / p0")
            a.set_title(f"({'abc'[k]}) q against {xl}, cycles 1–{ncyc} (colour: cycle)", fontsize=9)
            a.ticklabel_format(axis="x", style="sci", scilimits=(-3, 3))
        for k, (col, yl) in enumerate([("gamma_N", "γ_N"), ("phi_N", "Φ_N"), ("omega_N", "ω_N")]):
            a = ax[1, k]
            for c in cs:
                n, y = _with_start(c, col)
                a.plot(n, y, "o-" if c is main else "-", ms=3, lw=1.5 if c is main else 0.7,
                       color=colour(m) if c is main else "0.6", label=f"seed {c.seed}" if len(cs) > 1 else None)
            if col == "gamma_N":
                for v in _preparation_cases(cases, m):
                    n, y = _with_start(v, col)
                    a.plot(n, y, "--", lw=1.2, color="0.35",
                           label=f"sample prepared at μ = {v.params['preparation_mu']:g} (z = "
                                 f"{v.prepare_case.prepared()['coordination']:.2f})")
                f = rate_fit(main)
                if math.isfinite(f.slope):
                    x = np.array(f.window)
                    a.plot(x, f.intercept + f.slope * x, "k--", lw=1,
                           label=f"fit N ∈ [{x[0]:g}, {x[1]:g}]: {f.slope:.3g}/cycle, R² = {f.r2:.3f}")
            a.set_xlabel("N (cycles)")
            a.set_ylabel(yl)
            a.set_title(f"({'def'[k]}) {yl} after N cycles", fontsize=9)
            a.ticklabel_format(axis="y", style="sci", scilimits=(-3, 3))
            if a.get_legend_handles_labels()[0]:
                a.legend(fontsize=7)
        fig.suptitle(f"Fig. 5, {label(m)}: Δσ = {AMPLITUDE} p0, t0/t_s = {main.params['t0_ts']:g}, "
                     f"{main.params['cells']}×{main.params['cells']} grains, seed {main.seed}", fontsize=11)
        fig.tight_layout()
        save(fig, out_dir, f"fig05_{m}")
        targets += _targets(m, cs)
        targets += _preparation_targets(cases, m, main)
    if sum(1 for m in models if _cases(cases, m)) > 1:
        fig, ax = plt.subplots(1, 3, figsize=(15, 4.2))
        for m in models:
            for i, c in enumerate(_cases(cases, m)):
                for k, col in enumerate(["gamma_N", "phi_N", "omega_N"]):
                    n, y = _with_start(c, col)
                    ax[k].plot(n, y, "-", color=colour(m), lw=1.2 if i == 0 else 0.6,
                               label=label(m) if i == 0 else None)
        for k, yl in enumerate(["γ_N", "Φ_N", "ω_N"]):
            ax[k].set_xlabel("N (cycles)")
            ax[k].set_ylabel(yl)
            ax[k].ticklabel_format(axis="y", style="sci", scilimits=(-3, 3))
            if ax[k].get_legend_handles_labels()[0]:
                ax[k].legend(fontsize=8)
        fig.suptitle("Fig. 5 (d–f), the models side by side (every seed)", fontsize=11)
        fig.tight_layout()
        save(fig, out_dir, "fig05_models")
    return targets


def _targets(m, cs):
    t = []
    cycles = common_cycles(cs)  # the seeds' rates over the cycles they all have
    fits = [rate_fit(c, cycles=cycles) for c in cs]
    # open loops: strain accumulates
    rates = [f.slope for f in fits]
    r, se = seed_mean(rates)
    if len(cs) == 1:
        se = fits[0].slope_error
    st = INCONCLUSIVE if not (abs(r) > 2 * se) else (PASS if r > 0 else FAIL)
    t.append(Target("fig05.open", "open loops: γ_N grows with N", st,
                    f"rate {fmt(r)} ± {fmt(se, 2)} per cycle ({len(cs)} seed(s))",
                    "rate > 0 by more than 2 standard errors",
                    "2 σ: a slope inside its own noise cannot be called growth", model=m, value=r))
    # linear regime: R² of the fit over the window
    r2 = float(np.median([f.r2 for f in fits]))
    w = fits[0].window
    t.append(Target("fig05.linear", "linear γ_N regime (R² of the straight-line fit)",
                    PASS if r2 >= 0.95 else FAIL,
                    f"R² = {r2:.3f} (median of {len(cs)} seed(s): {', '.join(f'{f.r2:.3f}' for f in fits)}) over "
                    f"N = {w[0]:g}–{w[1]:g}" if w else "no fit",
                    "median R² ≥ 0.95 over the last half of the cycles",
                    "the straight line explains ≥ 95 % of the variance of γ_N; the paper's transitions between "
                    "ratcheting regimes (short, fast accumulation) in a window lower it, so the median over "
                    "seeds is used", model=m, value=r2))
    # magnitude of the rate in the ratcheting regime
    if cycles < 100:
        t.append(Target("fig05.rate", "ratcheting rate ≈ 10⁻⁶ per cycle", NOT_MEASURED,
                        f"{fmt(r)} per cycle after {cycles} cycles: still the transient",
                        "10⁻⁷ ≤ rate ≤ 10⁻⁵ after ≥ 100 cycles",
                        "the paper reaches its regime “after some hundred cycles”; a factor 10 either way is its "
                        "“around 10⁻⁶”", model=m, value=r))
    else:
        t.append(Target("fig05.rate", "ratcheting rate ≈ 10⁻⁶ per cycle", PASS if 1e-7 <= r <= 1e-5 else FAIL,
                        f"{fmt(r)} ± {fmt(se, 2)} per cycle over N = {w[0]:g}–{w[1]:g}",
                        "10⁻⁷ ≤ rate ≤ 10⁻⁵", "a factor 10 either way: the paper's “around 10⁻⁶”", model=m, value=r))
    # loops narrow
    ratios, scatter = [], []
    for c in cs:
        a = loop_areas(c)
        if len(a) >= 4:  # cycle 1 holds the virgin loading: the narrowing is measured from cycle 2 on
            ratios.append(a[-1] / a[1])
            tail = a[len(a) // 2:]
            scatter.append(np.std(tail) / a[1])
    if ratios:
        q = float(np.mean(ratios))
        noise = float(np.mean(scatter))
        st = PASS if q < 1 and 1 - q > 2 * noise else (FAIL if q >= 1 + 2 * noise else INCONCLUSIVE)
        t.append(Target("fig05.narrow", "hysteresis loops narrow (q–γ loop area, last cycle / cycle 2)", st,
                        f"ratio {q:.3f}; cycle-to-cycle scatter of the area in the last half {noise:.3f} of "
                        f"cycle 2's ({len(ratios)} seed(s))", "ratio < 1 by more than twice the scatter",
                        "the paper's statement is qualitative: narrowing must exceed the loops' own "
                        "cycle-to-cycle variation; cycle 1 (the virgin loading) is left out", model=m, value=q))
    # compaction
    dphi = []
    for c in cs:
        cy = c.cycles()
        dphi.append(float(cy["phi_N"][cy["N"] <= cycles][-1] - c.prepare_case.prepared()["phi"]))
    d, dse = seed_mean(dphi)
    if len(cs) == 1:
        cy = cs[0].cycles()
        f = fit_line(np.concatenate([[0], cy["N"]]), np.concatenate([[cs[0].prepare_case.prepared()["phi"]],
                                                                     cy["phi_N"]]))
        dse = f.slope_error * cy["N"][-1] if math.isfinite(f.slope_error) else math.nan
    st = INCONCLUSIVE if not (abs(d) > 2 * dse) else (PASS if d > 0 else FAIL)
    t.append(Target("fig05.compaction", "compaction: Φ_N grows", st,
                    f"Φ_N − Φ_0 = {fmt(d)} ± {fmt(dse, 2)} after {cycles} cycles",
                    "Φ_N − Φ_0 > 0 by more than 2 standard errors",
                    "2 σ (over seeds; one seed: the fit's) — the paper notes Φ is sensitive to the sample",
                    model=m, value=d))
    # vorticity sign in loading / unloading halves
    cw, ccw, ncyc = 0, 0, 0
    for c in cs:
        ts = c.timeseries()
        ph = phases(c)
        for n in range(1, int(ph.cycle.max()) + 1):
            sel = np.where(ph.cycle == n)[0]
            if len(sel) < 4:
                continue
            mid = sel[np.argmin(abs(ph.phase[sel] - 0.5))]
            start = ts["omega"][sel[0] - 1] if sel[0] > 0 else 0.0
            cw += ts["omega"][mid] - start > 0
            ccw += ts["omega"][sel[-1]] - ts["omega"][mid] < 0
            ncyc += 1
    if ncyc:
        t.append(Target("fig05.vorticity", "clockwise vorticity in loading, counter-clockwise in unloading", INFO,
                     f"ω rises (clockwise) in {cw} of {ncyc} loading halves, falls in {ccw} of {ncyc} unloading "
                     "halves", "none: the sense of rotation of one sample is not fixed by the loading (a mirrored "
                     "sample turns the other way), so it is reported, not checked", "—", model=m))
    return t
