"""Fig. 10: distributions of the normal force and of the mobilised angle at the same stage of every cycle."""
import math

import numpy as np

import _micro
from _common import FAIL, INCONCLUSIVE, NOT_MEASURED, PASS, Target, label, models_of, plt, save

TITLE = "Fig. 10 — distributions of f_n and of the mobilised angle"
PAPER = [
    "“To demonstrate this periodicity, the distribution of normal forces and mobilized angles at different "
    "snapshots of the simulation is plotted in Fig. 10. Note that although all distributions were measured at "
    "different times of the simulation, they correspond to the same stage of the cyclic loading. The shape of the "
    "distribution at this point remains approximately constant throughout the whole simulation. The contact force "
    "distribution evolves almost periodically during the cyclic loading. We also observe a peak in the distribution "
    "of mobilized angle at η = μ = 0.25. This peak suggests that an important number of contacts reach "
    "periodically the sliding condition during the ratcheting regime.” (section 4.1)",
    "Fig. 10 caption: “Distribution function of the normal forces (left) and mobilized angle (right) at the "
    "contacts. The distributions are calculated from different times during the ratcheting regime (time = Nt0, "
    "where N = 1000, 1001, …, 1500). The frequency distributions are constructed by segmenting the range of the "
    "data into 100 equally sized bins.”",
]

BINS = 100
PEAK_Z = 2.0   # the μ bin must beat every other bin by 2 Poisson standard deviations
ALPHA = 0.05   # KS level for "the same distribution", Bonferroni-corrected over the comparisons


def _pairs(c, n):
    ct = _micro.contacts(c, n)
    pp = ct["j"] >= 0
    return ct["fn"][pp], ct["tan_eta"][pp]


def _dist(c, kind, n):
    d = _micro.micro_file(c, "distributions.csv")
    sel = (d["kind"] == kind) & (d["cycle"] == n)
    return d["bin_lo"][sel], d["bin_hi"][sel], d["count"][sel]


def eta_peak(c, window):
    """Pooled tan η histogram of the window's snapshots (the files' binning: 100 bins on [0, max(μ, max tan η)])
    and the significance of the bin holding μ over the largest other bin."""
    mu = _micro.mu(c)
    eta = np.concatenate([_pairs(c, n)[1] for n in window])
    hi = max(mu, float(eta.max()))
    counts, edges = np.histogram(np.clip(eta, 0, hi), bins=BINS, range=(0, hi))
    k_mu = min(BINS - 1, int(mu / hi * BINS))
    other = np.delete(counts, k_mu)
    k_other = int(np.argmax(other))
    k_other += k_other >= k_mu
    # Snapshots of one run share most contacts: count the evidence as one snapshot's (the mean counts), not k.
    a, b = counts[k_mu] / len(window), counts[k_other] / len(window)
    z = (a - b) / math.sqrt(a + b) if a + b > 0 else 0.0
    mode = int(np.argmax(counts))
    return dict(counts=counts, edges=edges, k_mu=k_mu, k_other=k_other, z=z, mode=mode,
                mode_at=(edges[mode], edges[mode + 1]), share=counts[k_mu] / counts.sum())


