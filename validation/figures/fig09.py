"""Fig. 9: the contact-force network and the f_t–f_n cloud with the Coulomb lines."""
import numpy as np

from matplotlib.collections import LineCollection, PolyCollection

import _micro
from _common import FAIL, INFO, NOT_MEASURED, PASS, Target, fmt, label, models_of, plt, save

TITLE = "Fig. 9 — contact-force network and the f_t–f_n cloud"
PAPER = [
    "“As shown in Fig. 9, the stress applied on the boundary of the assembly is transmitted through force chains "
    "along which the contact forces are stronger than on average. Force chains lead to a wide distribution of the "
    "contact forces in both the tangential and normal directions.” (section 4.1)",
    "Fig. 9 caption: “Left: Contact force network in an isotropically compressed sample. The width of the lines "
    "represents the magnitude of the normal force. Right: Distribution of contact forces. Each point represents the "
    "normal and tangential component of the contact force. Dashed lines represent the sliding condition "
    "|f_t| = ±μ|f_n|.”",
]

# Relative rounding allowed above the Coulomb cap: the cap is |f_t| = μ f_n
# exactly, and tan η = |f_t|/f_n is one division (law B: sums over points).
ROUNDING = 1e-9


def _network(ax, c, n, title):
    ct, pt = _micro.contacts(c, n), _micro.particles(c, n)
    polys = _micro.polygons(c, n)
    if polys is not None:
        ax.add_collection(PolyCollection(polys, facecolors="0.93", edgecolors="0.6", linewidths=0.4))
    x, y = pt["x"], pt["y"]
    i, j = ct["i"].astype(int), ct["j"].astype(int)
    a = np.column_stack([x[i], y[i]])
    b = np.where((j >= 0)[:, None], np.column_stack([x[np.maximum(j, 0)], y[np.maximum(j, 0)]]),
                 np.column_stack([ct["x"], ct["y"]]))  # wall contacts: centre to the contact point
    fn = ct["fn"]
    w = 0.3 + 4.5 * fn / fn.max() if len(fn) and fn.max() > 0 else np.ones(len(fn))
    sl = ct["sliding"] > 0
    segs = np.stack([a, b], axis=1)
    ax.add_collection(LineCollection(segs[~sl], linewidths=w[~sl], colors="k"))
    ax.add_collection(LineCollection(segs[sl], linewidths=w[sl], colors="tab:red"))
    wl = _micro.walls(c)
    if wl:
        l, r, bo, t = wl
        ax.plot([l, r, r, l, l], [bo, bo, t, t, bo], color="0.4", lw=0.8)
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_axis_off()
    ax.set_title(f"{title}\n{int((j >= 0).sum())} particle pairs, {int(sl.sum())} sliding (red); "
                 f"width ∝ f_n (max {fmt(fn.max())} N)", fontsize=8)


