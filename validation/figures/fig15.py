"""Fig. 15: the displacement field of one cycle (arrows) and its vorticity."""
import numpy as np

from matplotlib.collections import PolyCollection

import _micro
from _common import FAIL, INCONCLUSIVE, INFO, NOT_MEASURED, PASS, Target, label, models_of, plt, save

TITLE = "Fig. 15 — displacement field per cycle (vortices)"
PAPER = [
    "“It is interesting to observe the spatial correlation of such particle displacements. The most interesting "
    "deformation patterns is the formation of vorticity cells, see Fig. 15. Slow vorticity motion appears during the "
    "ratcheting regime, and fast motion vortices appear during the transition between two ratcheting regimes. […] "
    "Vortex structures are created and destroyed during the transitions.” (section 4.3)",
    "“The analysis of the displacement field per cycle of the particles shows that cyclic loading induce convective "
    "motion inside the sample. This motion appears in form of vortex-like structures, which persist during the "
    "ratcheting regime.” (section 5)",
    "Fig. 15 caption: “Displacement field during one loading cycle. The load amplitude is Δσ = 0.6 p0, and "
    "p0 = 0.001 k_n. The left image corresponds to the displacement per cycle during the ratcheting regime; the right "
    "one is the displacement per cycle during the transition between two ratcheting regimes. The arrows represent "
    "10³ Δu […], where Δu is the displacement of the particle per cycle.”",
]

NEAR = 1.5      # ℓ: neighbours (the first distance bin)
BINS = [0, 1.5, 2.5, 3.5, 4.5, 5.5, 7.0]  # ℓ
PERMS = 200


def fluctuation(x, u):
    """The non-affine part of a displacement field: u minus the least-squares affine field a + G x."""
    A = np.column_stack([np.ones(len(x)), x])
    coef, *_ = np.linalg.lstsq(A, u, rcond=None)
    return u - A @ coef


def correlation(x, du, pairs_bin):
    """C(r) = <δu_i · δu_j> over the pairs of each distance bin / <|δu|²>."""
    dots = (du[pairs_bin[0]] * du[pairs_bin[1]]).sum(axis=1)
    norm = (du ** 2).sum(axis=1).mean()
    out = np.full(len(BINS) - 1, np.nan)
    for k in range(len(BINS) - 1):
        sel = pairs_bin[2] == k
        if sel.sum() >= 10:
            out[k] = dots[sel].mean() / norm
    return out


def vortex_test(x, u, ell, seed=15):
    """Neighbours move together (C(first bin) above the shuffled fields' 97.5 %) and distant grains against each
    other (min C beyond the first bin below the shuffled 2.5 %): the signature of swirls. The shuffled fields keep
    the values of δu and lose their positions."""
    du = fluctuation(x, u)
    i, j = np.triu_indices(len(x), 1)
    r = np.hypot(*(x[i] - x[j]).T) / ell
    b = np.digitize(r, BINS) - 1
    keep = (b >= 0) & (b < len(BINS) - 1)
    pb = (i[keep], j[keep], b[keep])
    c = correlation(x, du, pb)
    rng = np.random.default_rng(seed)
    null = np.array([correlation(x, du[rng.permutation(len(du))], pb) for _ in range(PERMS)])
    near_hi = np.nanquantile(null[:, 0], 0.975)
    far_lo = np.nanquantile(np.nanmin(null[:, 1:], axis=1), 0.025)
    near_ok = c[0] > near_hi
    far_ok = np.nanmin(c[1:]) < far_lo
    return dict(c=c, near=c[0], near_hi=near_hi, far=np.nanmin(c[1:]), far_lo=far_lo,
                far_at=int(np.nanargmin(c[1:])) + 1, signature=bool(near_ok and far_ok), near_ok=bool(near_ok),
                far_ok=bool(far_ok), du=du)


def _field(ax, c, n, title, fluct=False):
    p = _micro.particles(c, n)
    ell = c.params["cell_size"]
    x = np.column_stack([p["x"] - p["ux"], p["y"] - p["uy"]])  # positions at the cycle's start
    u = np.column_stack([p["ux"], p["uy"]])
    loose = _micro.rattlers(c, n)
    if fluct:
        u = u.copy()
        u[~loose] = fluctuation(x[~loose], u[~loose])
    w = np.where(loose, 0.0, p["vorticity"])
    lim = np.quantile(np.abs(w[~loose]), 0.98) if (~loose).any() else 1.0
    polys = _micro.polygons(c, n - 1)
    if polys is not None:
        pc = PolyCollection(polys, array=w, cmap="coolwarm", edgecolors="0.5", linewidths=0.3)
        pc.set_clim(-lim, lim)
        ax.add_collection(pc)
        ax.add_collection(PolyCollection([q for q, r in zip(polys, loose) if r], facecolors="white",
                                         edgecolors="0.5", linewidths=0.3, hatch="////"))
        plt.colorbar(pc, ax=ax, fraction=0.04, pad=0.01, extend="both").set_label(
            "vorticity over the cycle (clockwise +)", fontsize=7)
    # Arrow scale from the skeleton (rattlers move by far more and would hide it): 95 % of arrows ≤ 0.8 ℓ.
    mag = np.linalg.norm(u[~loose], axis=1)
    scale = 0.8 * ell / max(np.quantile(mag, 0.95) if len(mag) else 0.0, 1e-300)
    s = ~loose
    ax.quiver(x[s, 0], x[s, 1], u[s, 0] * scale, u[s, 1] * scale, angles="xy", scale_units="xy", scale=1,
              width=0.003, color="k")
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_axis_off()
    ax.set_title(f"{title}\narrows: {scale:.3g} × Δu; {int(loose.sum())} rattlers (< 3 contacts, hatched) left out",
                 fontsize=8)
    return x, u


