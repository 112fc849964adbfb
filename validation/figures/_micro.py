"""Loaders shared by the micromechanics figure modules (Figs. 9–11, 13–15):
the files `sprat ratchet` writes into <case>/micro/ with `[output] micro = true`
(columns: README, `sprat ratchet` output files)."""
from __future__ import annotations

import glob
import math
import os
import re
import tomllib

import numpy as np

from _common import done, read_csv

# Cases drawn by the figures: Fig. 5's amplitude (the paper's Figs. 9, 13–15
# are of large-amplitude runs) and, for eq. 7, the intermediate one.
LARGE = 0.424


def has_micro(case) -> bool:
    return os.path.exists(os.path.join(case.micro_dir, "fabric.csv"))


def micro_cases(cases, model=None, amplitude=None):
    """Finished load cases with micro/ files, ordered by seed (the first is the one drawn)."""
    out = [c for c in done(cases, kind="ratchet", model=model) if has_micro(c) and "dt_factor" not in c.params
           and "preparation_mu" not in c.params
           and c.params["amplitude"] > 0 and abs(c.params["t0_ts"] - max_t0(cases)) < 1e-9
           and (amplitude is None or abs(c.params["amplitude"] - amplitude) < 1e-12)]
    return sorted(out, key=lambda c: (c.seed, -c.params["amplitude"]))


def max_t0(cases):
    """The profile's main period (Fig. 6's): the longest of the load cases."""
    ts = [c.params["t0_ts"] for c in cases if c.kind == "ratchet"]
    return max(ts) if ts else 0


def micro_file(case, name):
    return case._load("micro:" + name, lambda: read_csv(os.path.join(case.micro_dir, name)))


def snapshots(case) -> list[int]:
    """The cycles N with a cycle_N_contacts.csv (N = 0: the start of cycling)."""
    ns = []
    for p in glob.glob(os.path.join(case.micro_dir, "cycle_*_contacts.csv")):
        m = re.search(r"cycle_(\d+)_contacts\.csv$", p)
        if m and int(m.group(1)) <= case.params["cycles"]:  # a view of a longer run's first cycles: theirs
            ns.append(int(m.group(1)))
    return sorted(ns)


def contacts(case, n):
    return micro_file(case, f"cycle_{n}_contacts.csv")


def particles(case, n):
    return micro_file(case, f"particles_cycle_{n}.csv")


def mu(case) -> float:
    return float(case.scene.get("contact", {}).get("mu", 0.25))


def wall_mu(case) -> float:
    return float(case.scene.get("walls", {}).get("mu", 0.0))


def window(case, cycles):
    """The cycles of the ratcheting window: N > fit_from · cycles (the last half, as the rate fits)."""
    start = case.params.get("fit_from", 0.5) * case.params["cycles"]
    return [n for n in cycles if n > start]


def prepared(case):
    def load():
        with open(case.prepare_case.prepared_path, "rb") as f:
            return tomllib.load(f)
    return case._load("prepared.toml", load)


def polygons(case, n):
    """The grains' outlines at snapshot n: the prepared vertices moved by each
    particle's total displacement and rotation (about its start position) from
    particles_cycle_n.csv. None when the prepared sample does not match."""
    parts = prepared(case).get("particle", [])
    p0, pn = particles(case, 0), particles(case, n)
    if len(parts) != len(p0.get("i", [])) or len(parts) != len(pn.get("i", [])):
        return None
    out = []
    for k, p in enumerate(parts):
        v = np.array(p["vertices"], float)
        c0 = np.array([p0["x"][k], p0["y"][k]])
        a = pn["rotation_total"][k]
        rot = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
        out.append((v - c0) @ rot.T + np.array([pn["x"][k], pn["y"][k]]))
    return out


def walls(case):
    return prepared(case).get("walls", {}).get("position")


def ks_distance(a, b) -> float:
    """Two-sample Kolmogorov–Smirnov statistic sup |F_a − F_b|."""
    a, b = np.sort(np.asarray(a, float)), np.sort(np.asarray(b, float))
    if not len(a) or not len(b):
        return math.nan
    x = np.concatenate([a, b])
    fa = np.searchsorted(a, x, side="right") / len(a)
    fb = np.searchsorted(b, x, side="right") / len(b)
    return float(np.abs(fa - fb).max())


def ks_critical(n, m, alpha=0.05) -> float:
    """The asymptotic two-sample KS critical distance at level alpha."""
    c = math.sqrt(-0.5 * math.log(alpha / 2))
    return c * math.sqrt((n + m) / (n * m))


def rattlers(case, n, min_contacts=3):
    """Particles with fewer than min_contacts contacts (walls included) at snapshot n: loose grains whose
    displacements are not carried by the skeleton (they dominate any raw displacement field)."""
    ct = contacts(case, n)
    count = np.bincount(ct["i"].astype(int), minlength=len(particles(case, n)["i"]))
    pp = ct["j"] >= 0
    count += np.bincount(ct["j"][pp].astype(int), minlength=len(count))
    return count < min_contacts
