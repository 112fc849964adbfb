"""Fig. 14: one particle's position after each cycle; the displacement per cycle of every particle."""
import math

import numpy as np

import _micro
from _common import FAIL, NOT_MEASURED, PASS, Target, fit_line, label, models_of, plt, save

TITLE = "Fig. 14 — one particle's position after each cycle"
PAPER = [
    "“During the ratcheting regime, there is a constant accumulation of plastic deformation per cycle at each one of "
    "the sliding contacts. An immediate consequence of this fact is that each particle within the packing has a "
    "certain displacement and accumulates the same rotation for each cycle. The typical displacement of one particle "
    "during the cyclic loading is shown in Fig. 14. During the ratcheting regime, the particle moves the same amount "
    "in each cycle. This displacement remains constant during the long time of a ratcheting regime, but it changes "
    "abruptly during the transition between two ratcheting regimes.” (section 4.3)",
    "Fig. 14 caption: “Position of a single particle after each cycle. The detail shows the displacement during the "
    "ratcheting regime.”",
]

SCATTER = 0.5  # per-cycle displacement vectors within 50 % (rms) of their mean
DRIFT = 0.5    # and their fitted change over the window ≤ 50 % of the mean (a decaying transient is not constant)


def displacements(c, cycles):
    """(particles × cycles × 2) displacement over each cycle, in ℓ."""
    ell = c.params["cell_size"]
    return np.stack([np.column_stack([_micro.particles(c, n)["ux"], _micro.particles(c, n)["uy"]]) / ell
                     for n in cycles], axis=1)


def constancy(d, window):
    """Relative rms scatter and relative fitted drift of each particle's per-cycle displacement vectors."""
    mean = d.mean(axis=1)
    norm = np.linalg.norm(mean, axis=1)
    scatter = np.sqrt((np.linalg.norm(d - mean[:, None, :], axis=2) ** 2).mean(axis=1)) / np.maximum(norm, 1e-300)
    x = np.array(window, float) - np.mean(window)
    slope = (d * x[None, :, None]).sum(axis=1) / (x ** 2).sum()
    drift = np.linalg.norm(slope, axis=1) * (window[-1] - window[0]) / np.maximum(norm, 1e-300)
    return scatter, drift


def central(c):
    p = _micro.particles(c, 0)
    cx, cy = np.median(p["x"]), np.median(p["y"])
    return int(np.argmin(np.hypot(p["x"] - cx, p["y"] - cy)))


def plot(cases, out_dir):
    targets = []
    models = [m for m in models_of(cases) if _micro.micro_cases(cases, m, _micro.LARGE)]
    if not models:
        return [Target("fig14.displacement_per_cycle", "constant displacement per cycle in a ratcheting regime",
                       NOT_MEASURED, "no finished Δσ = 0.424 p0 load case with micro/ files (run with --micro)")]
    fig, ax = plt.subplots(len(models), 3, figsize=(16, 4.8 * len(models)), squeeze=False)
    for mi, m in enumerate(models):
        c = _micro.micro_cases(cases, m, _micro.LARGE)[0]
        snaps = [n for n in _micro.snapshots(c) if n > 0]
        window = _micro.window(c, snaps)
        k = central(c)
        ell = c.params["cell_size"]
        pts = np.array([[0.0, 0.0]] + [[_micro.particles(c, n)["ux_total"][k], _micro.particles(c, n)["uy_total"][k]]
                                       for n in snaps]) / ell
        a = ax[mi, 0]
        a.plot(pts[:, 0], pts[:, 1], "-o", ms=3, lw=0.8, color="tab:blue")
        for n, (x, y) in zip([0] + snaps, pts):
            a.annotate(str(n), (x, y), fontsize=6, xytext=(3, 3), textcoords="offset points")
        a.set_xlabel("x − x₀ (ℓ)")
        a.set_ylabel("y − y₀ (ℓ)")
        a.set_aspect("equal", adjustable="datalim")
        a.ticklabel_format(style="sci", scilimits=(-3, 3))
        a.set_title(f"{label(m)}, Δσ = {c.params['amplitude']:g} p0: particle {k} (nearest the centre) after each "
                    "cycle (labels: N)", fontsize=8)
        ins = ax[mi, 1]  # the detail: the ratcheting window
        if len(window) >= 2:
            w = pts[[snaps.index(n) + 1 for n in window]]
            ins.plot(w[:, 0], w[:, 1], "-o", ms=3, lw=0.8, color="tab:red")
            for n, (x, y) in zip(window, w):
                ins.annotate(str(n), (x, y), fontsize=7, xytext=(3, 3), textcoords="offset points")
            ins.set_aspect("equal", adjustable="datalim")
            ins.ticklabel_format(useOffset=False)
            ins.set_xlabel("x − x₀ (ℓ)")
            ins.set_ylabel("y − y₀ (ℓ)")
            ins.set_title(f"detail: cycles {window[0]}–{window[-1]} (the ratcheting window)", fontsize=8)
        d = displacements(c, snaps)
        mag = np.linalg.norm(d, axis=2)
        b = ax[mi, 2]
        q = np.percentile(mag, [10, 50, 90], axis=0)
        b.fill_between(snaps, q[0], q[2], color="0.85", label="all particles, 10–90 %")
        b.plot(snaps, q[1], "k-", lw=1, label="all particles, median")
        b.plot(snaps, mag[k], "o-", ms=3, color="tab:blue", lw=0.8, label=f"particle {k}")
        b.set_yscale("log")
        b.set_xlabel("cycle N")
        b.set_ylabel("|Δu| over the cycle (ℓ)")
        b.set_title("displacement per cycle", fontsize=8)
        b.legend(fontsize=7)

        if len(window) < 3:
            targets.append(Target("fig14.displacement_per_cycle", "constant displacement per cycle in a ratcheting "
                                  "regime", NOT_MEASURED, "fewer than 3 snapshots in the window", model=m))
            continue
        scatter, drift = constancy(d[:, [snaps.index(n) for n in window], :], window)
        const = (scatter <= SCATTER) & (drift <= DRIFT)
        frac = float(const.mean())
        f = fit_line(np.array(window, float), np.log(np.median(mag[:, [snaps.index(n) for n in window]], axis=0)))
        targets.append(Target(
            "fig14.displacement_per_cycle", "constant displacement per cycle in a ratcheting regime",
            PASS if frac >= 0.5 else FAIL,
            f"cycles {window[0]}–{window[-1]}: {100 * frac:.0f} % of the {len(const)} particles move by a constant "
            f"vector per cycle (median rms scatter {np.median(scatter):.2f}, median drift {np.median(drift):.2f} of "
            f"the mean); particle {k}: scatter {scatter[k]:.2f}, drift {drift[k]:.2f}; the median |Δu| changes by a "
            f"factor {math.exp(f.slope):.2f} per cycle (Δσ = {c.params['amplitude']:g} p0)",
            f"at least half of the particles with a per-cycle displacement whose rms scatter and fitted change over "
            f"the window are both ≤ {SCATTER:.0%} of its mean",
            "“moves the same amount in each cycle”, for “each particle”; 50 % allows the noise of a few cycles. A "
            "decaying displacement (the transient) fails the drift part", model=m, value=frac))
    fig.suptitle("Fig. 14: position of one particle after each cycle (detail: the ratcheting window) and the "
                 "displacement per cycle", fontsize=11)
    fig.tight_layout()
    save(fig, out_dir, "fig14")
    return targets
