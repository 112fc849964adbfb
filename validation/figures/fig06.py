"""Fig. 6: the ratcheting rate against the loading amplitude, log–log, both laws."""
import math

import numpy as np

from _common import (FAIL, INFO, INCONCLUSIVE, NOT_MEASURED, PASS, Target, colour, common_cycles, done, fit_line,
                     fmt, label, models_of, plt, rate_fit, save, seed_mean, window_text)

TITLE = "Fig. 6 — ratcheting rate against the loading amplitude"
PAPER = [
    "“Regardless of the amplitude of the loading cycles, one always obtains ratcheting behavior in the long time "
    "limit. This is shown in the accumulation strain rate Δγ/ΔN for different loading amplitudes Δσ in Fig. 6. A "
    "constant accumulation of strain is observed during cyclic loading, even when the amplitude is as small as 10⁻³ "
    "times the applied pressure. […] it is important to note that Fig. 6 shows a smooth transition from the "
    "shakedown response to the ratcheting response. This means that the transition from ratcheting to shakedown "
    "regime is too smooth that it does not allow identification of a purely elastic regime.”",
    "Fig. 6 caption: “Permanent deviatoric deformation per cycle versus loading amplitude in the ratcheting regime. "
    "The calculations are performed on six different polygonal samples.”",
]


def rates_by_amplitude(cases, model, tag="fig06", cycles=0):
    """{amplitude: (mean rate, standard error, seeds)} fitted over the last half of `cycles` (0: each case's own);
    the standard error is over seeds, or the fit's with one seed."""
    by = {}
    for c in done(cases, tag=tag, kind="ratchet", model=model):
        by.setdefault(c.params["amplitude"], []).append(rate_fit(c, cycles=cycles))
    out = {}
    for a, fits in sorted(by.items()):
        r, se = seed_mean([f.slope for f in fits])
        if len(fits) == 1:
            se = fits[0].slope_error
        out[a] = (r, se, len(fits))
    return out


def shared_cycles(cases, models):
    """(the cycles all of the models' Fig. 6 cases, the no-load ones too, have; the window's text): their rates
    share one window."""
    cs = [c for m in models for tag in ("fig06", "fig06_baseline") for c in done(cases, tag=tag, kind="ratchet",
                                                                                    model=m)]
    n = common_cycles(cs)
    return n, window_text(cs, n)


def net_rates(cases, m, cycles):
    """(rates by amplitude, the same net of the no-load drift, the no-load rate or None), all over `cycles`."""
    d = rates_by_amplitude(cases, m, cycles=cycles)
    base = rates_by_amplitude(cases, m, tag="fig06_baseline", cycles=cycles).get(0.0)
    if not base:
        return d, d, None
    s0 = base[1] if math.isfinite(base[1]) else 0.0
    return d, {x: (v[0] - base[0], math.hypot(v[1], s0), v[2]) for x, v in d.items()}, base


def power_fit(amps, rates):
    """log rate = log c + e log a over the positive rates."""
    pts = [(a, r) for a, r in zip(amps, rates) if r > 0]
    if len(pts) < 2:
        return None
    f = fit_line(np.log10([p[0] for p in pts]), np.log10([p[1] for p in pts]))
    return f