def plot(cases, out_dir):
    targets = []
    models = [m for m in models_of(cases) if _micro.micro_cases(cases, m)]
    if not models:
        why = "no finished load case with micro/ files (run with --micro)"
        return [Target("fig10.eta_peak", "peak of the mobilised-angle distribution at tan η = μ", NOT_MEASURED, why),
                Target("fig10.periodic_distribution", "f_n and η distributions the same at the same stage of "
                       "every cycle", NOT_MEASURED, why)]
    fig, ax = plt.subplots(len(models), 2, figsize=(13, 4.2 * len(models)), squeeze=False)
    for mi, m in enumerate(models):
        allc = _micro.micro_cases(cases, m)
        big = [c for c in allc if abs(c.params["amplitude"] - _micro.LARGE) < 1e-12] or allc
        c = big[0]
        snaps = _micro.snapshots(c)
        win = _micro.window(c, snaps)
        mu = _micro.mu(c)
        cmap = plt.get_cmap("viridis")
        for k, kind in enumerate(["fn", "tan_eta"]):
            a = ax[mi, k]
            for q, n in enumerate([0] + win):
                lo, hi, cnt = _dist(c, kind, n)
                if not len(cnt):
                    continue
                f = cnt / max(1, cnt.sum())
                style = dict(color="0.55", ls="--", lw=0.9, label="N = 0 (before cycling)") if n == 0 else \
                    dict(lw=0.7, alpha=0.8, color=cmap((q - 1) / max(1, len(win) - 1)), label=f"N = {n}")
                a.stairs(f, np.append(lo, hi[-1]), **style)
            if win:  # the window pooled on common bins: the shape the snapshots share
                vals = np.concatenate([_pairs(c, n)[k] for n in win])
                top = max(mu, vals.max()) if kind == "tan_eta" else vals.max()
                cnt, edges = np.histogram(np.clip(vals, 0, top), bins=BINS, range=(0, top))
                a.stairs(cnt / cnt.sum(), edges, color="k", lw=1.6, label=f"cycles {win[0]}–{win[-1]} pooled")
            if kind == "tan_eta":
                a.axvline(mu, color="k", ls=":", lw=0.9, label=f"tan η = μ = {mu:g}")
                a.set_xlabel("tan η = |f_t| / f_n")
            else:
                a.set_xlabel("f_n (N)")
            a.set_ylabel("frequency (100 bins)")
            a.set_title(f"{label(m)}, Δσ = {c.params['amplitude']:g} p0: {'f_n' if kind == 'fn' else 'tan η'} at the "
                        f"end of cycles {win[0] if win else '–'}–{win[-1] if win else '–'}", fontsize=9)
            a.legend(fontsize=7, ncol=2)

        # Peak of tan η at μ, per amplitude; the verdict at the large amplitude (the paper's regime).
        per_amp = []
        for cc in sorted({x.params["amplitude"]: x for x in allc}.values(), key=lambda x: -x.params["amplitude"]):
            w = _micro.window(cc, _micro.snapshots(cc))
            if w:
                per_amp.append((cc.params["amplitude"], eta_peak(cc, w)))
        if not win:
            targets.append(Target("fig10.eta_peak", "peak of the mobilised-angle distribution at tan η = μ",
                                  NOT_MEASURED, "no snapshot in the ratcheting window", model=m))
        else:
            pk = eta_peak(c, win)
            z = pk["z"]
            st = PASS if pk["mode"] == pk["k_mu"] and z > PEAK_Z else (FAIL if z < -PEAK_Z else INCONCLUSIVE)
            e = pk["edges"]
            targets.append(Target(
                "fig10.eta_peak", "peak of the mobilised-angle distribution at tan η = μ", st,
                f"pooled tan η of the particle pairs at the end of cycles {win[0]}–{win[-1]}: mode bin "
                f"[{e[pk['mode']]:.4g}, {e[pk['mode'] + 1]:.4g}); the bin holding μ has {pk['counts'][pk['k_mu']]} "
                f"({100 * pk['share']:.0f} % of the contacts), the largest other bin "
                f"[{e[pk['k_other']]:.4g}, {e[pk['k_other'] + 1]:.4g}) {pk['counts'][pk['k_other']]}; z = {z:.2f} "
                f"(Δσ = {c.params['amplitude']:g} p0). Other amplitudes: "
                + ", ".join(f"Δσ = {amp:g}: {100 * p['share']:.0f} % at μ, z = {p['z']:.1f}"
                            for amp, p in per_amp if amp != c.params["amplitude"]),
                f"the μ bin is the mode and beats the next bin by z > {PEAK_Z} (z < −{PEAK_Z}: FAIL)",
                "Poisson z of the two bins' counts per snapshot (the snapshots share most contacts, so the evidence "
                "counts as one snapshot's, not the window's)", model=m, value=z))
        # Periodicity: KS distance between consecutive window snapshots, f_n and tan η.
        if len(win) < 2:
            targets.append(Target("fig10.periodic_distribution", "f_n and η distributions the same at the same "
                                  "stage of every cycle", NOT_MEASURED, "fewer than two snapshots in the window",
                                  model=m))
            continue
        tests = []
        for kind, col in (("f_n", 0), ("tan η", 1)):
            for a_, b_ in zip(win, win[1:]):
                x, y = _pairs(c, a_)[col], _pairs(c, b_)[col]
                tests.append((kind, a_, b_, _micro.ks_distance(x, y), len(x), len(y)))
        alpha = ALPHA / len(tests)
        worst = max(tests, key=lambda t: t[3] / _micro.ks_critical(t[4], t[5], alpha))
        crit = _micro.ks_critical(worst[4], worst[5], alpha)
        first = [(_micro.ks_distance(_pairs(c, 0)[col], _pairs(c, win[-1])[col])) for col in (0, 1)]
        st = PASS if worst[3] < crit else FAIL
        targets.append(Target(
            "fig10.periodic_distribution", "f_n and η distributions the same at the same stage of every cycle", st,
            f"largest KS distance between consecutive end-of-cycle snapshots (cycles {win[0]}–{win[-1]}): "
            f"{worst[3]:.3f} ({worst[0]}, N = {worst[1]} → {worst[2]}) against the critical {crit:.3f}; "
            f"for contrast N = 0 → {win[-1]}: f_n {first[0]:.3f}, tan η {first[1]:.3f} "
            f"(Δσ = {c.params['amplitude']:g} p0)",
            f"every consecutive pair below the two-sample KS critical distance at α = {ALPHA} / {len(tests)} tests",
            f"“approximately constant”: indistinguishable at the sample's size ({worst[4]} contacts: a change of "
            f"≈ {100 * crit:.0f} % in the cumulative distribution is the smallest that fails). The snapshots share "
            "most contacts, so the test is lenient; only the end-of-cycle stage is sampled", model=m,
            value=worst[3]))
    fig.suptitle("Fig. 10: distributions of f_n (left) and of tan η (right) at the same stage (end of cycle) of the "
                 "cycles of the ratcheting window", fontsize=11)
    fig.tight_layout()
    save(fig, out_dir, "fig10")
    return targets
