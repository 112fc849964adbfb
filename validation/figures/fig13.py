"""Fig. 13: force loops (f_n, f_t) and plastic slip ξ of tracked sliding contacts."""
import math

import numpy as np

import _micro
from _common import FAIL, INCONCLUSIVE, NOT_MEASURED, PASS, Target, fit_line, label, models_of, plt, save

TITLE = "Fig. 13 — force loops and plastic slip of sliding contacts"
PAPER = [
    "“Fig. 13(a) and (c) shows the trajectories of the normal and tangential components of the force for two sliding "
    "contacts. After a certain number of loading cycles, the contact forces reach a periodic regime, some of them "
    "reaching periodically the sliding condition. The load–unload asymmetry of the contact force loop produces a "
    "slip at the contact of the same amount and in the same direction during each loading cycle.” (section 4.2)",
    "“A measure for the plastic deformation of the sliding contact is given by ξ = (Δx_t^c − Δx_t^e)/ℓ […] "
    "Due to the load–unload asymmetry of the contact force loop, a net accumulation of plastic deformation is "
    "observed in each cycle.”",
    "Fig. 13 caption: “(a) and (c) Trajectories of the contact force of two selected sliding contacts. The dots "
    "denote the times t = 0, 0.5t0, …, 2t0, where t0 is the period of the cyclic loading. The dashed line shows the "
    "sliding condition |f_t| = μ|f_n|. (b) and (d) Plastic deformation ξ at the contacts shown in (a) and (c).”",
]

DRIFT = 0.5   # "the same slip per cycle": the fitted change of Δξ over the window ≤ 50 % of its mean
SHOWN = 2


def tracks(c):
    """{(i, j): dict of arrays} of the tracked pairs, rows in time order."""
    tr = _micro.micro_file(c, "tracked_contacts.csv")
    out = {}
    if not len(tr.get("t", [])):
        return out
    keys = np.column_stack([tr["i"], tr["j"]]).astype(int)
    for p in sorted({tuple(k) for k in keys}):
        sel = (keys[:, 0] == p[0]) & (keys[:, 1] == p[1])
        out[p] = {k: v[sel] for k, v in tr.items()}
    return out


def per_cycle(tr, cycles):
    """ξ at the end of each cycle and its increments; sliding samples and samples apart per cycle."""
    xi_end, slid, apart = [], [], []
    last = 0.0
    for n in cycles:
        sel = tr["cycle"] == n
        if sel.any():
            last = float(tr["xi"][sel][-1])
        xi_end.append(last)
        slid.append(int(tr["sliding"][sel].sum()))
        apart.append(int((tr["touching"][sel] == 0).sum()))
    d = np.diff(np.concatenate([[0.0], xi_end]))
    return np.array(xi_end), d, np.array(slid), np.array(apart)


def classify(tr, window):
    """(ratcheting, constant, Δξ over the window, relative drift): ratcheting = touching throughout the window and
    sliding in each of its cycles; constant = one sign and a fitted drift of Δξ ≤ DRIFT of its mean."""
    all_cycles = list(range(1, int(tr["cycle"].max()) + 1))
    _, d, slid, apart = per_cycle(tr, all_cycles)
    idx = [all_cycles.index(n) for n in window]
    d, slid, apart = d[idx], slid[idx], apart[idx]
    ratcheting = bool((slid > 0).all() and (apart == 0).all())
    mean = float(d.mean())
    f = fit_line(np.array(window, float), d)
    drift = abs(f.slope * (window[-1] - window[0])) / abs(mean) if mean != 0 else math.inf
    constant = ratcheting and (np.sign(d) == np.sign(mean)).all() and drift <= DRIFT
    return ratcheting, bool(constant), d, drift