def plot(cases, out_dir):
    targets = []
    models = [m for m in models_of(cases) if _micro.micro_cases(cases, m, _micro.LARGE)]
    if not models:
        return [Target("fig15.vortices", "vortex-like displacement field per cycle", NOT_MEASURED,
                       "no finished Δσ = 0.424 p0 load case with micro/ files (run with --micro)")]
    fig, ax = plt.subplots(len(models), 3, figsize=(17, 5.6 * len(models)), squeeze=False)
    for mi, m in enumerate(models):
        c = _micro.micro_cases(cases, m, _micro.LARGE)[0]
        snaps = [n for n in _micro.snapshots(c) if n > 0]
        window = _micro.window(c, snaps)
        last = snaps[-1]
        ell = c.params["cell_size"]
        _field(ax[mi, 0], c, snaps[0], f"{label(m)}, Δσ = {c.params['amplitude']:g} p0: Δu over cycle {snaps[0]} "
               "(the transient)")
        _field(ax[mi, 1], c, last, f"Δu over cycle {last} (window: cycles {window[0] if window else '–'}–{last})")
        _field(ax[mi, 2], c, last, f"cycle {last}: non-affine part (Δu minus its least-squares affine field)",
               fluct=True)
        if len(window) < 1:
            targets.append(Target("fig15.vortices", "vortex-like displacement field per cycle", NOT_MEASURED,
                                  "no snapshot in the window", model=m))
            continue
        res = {}
        for n in window:
            p = _micro.particles(c, n)
            x = np.column_stack([p["x"] - p["ux"], p["y"] - p["uy"]])
            s = ~_micro.rattlers(c, n)
            res[n] = vortex_test(x[s], np.column_stack([p["ux"], p["uy"]])[s], ell)
        sig = [n for n in window if res[n]["signature"]]
        none = [n for n in window if not res[n]["near_ok"] and not res[n]["far_ok"]]
        if 2 * len(sig) > len(window):
            st = PASS
        elif 2 * len(none) > len(window):
            st = FAIL
        else:
            st = INCONCLUSIVE
        r = res[last]
        centres = [0.5 * (BINS[k] + BINS[k + 1]) for k in range(len(BINS) - 1)]
        targets.append(Target(
            "fig15.vortices", "vortex-like displacement field per cycle", st,
            f"non-affine Δu of the grains with ≥ 3 contacts, cycles {window[0]}–{window[-1]}: the swirl signature "
            f"in {len(sig)} of {len(window)} "
            f"cycles, no spatial structure at all in {len(none)}. Cycle {last}: C(r < {NEAR} ℓ) = {r['near']:.2f} "
            f"(shuffled 97.5 %: {r['near_hi']:.2f}), min C = {r['far']:.2f} at r ≈ {centres[r['far_at']]:.1f} ℓ "
            f"(shuffled 2.5 %: {r['far_lo']:.2f}); C(r) = " + ", ".join(f"{v:.2f}" for v in r["c"])
            + f" at r ≈ {', '.join(f'{v:g}' for v in centres)} ℓ (Δσ = {c.params['amplitude']:g} p0)",
            "in most window cycles, neighbours' non-affine displacements correlated and distant ones anticorrelated "
            f"beyond {PERMS} position-shuffled fields (97.5 % / 2.5 %); FAIL when most cycles show neither",
            "a vortex moves grains on its opposite sides in opposite directions: positive C(r) near, negative at the "
            "vortex size. A 10 × 10 sample holds vortices of a few ℓ at most; the shuffle keeps the δu values",
            model=m, value=len(sig) / len(window)))
        # Persistence of the pattern through the window (the text's "persist during the ratcheting regime").
        pers = []
        for a, b in zip(window, window[1:]):
            p_a, p_b = _micro.particles(c, a), _micro.particles(c, b)
            s = ~(_micro.rattlers(c, a) | _micro.rattlers(c, b))
            xa = np.column_stack([p_a["x"] - p_a["ux"], p_a["y"] - p_a["uy"]])[s]
            xb = np.column_stack([p_b["x"] - p_b["ux"], p_b["y"] - p_b["uy"]])[s]
            da = fluctuation(xa, np.column_stack([p_a["ux"], p_a["uy"]])[s])
            db = fluctuation(xb, np.column_stack([p_b["ux"], p_b["uy"]])[s])
            pers.append(float((da * db).sum() / np.sqrt((da ** 2).sum() * (db ** 2).sum())))
        if pers:
            targets.append(Target(
                "fig15.persistence", "the non-affine displacement pattern persists from cycle to cycle", INFO,
                "correlation of consecutive cycles' non-affine Δu fields, cycles " + f"{window[0]}–{window[-1]}: "
                + ", ".join(f"{v:.2f}" for v in pers), "", "1: the same pattern every cycle; 0: unrelated",
                model=m))
    fig.suptitle("Fig. 15: displacement per cycle (arrows) on the grains coloured by the cycle's vorticity",
                 fontsize=11)
    fig.tight_layout()
    save(fig, out_dir, "fig15")
    return targets