def plot(cases, out_dir):
    targets = []
    models = [m for m in models_of(cases) if _micro.micro_cases(cases, m, _micro.LARGE)]
    if not models:
        return [Target("fig09.coulomb_cone", "every contact force inside the Coulomb cone |f_t| ≤ μ f_n",
                       NOT_MEASURED, "no finished Δσ = 0.424 p0 load case with micro/ files (run with --micro)")]
    fig, ax = plt.subplots(len(models), 3, figsize=(15, 5.2 * len(models)), squeeze=False)
    for mi, m in enumerate(models):
        c = _micro.micro_cases(cases, m, _micro.LARGE)[0]
        snaps = _micro.snapshots(c)
        mu, mu_w = _micro.mu(c), _micro.wall_mu(c)
        last = snaps[-1]
        _network(ax[mi, 0], c, 0, f"{label(m)}: isotropically compressed (start of cycling)")
        _network(ax[mi, 1], c, last, f"end of cycle {last} (Δσ = {c.params['amplitude']:g} p0)")
        a = ax[mi, 2]
        for n, col, mk in [(0, "tab:blue", "o"), (last, "tab:orange", "s")]:
            ct = _micro.contacts(c, n)
            pp = ct["j"] >= 0
            sl = pp & (ct["sliding"] > 0)
            a.scatter(ct["fn"][pp & ~sl], ct["ft"][pp & ~sl], s=9, marker=mk, facecolors="none", edgecolors=col,
                      linewidths=0.6, label=f"N = {n}: {int(pp.sum())} particle pairs")
            if sl.any():
                a.scatter(ct["fn"][sl], ct["ft"][sl], s=12, marker=mk, color=col, edgecolors="tab:red",
                          linewidths=0.8, label=f"N = {n}: sliding ({int(sl.sum())})")
        fmax = max(_micro.contacts(c, n)["fn"].max() for n in (0, last))
        xs = np.array([0, 1.05 * fmax])
        a.plot(xs, mu * xs, "k--", lw=0.9, label=f"|f_t| = μ f_n, μ = {mu:g}")
        a.plot(xs, -mu * xs, "k--", lw=0.9)
        a.set_xlim(0, 1.05 * fmax)
        a.set_xlabel("f_n (N)")
        a.set_ylabel("f_t (N)")
        a.set_title(f"{label(m)}: contact forces, particle pairs (walls: μ_wall = {mu_w:g})", fontsize=8)
        a.legend(fontsize=7, loc="upper left")

        # The cone over every snapshot and contact (walls against their own μ).
        worst, worst_w, count, count_w, over = 0.0, 0.0, 0, 0, 0
        at_cap, n_sl = [], 0
        for n in snaps:
            ct = _micro.contacts(c, n)
            pp = ct["j"] >= 0
            fn, ft = ct["fn"], np.abs(ct["ft"])
            ratio = np.where(fn[pp] > 0, ft[pp] / np.maximum(fn[pp], 1e-300), np.where(ft[pp] > 0, np.inf, 0))
            worst = max(worst, float(ratio.max() / mu) if len(ratio) and mu > 0 else 0.0)
            over += int((ft[pp] > mu * fn[pp] * (1 + ROUNDING)).sum())
            count += int(pp.sum())
            excess = ft[~pp] - mu_w * fn[~pp] * (1 + ROUNDING)
            worst_w = max(worst_w, float(excess.max()) if len(excess) else 0.0)
            over += int((excess > 0).sum())
            count_w += int((~pp).sum())
            sl = pp & (ct["sliding"] > 0)
            n_sl += int(sl.sum())
            at_cap.extend((ct["tan_eta"][sl] / mu).tolist())
        st = PASS if over == 0 else FAIL
        targets.append(Target(
            "fig09.coulomb_cone", "every contact force inside the Coulomb cone |f_t| ≤ μ f_n", st,
            f"{count} particle-pair and {count_w} wall contacts over the {len(snaps)} snapshots (N = 0…{last}): "
            f"largest tan η / μ = 1 {'+' if worst >= 1 else '−'} {abs(worst - 1):.2g}; wall contacts: largest "
            f"|f_t| − μ_wall f_n = {worst_w:.3g} N; "
            f"{over} outside", f"no contact with |f_t| > μ f_n (1 + {ROUNDING:g})",
            "the cap is exact; the tolerance is rounding only. Elastic forces (what the cap acts on); "
            "walls against μ_wall", model=m, value=worst))
        at_cap = np.array(at_cap)
        targets.append(Target(
            "fig09.sliding_at_cap", "sliding contacts sit on the Coulomb line", INFO,
            f"{n_sl} sliding particle-pair contacts over the snapshots; tan η / μ of them: "
            + (f"min {at_cap.min():.6g}, median {np.median(at_cap):.6g}" if len(at_cap) else "none"),
            "", "law A: one point at the cap, tan η = μ; law B: a pair slides when any of its points does, so its "
                "summed tan η can be below μ", model=m))
    fig.suptitle("Fig. 9: force network (line width ∝ f_n, sliding contacts red) and the f_t–f_n cloud with "
                 "|f_t| = μ f_n", fontsize=11)
    fig.tight_layout()
    save(fig, out_dir, "fig09")
    return targets