def plot(cases, out_dir):
    targets = []
    models = [m for m in models_of(cases) if any("fig06" in c.tags for c in cases if c.model == m)]
    fig, ax = plt.subplots(figsize=(10.5, 5.2))
    windows = {}
    for m in models:
        shared, windows[m] = shared_cycles(cases, [m])
        d, dn, base = net_rates(cases, m, shared)
        if not d:
            targets.append(Target("fig06.no_threshold", "ratcheting at the smallest amplitude (no threshold)",
                                  NOT_MEASURED, "no finished case", model=m))
            continue
        a = np.array(list(d))
        r = np.array([v[0] for v in d.values()])
        se = np.array([v[1] for v in d.values()])
        pos = r > 0
        err = np.where(np.isfinite(se), se, 0)
        ax.errorbar(a[pos], r[pos], yerr=np.minimum(err[pos], 0.999 * r[pos]), fmt="o-", color=colour(m),
                    capsize=3, label=f"{label(m)} ({max(v[2] for v in d.values())} seed(s), {windows[m]})")
        if (~pos).any():
            ax.errorbar(a[~pos], -r[~pos], yerr=err[~pos] * 0, fmt="o", mfc="none", color=colour(m),
                        label=f"{label(m)}, negative (|rate|)")
        rn = np.array([v[0] for v in dn.values()])
        if base:
            ax.axhline(abs(base[0]), color=colour(m), ls=":", lw=1,
                       label=f"{label(m)}: no load, |drift| {abs(base[0]):.2g}/cycle")
            # the rate the loading adds to the drift the preparation left
            ok = rn > 0
            ax.plot(a[ok], rn[ok], "x--", color=colour(m), lw=0.8, label=f"{label(m)}, net of the no-load drift")
        f = power_fit(a, rn)
        if f and math.isfinite(f.slope):
            x = np.array([a.min(), a.max()])
            ax.plot(x, 10 ** (f.intercept + f.slope * np.log10(x)), "-.", color=colour(m), lw=0.8,
                    label=f"power law{' (net)' if base else ''}, exponent {f.slope:.2f}")
        targets += _targets(m, d, dn, f, base, windows[m])
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("Δσ / p0")
    ax.set_ylabel("Δγ/ΔN (slope of γ_N, last half of the cycles all of a law's cases have)")
    info = [c for c in done(cases, tag="fig06", kind="ratchet")][:1]
    if info:
        p = info[0].params
        ax.set_title(f"Fig. 6: {p['cells']}×{p['cells']} grains, t0/t_s = {p['t0_ts']:g}, {p['cycles']} cycles asked "
                     f"(mean ± s.e. over seeds; one seed: ± the fit's s.e.)", fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    fig.tight_layout()
    save(fig, out_dir, "fig06")
    # law B against law A at each amplitude, both fitted over the cycles all their cases have
    if "lawA-cs" in models:
        for m in models:
            if m == "lawA-cs":
                continue
            shared, window = shared_cycles(cases, ["lawA-cs", m])
            ra, rm = net_rates(cases, "lawA-cs", shared)[1], net_rates(cases, m, shared)[1]
            common = [a for a in rm if a in ra]
            if common:
                parts = [f"{a:g}: {rm[a][0] / ra[a][0]:.3g}" if ra[a][0] else f"{a:g}: n/a" for a in common]
                targets.append(Target("fig06.ratio", f"rate of {label(m)} / rate of law A (each net of its "
                                      "no-load drift when there is a no-load case)", INFO,
                                      "at Δσ/p0 = " + ", ".join(parts) + f" (both over {window})", "none (comparison)", "—", model=m))
    return targets


def _targets(m, d, dn, f, base, window):
    """d: rates by amplitude; dn: the same net of the no-load drift (= d without a baseline case)."""
    t = []
    amps = sorted(d)
    r = {a: d[a][0] for a in amps}
    se = {a: d[a][1] for a in amps}
    # 1. no threshold: the smallest amplitude still ratchets, beyond the no-load drift
    a0 = amps[0]
    r0, s0 = (base[0], base[1]) if base else (0.0, 0.0)
    s0 = s0 if math.isfinite(s0) else 0.0
    net = r[a0] - r0
    sigma = math.hypot(se[a0], s0) if math.isfinite(se[a0]) else math.nan
    if math.isfinite(sigma) and abs(net) > 2 * sigma:
        st = PASS
    else:
        others = [a for a in amps[1:]]
        pf = power_fit(others, [r[a] - r0 for a in others]) if len(others) >= 2 else None
        predicted = 10 ** (pf.intercept + pf.slope * math.log10(a0)) if pf and math.isfinite(pf.slope) else math.nan
        st = FAIL if math.isfinite(predicted) and math.isfinite(sigma) and predicted > abs(net) + 2 * sigma \
            else INCONCLUSIVE
    drift = (f"; no-load drift {fmt(r0)} ± {fmt(s0, 2)}, net {fmt(net)} ± {fmt(sigma, 2)}" if base else
             "; no no-load baseline case")
    if st == PASS and base and abs(r0) > abs(net):
        st = INCONCLUSIVE
        drift += (" — the drift is larger than the net rate (the preparation has not come to rest), so the "
                  "net rate is the small difference of two large ones")
    t.append(Target("fig06.no_threshold", f"ratcheting at the smallest amplitude (Δσ = {a0:g} p0): no threshold", st,
                    f"rate {fmt(r[a0])} ± {fmt(se[a0], 2)} per cycle over {window}{drift}",
                    "|rate − no-load drift| > 2 s.e. (PASS); FAIL when it is not and the power law through the "
                    "larger amplitudes predicts a resolvable one (a threshold); INCONCLUSIVE otherwise",
                    "2 s.e. separates an accumulation from noise; the no-load case (Δσ = 0) measures the creep the "
                    "preparation leaves, which is not ratcheting", model=m, value=net))
    # 2. and 3. on the rates net of the no-load drift
    r = {a: dn[a][0] for a in amps}
    se = {a: dn[a][1] for a in amps}
    net_note = " (net of the no-load drift)" if base else ""
    # 2. monotonic: the rate does not fall as the amplitude grows
    bad, unres = [], []
    for a, b in zip(amps, amps[1:]):
        s = math.hypot(se[a] if math.isfinite(se[a]) else 0, se[b] if math.isfinite(se[b]) else 0)
        if r[b] < r[a] - 2 * s:
            bad.append(f"{a:g}→{b:g}")
        elif r[b] < r[a]:
            unres.append(f"{a:g}→{b:g}")
    if len(amps) < 2:
        st, meas = NOT_MEASURED, "fewer than 2 amplitudes"
    else:
        st = FAIL if bad else (INCONCLUSIVE if unres else PASS)
        meas = (f"rates{net_note} over {window}: " + ", ".join(f"{a:g}: {fmt(r[a])}" for a in amps) +
                (f"; significant decrease {', '.join(bad)}" if bad else "") +
                (f"; decrease within noise {', '.join(unres)}" if unres else ""))
    t.append(Target("fig06.monotonic", "the rate decreases with decreasing amplitude", st, meas,
                    "r(Δσ) non-decreasing in Δσ; a decrease by > 2 combined s.e. is FAIL, a smaller one INCONCLUSIVE",
                    "2 σ of the difference of two noisy rates", model=m))
    # 3. smooth: one power law through all amplitudes
    if f is None or len(amps) < 3 or any(r[a] <= 0 for a in amps):
        t.append(Target("fig06.smooth", "smooth decrease (power law in log–log, no jump)",
                        NOT_MEASURED if len(amps) < 3 else FAIL,
                        "fewer than 3 amplitudes" if len(amps) < 3 else
                        f"a rate{net_note} ≤ 0: no power law (" + ", ".join(f"{a:g}: {fmt(r[a])}" for a in amps) + ")",
                        "log–log R² ≥ 0.9 over ≥ 3 amplitudes, every rate > 0", model=m))
    else:
        t.append(Target("fig06.smooth", "smooth decrease (power law in log–log, no jump)",
                        PASS if f.r2 >= 0.9 else FAIL,
                        f"exponent {f.slope:.2f} ± {f.slope_error:.2f}, R² = {f.r2:.3f} over {len(amps)} "
                        f"amplitudes{net_note}, {window}",
                        "R² ≥ 0.9 of log r against log Δσ",
                        "the paper claims no particular law; 0.9 tolerates curvature but not a step of an order of "
                        "magnitude between neighbours (a threshold)", model=m, value=f.r2))
    return t