def plot(cases, out_dir):
    targets = []
    models = [m for m in models_of(cases) if _micro.micro_cases(cases, m, _micro.LARGE)]
    if not models:
        return [Target("fig13.slip_per_cycle", "the same slip ξ per cycle at a sliding contact", NOT_MEASURED,
                       "no finished Δσ = 0.424 p0 load case with micro/ files (run with --micro)")]
    fig, ax = plt.subplots(len(models), 2 * SHOWN, figsize=(16, 4.3 * len(models)), squeeze=False)
    for mi, m in enumerate(models):
        c = _micro.micro_cases(cases, m, _micro.LARGE)[0]
        mu, t0 = _micro.mu(c), c.params["t0"]
        trs = tracks(c)
        cycles = c.params["cycles"]
        window = _micro.window(c, list(range(1, cycles + 1)))
        # The pairs drawn: those sliding at the most samples of the window (the ones that keep ratcheting).
        ranked = sorted(trs, key=lambda p: -int(trs[p]["sliding"][np.isin(trs[p]["cycle"], window)].sum()))
        cmap = plt.get_cmap("viridis")
        for k, p in enumerate(ranked[:SHOWN]):
            tr = trs[p]
            a, b = ax[mi, 2 * k], ax[mi, 2 * k + 1]
            for n in range(1, cycles + 1):
                sel = (tr["cycle"] == n) & (tr["touching"] > 0)
                a.plot(tr["fn"][sel], tr["ft"][sel], "-", lw=0.8, color=cmap((n - 1) / max(1, cycles - 1)))
            # dots every 0.5 t0 (the caption's), from the rows nearest those times
            marks = np.arange(0, 2 * cycles * t0 + 1e-12, 0.5 * t0)
            near = np.unique([int(np.argmin(np.abs(tr["t"] - tm))) for tm in marks])
            near = near[(np.abs(tr["t"][near] - marks[np.searchsorted(marks, tr["t"][near]).clip(0, len(marks) - 1)])
                         < t0 / 40) & (tr["touching"][near] > 0)]
            a.plot(tr["fn"][near], tr["ft"][near], "k.", ms=3, label="every 0.5 t0")
            top = 1.05 * max(tr["fn"].max(), 1e-9)
            a.plot([0, top], [0, mu * top], "k--", lw=0.8, label="|f_t| = μ f_n")
            a.plot([0, top], [0, -mu * top], "k--", lw=0.8)
            lo = max(0.0, tr["fn"][tr["touching"] > 0].min() * 0.9)
            a.set_xlim(lo, top)
            a.set_xlabel("f_n (N)")
            a.set_ylabel("f_t (N)")
            a.set_title(f"({'ac'[k]}) {label(m)}: pair ({p[0]}, {p[1]}), cycles 1–{cycles} (colour)", fontsize=8)
            a.legend(fontsize=7)
            x = tr["t"] / (2 * t0)
            b.plot(x, tr["xi"], "-", lw=0.8, color="tab:purple")
            xi_end, d, _, _ = per_cycle(tr, list(range(1, cycles + 1)))
            b.plot(np.arange(1, cycles + 1), xi_end, "ko", ms=3, label="end of cycle")
            b.set_xlabel("t / 2t0 (cycles)")
            b.set_ylabel("ξ (slip / ℓ)")
            b.ticklabel_format(axis="y", style="sci", scilimits=(-3, 3))
            b.set_title(f"({'bd'[k]}) plastic slip ξ of pair ({p[0]}, {p[1]})", fontsize=8)
            b.text(0.98, 0.03, f"Δξ per cycle, cycles {window[0]}–{window[-1]}:\n"
                   + ", ".join(f"{v:.2g}" for v in d[[n - 1 for n in window]]), transform=b.transAxes,
                   ha="right", va="bottom", fontsize=7, bbox=dict(facecolor="white", alpha=0.8, lw=0))
            b.legend(fontsize=7, loc="upper left")

        if len(window) < 3 or not trs:
            targets.append(Target("fig13.slip_per_cycle", "the same slip ξ per cycle at a sliding contact",
                                  NOT_MEASURED, "fewer than 3 cycles in the window or no tracked pair", model=m))
            continue
        res = {p: classify(trs[p], window) for p in trs}
        ratch = [p for p in res if res[p][0]]
        const = [p for p in ratch if res[p][1]]
        if not ratch:
            st = INCONCLUSIVE
        else:
            st = PASS if 2 * len(const) >= len(ratch) else FAIL
        detail = "; ".join(f"({p[0]}, {p[1]}): mean Δξ {res[p][2].mean():.2e}, drift {res[p][3]:.2f}"
                           f"{' — constant' if res[p][1] else ''}" for p in ratch)
        targets.append(Target(
            "fig13.slip_per_cycle", "the same slip ξ per cycle at a sliding contact", st,
            f"{len(trs)} tracked pairs (the most often sliding of cycle 1); {len(ratch)} touch and slide in every "
            f"cycle {window[0]}–{window[-1]}, {len(const)} of them with a constant slip per cycle. {detail} "
            f"(Δσ = {c.params['amplitude']:g} p0)",
            f"at least half of the pairs that slide in every window cycle have Δξ of one sign whose fitted change "
            f"over the window is ≤ {DRIFT:.0%} of its mean; INCONCLUSIVE when no tracked pair slides in every "
            "window cycle",
            "“the same amount and in the same direction during each loading cycle”: a decaying Δξ (the transient) is "
            "not the same amount; 50 % allows the sample-to-sample noise of ξ", model=m,
            value=len(const) / len(ratch) if ratch else None))
    fig.suptitle("Fig. 13: contact-force loops (f_n, f_t) and plastic slip ξ of the two tracked pairs that slide "
                 "most in the ratcheting window", fontsize=11)
    fig.tight_layout()
    save(fig, out_dir, "fig13")
    return targets
