"""Section 2 and 4.2: the Voronoi sample and the coordination number."""
import math
import tomllib

import numpy as np

from _common import FAIL, INFO, NOT_MEASURED, PASS, Target, done, label, plt, save

ORDER = 10  # first in the report
TITLE = "Sample — Voronoi statistics and coordination number (section 2, section 4.2)"
PAPER = [
    "“This method produces a range of areas of polygons following a Gaussian distribution with mean value ℓ² "
    "and variance of 0.36ℓ². The number of edges of the polygons is distributed between 4 and 8 for 98.7% of the "
    "polygons, with a mean value of 6.” (section 2)",
    "“For small deviatoric loads (i.e. Δσ < 0.5Δσ_max, where Δσ_max is the peak value), anisotropy in the contact "
    "network is almost absent, and the coordination number of the packing keeps approximately its initial value "
    "N0 ≈ 4.4 in all the simulations.” (section 4.2)",
]


def _load(path):
    with open(path, "rb") as f:
        return tomllib.load(f)


def _area(v):
    x, y = v[:, 0], v[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def _contacts(prepared):
    """Distinct touching particle pairs (from the stored tangential springs:
    one per touching pair with friction, law B one per vertex–edge point) and
    which particles touch a wall (from the wall positions and the shapes)."""
    parts = prepared["particle"]
    pairs = {(s["i"], s["j"]) for s in prepared.get("contact_spring", []) if s["j"] >= 0}
    left, right, bottom, top = prepared["walls"]["position"]
    at_wall = []
    for p in parts:
        v = np.array(p["vertices"])
        r = p.get("radius", 0.0)
        at_wall.append(v[:, 0].min() - r < left or v[:, 0].max() + r > right or
                       v[:, 1].min() - r < bottom or v[:, 1].max() + r > top)
    return parts, pairs, np.array(at_wall)


def coordination(prepared):
    parts, pairs, at_wall = _contacts(prepared)
    n = len(parts)
    deg = np.zeros(n)
    for i, j in pairs:
        deg[i] += 1
        deg[j] += 1
    bulk = ~at_wall
    return {"z": 2 * len(pairs) / n, "z_bulk": float(deg[bulk].mean()) if bulk.any() else math.nan,
            "bulk": int(bulk.sum()), "n": n, "deg": deg, "at_wall": at_wall, "pairs": pairs}


def plot(cases, out_dir):
    targets = []
    packs = done(cases, kind="pack")
    edges, areas = [], []
    stats = []
    for c in packs:
        s = c.stats()
        stats.append(s)
        cell = c.params["cell_size"]
        for p in _load(c.file("sample.toml"))["particle"]:
            v = np.array(p["vertices"])
            edges.append(len(v))
            areas.append(_area(v) / cell ** 2)
    edges, areas = np.array(edges), np.array(areas)
    finished = done(cases, kind="prepare")
    preps = [c for c in finished if "preparation_mu" not in c.params]  # the ones the load cases start from
    variants = [c for c in finished if "preparation_mu" in c.params]
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.6))
    if len(edges):
        ks = np.arange(3, 11)
        ax[0].bar(ks, [np.mean(edges == k) for k in ks], color="0.6")
        ax[0].set_xlabel("edges per cell")
        ax[0].set_ylabel("fraction of cells")
        ax[0].set_title(f"{len(packs)} samples of {packs[0].params['cells']}×{packs[0].params['cells']} cells: "
                        f"{100 * np.mean((edges >= 4) & (edges <= 8)):.1f} % with 4–8 edges", fontsize=9)
        ax[1].hist(areas, bins=30, density=True, color="0.6", label="cell areas")
        m, sd = areas.mean(), areas.std()
        x = np.linspace(areas.min(), areas.max(), 200)
        ax[1].plot(x, np.exp(-0.5 * ((x - m) / sd) ** 2) / (sd * math.sqrt(2 * math.pi)), "k-",
                   label=f"Gaussian, mean {m:.3f}, sd {sd:.3f}")
        ax[1].set_xlabel("area / ℓ²")
        ax[1].set_ylabel("probability density")
        ax[1].legend(fontsize=8)
    if preps:
        c = preps[0]
        prepared = _load(c.prepared_path)
        co = coordination(prepared)
        from matplotlib.collections import PolyCollection, LineCollection
        polys = [np.array(p["vertices"]) for p in prepared["particle"]]
        cmap = plt.get_cmap("viridis")
        zmax = max(6, co["deg"].max())
        ax[2].add_collection(PolyCollection(polys, facecolors=[cmap(d / zmax) for d in co["deg"]],
                                            edgecolors="k", linewidths=0.3))
        cent = np.array([v.mean(axis=0) for v in polys])
        ax[2].add_collection(LineCollection([[cent[i], cent[j]] for i, j in co["pairs"]], colors="w", linewidths=0.8))
        l, r, b, t = prepared["walls"]["position"]
        ax[2].plot([l, r, r, l, l], [b, b, t, t, b], "k-", lw=1)
        ax[2].set_aspect("equal")
        ax[2].autoscale_view()
        ax[2].set_axis_off()
        ax[2].set_title(f"prepared, {label(c.model)}, seed {c.seed}\nz = {co['z']:.2f}, away from the walls "
                        f"{co['z_bulk']:.2f} (colour: contacts per grain)", fontsize=8)
        sm = plt.cm.ScalarMappable(cmap=cmap, norm=plt.Normalize(0, zmax))
        fig.colorbar(sm, ax=ax[2], fraction=0.04, label="contacts")
    fig.tight_layout()
    save(fig, out_dir, "sample_voronoi")

    # -- Voronoi targets
    if not packs:
        for key, name in [("sample.edges", "mean number of edges 6"), ("sample.f48", "98.7 % of cells with 4–8 edges"),
                          ("sample.area", "mean area ℓ²")]:
            targets.append(Target(key, name, NOT_MEASURED, "no pack case finished"))
    else:
        n_cells = len(edges)
        per_sample_f = ", ".join(f"{100 * s['fraction_4_to_8']:.1f}" for s in stats)
        per_sample_var = ", ".join(f"{s['area_variance']:.4f}" for s in stats)
        me = float(np.mean([s["mean_edges"] for s in stats]))
        targets.append(Target("sample.edges", "mean number of edges = 6", PASS if abs(me - 6) < 1e-9 else FAIL,
                              f"{me:.12g} ({len(stats)} samples)", "|mean − 6| < 1e-9",
                              "exact: Euler's formula gives mean degree 6 for any periodic tessellation "
                              "(mean over all cells of a sample)", value=me))
        f = float(np.mean((edges >= 4) & (edges <= 8)))
        sd = math.sqrt(0.987 * 0.013 / n_cells)
        tol = max(3 * sd, 0.005)
        targets.append(Target("sample.f48", "fraction of cells with 4–8 edges ≈ 98.7 %",
                              PASS if abs(f - 0.987) <= tol else FAIL,
                              f"{100 * f:.2f} % of {n_cells} cells (per sample "
                              f"{per_sample_f} %)",
                              f"|f − 98.7 %| ≤ {100 * tol:.2f} %",
                              f"3 binomial standard deviations of a fraction of {n_cells} cells "
                              f"(√(p(1−p)/n) = {100 * sd:.2f} %), at least 0.5 %", value=f))
        am = float(np.mean([s["area_mean"] for s in stats]))
        targets.append(Target("sample.area", "mean cell area = ℓ²", PASS if abs(am - 1) < 1e-9 else FAIL,
                              f"{am:.12g} ℓ²", "|mean − 1| < 1e-9",
                              "exact: the periodic cells tile the box of N ℓ²", value=am))
        skew = float(((areas - areas.mean()) ** 3).mean() / areas.std() ** 3)
        kurt = float(((areas - areas.mean()) ** 4).mean() / areas.std() ** 4 - 3)
        targets.append(Target("sample.gaussian", "Gaussian distribution of the areas",
                              PASS if abs(skew) <= 0.5 and abs(kurt) <= 1 else FAIL,
                              f"skewness {skew:.3f}, excess kurtosis {kurt:.3f} ({n_cells} cells)",
                              "|skewness| ≤ 0.5 and |excess kurtosis| ≤ 1",
                              "the paper says only “Gaussian”; the areas of a jittered lattice are bounded, so exact "
                              "normality is not expected: a shape check, loose on purpose", value=skew))
        var = float(areas.var())
        targets.append(Target("sample.variance", "area spread (paper: “variance of 0.36ℓ²”)", INFO,
                              f"variance {var:.4f} ℓ⁴, sd {math.sqrt(var):.4f} ℓ² (per sample "
                              f"{per_sample_var} ℓ⁴)",
                              "none: 0.36 ℓ² is dimensionally a standard deviation, and neither reading (variance "
                              "0.36 ℓ⁴, sd 0.36 ℓ²) matches", "—", value=var))

    # -- coordination after the isotropic compression
    for c in preps:
        co = coordination(_load(c.prepared_path))
        pr = c.prepared()
        z, zb = co["z"], co["z_bulk"]
        targets.append(Target("sample.coordination", "coordination after isotropic compression ≈ 4.4",
                              PASS if abs(zb - 4.4) <= 0.3 else FAIL,
                              f"{zb:.2f} away from the walls ({co['bulk']} of {co['n']} grains); whole sample "
                              f"{z:.2f} (sprat: {pr['coordination']:.3g}){'' if pr['converged'] else '; preparation did not reach the kinetic-energy threshold'}",
                              "|z − 4.4| ≤ 0.3, z over the grains touching no wall",
                              "the paper gives 4.4 to two digits with no spread; ±0.3 covers the seed-to-seed spread "
                              "of a 400-grain sample (±0.1) and the count of borderline contacts. The grains at the "
                              "walls (36 % at 10 × 10, 19 % at 20 × 20) miss their wall contacts in z, so the "
                              "criterion uses the grains away from them", model=c.model, value=zb))
    # -- the same preparation at another friction coefficient (the paper does not say which it used)
    for c in variants:
        pr, mu = c.prepared(), c.params["preparation_mu"]
        base = next((b for b in preps if b.model == c.model and b.seed == c.seed), None)
        than = (f"; prepared at the load cases' μ: {base.prepared()['coordination']:.2f}, Φ = "
                f"{base.prepared()['phi']:.4f}" if base else "")
        targets.append(Target("sample.coordination_preparation_mu",
                              f"coordination after an isotropic compression at μ = {mu:g} (sensitivity)", INFO,
                              f"{pr['coordination']:.2f} whole sample, Φ = {pr['phi']:.4f}{than}",
                              "none: the paper does not say at which friction its samples were compressed; "
                              "this shows how much z depends on it", "—", model=c.model, value=pr["coordination"]))
    # -- coordination during the cycles (section 4.2: it keeps its initial value)
    for m in sorted({c.model for c in preps}):
        dev, worst = [], None
        for c in done(cases, kind="ratchet", model=m):
            cy = c.cycles()
            if c.params["amplitude"] > 0.25 or not len(cy.get("coordination", [])):
                continue  # the statement is for Δσ < 0.5 Δσ_max
            z0 = c.prepare_case.prepared()["coordination"]
            d = float(np.max(np.abs(cy["coordination"] - z0)) / z0)
            dev.append(d)
            if worst is None or d >= worst[0]:
                worst = (d, c)
        if not dev:
            targets.append(Target("sample.coordination_cycles", "coordination keeps its initial value while cycling",
                                  NOT_MEASURED, "no finished load case with Δσ ≤ 0.25 p0", model=m))
            continue
        targets.append(Target("sample.coordination_cycles",
                              "coordination keeps its initial value while cycling (Δσ ≤ 0.25 p0)",
                              PASS if worst[0] <= 0.05 else FAIL,
                              f"largest change {100 * worst[0]:.1f} % ({worst[1].name}); {len(dev)} case(s)",
                              "max over cycles |z_N − z_0| / z_0 ≤ 5 %",
                              "“approximately”: 5 % is 0.2 contacts per grain at 4.4, the paper's two digits; "
                              "Δσ = 0.424 p0 is left out as it may exceed 0.5 Δσ_max", model=m, value=worst[0]))
    return targets
