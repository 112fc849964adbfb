"""Shared pieces of the figure modules of `validation/run`.

A figure module is one file `validation/figures/<name>.py` (names starting
with `_` are not figure modules) with

    TITLE = "Fig. 5 — ..."              # the report's section heading
    PAPER = ["quoted statement", ...]   # what the paper says (quoted in REPORT.md)
    def plot(cases, out_dir) -> list[Target]

`cases` is every case of the profile (`Case` objects of validation/run; the
ones not run yet have `done == False`); `plot` draws its PNG + SVG files into
`out_dir` with `save()` and returns the targets it checked. The runner puts
the files a module wrote beside its quotes and its targets in REPORT.md.
"""
from __future__ import annotations

import csv
import math
import os
from dataclasses import dataclass, field

import numpy as np

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402,F401  (re-exported for the modules)

PASS, FAIL, INCONCLUSIVE, NOT_MEASURED, INFO = "PASS", "FAIL", "INCONCLUSIVE", "NOT MEASURED", "INFO"

# Models: short name used in case names -> (law/tangential, label, colour).
MODELS = {
    "lawA-cs": ("overlap_area/cundall_strack", "law A + Cundall–Strack", "tab:blue"),
    "lawB-cs": ("spheropolygon/cundall_strack", "law B + Cundall–Strack", "tab:red"),
    "lawB-anch": ("spheropolygon/anchored", "law B + anchored", "tab:green"),
}


def label(model: str) -> str:
    return MODELS[model][1] if model in MODELS else model


def colour(model: str) -> str:
    return MODELS[model][2] if model in MODELS else "k"


@dataclass
class Target:
    """One checked statement. status: PASS, FAIL, INCONCLUSIVE (the noise of
    the measurement is larger than the tolerance, so it can be told neither
    way), NOT MEASURED (the data are missing), INFO (measured and reported,
    no criterion)."""
    key: str                 # stable id, e.g. "fig06.no_threshold" (the law comparison pairs targets by key)
    name: str                # what is checked, in words
    status: str
    measured: str            # the measured value(s)
    criterion: str = ""      # the PASS condition
    tolerance: str = ""      # the tolerance and why it is that
    model: str = ""          # model short name ("" = not model-specific)
    value: float | None = None  # the headline number, when there is one
    section: str = ""        # filled in by the runner (the module's TITLE)


SAVED: list[str] = []  # file names written by save() (the runner lists them under the module's section)


def save(fig, out_dir: str, name: str) -> list[str]:
    """Writes NAME.png and NAME.svg into out_dir; returns the paths."""
    os.makedirs(out_dir, exist_ok=True)
    png = os.path.join(out_dir, name + ".png")
    svg = os.path.join(out_dir, name + ".svg")
    fig.savefig(png, dpi=130)
    fig.savefig(svg)
    plt.close(fig)
    SAVED.extend([name + ".png", name + ".svg"])
    return [png, svg]


def read_csv(path: str) -> dict[str, np.ndarray]:
    """Columns of a numeric CSV file as float arrays (empty arrays when the file has no rows). A last
    line without its newline is left out: an interrupted run's file may end in a row cut short (sprat
    cuts it back to the checkpoint on resuming)."""
    with open(path) as f:
        text = f.read()
    if not text.endswith("\n"):
        text = text[:text.rfind("\n") + 1]
    rows = list(csv.reader(text.splitlines()))
    if not rows:
        return {}
    head, body = rows[0], rows[1:]
    out = {}
    for k, name in enumerate(head):
        try:
            out[name] = np.array([float(r[k]) for r in body], dtype=float)
        except ValueError:
            out[name] = np.array([r[k] for r in body])
    return out


@dataclass
class Fit:
    slope: float = math.nan
    intercept: float = math.nan
    slope_error: float = math.nan   # standard error of the slope
    r2: float = math.nan
    n: int = 0
    window: tuple = ()


def fit_line(x, y) -> Fit:
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    n = len(x)
    if n < 2:
        return Fit(n=n)
    mx, my = x.mean(), y.mean()
    sxx = ((x - mx) ** 2).sum()
    if sxx == 0:
        return Fit(n=n)
    slope = ((x - mx) * (y - my)).sum() / sxx
    intercept = my - slope * mx
    res = y - (intercept + slope * x)
    syy = ((y - my) ** 2).sum()
    r2 = 1 - (res ** 2).sum() / syy if syy > 0 else 1.0
    se = math.sqrt((res ** 2).sum() / (n - 2) / sxx) if n > 2 else math.nan
    return Fit(slope, intercept, se, r2, n, (x[0], x[-1]))


def cycles_run(case) -> int:
    """The number of complete cycles in the case's cycles.csv (0 when it has none)."""
    c = case.cycles()
    return int(c["N"][-1]) if c and len(c.get("N", [])) else 0


def common_cycles(cases) -> int:
    """The cycles every one of the cases has: rates compared across cases are fitted over the same cycles
    (a 100-cycle case's last half beside a 20-cycle case's would set a later window beside a transient)."""
    n = [cycles_run(c) for c in cases]
    n = [x for x in n if x > 0]
    return min(n) if n else 0


def rate_fit(case, column: str = "gamma_N", cycles: int = 0) -> Fit:
    """The least-squares slope of a cycles.csv column over the fit window: the cycles fit_from · M < N ≤ M
    (fit_from = 0.5: the last half, as `sprat compare`), M = `cycles` when given (a window shared with other
    cases, see common_cycles), else the case's own number of cycles."""
    c = case.cycles()
    if not c or len(c.get("N", [])) < 2:
        return Fit()
    n = c["N"]
    last = cycles if cycles > 0 else n[-1]
    sel = (n > case.params.get("fit_from", 0.5) * last) & (n <= last)
    if sel.sum() < 3:
        sel = n <= last
    return fit_line(n[sel], c[column][sel])


def window_text(cases, cycles: int) -> str:
    """'cycles a–b': the fit window rate_fit uses for these cases with `cycles` shared cycles."""
    if not cycles or not cases:
        return "no window"
    return f"cycles {math.floor(cases[0].params.get('fit_from', 0.5) * cycles) + 1}–{cycles}"


def seed_mean(values):
    """Mean and its standard error over seeds (the standard error is nan for one value)."""
    v = np.asarray([x for x in values if np.isfinite(x)], float)
    if len(v) == 0:
        return math.nan, math.nan
    if len(v) == 1:
        return float(v[0]), math.nan
    return float(v.mean()), float(v.std(ddof=1) / math.sqrt(len(v)))


def fmt(x, digits=3) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "n/a"
    return f"{x:.{digits}g}"


def done(cases, tag=None, kind=None, model=None, unfinished=False):
    """The finished cases (with a tag, kind, model). A load case stopped, or still running, before it
    ever finished counts only with `unfinished=True` (its first cycles; see Case.as_run): one just begun
    would otherwise pull the windows the figures share down to its few cycles."""
    return [c for c in cases if c.done and (unfinished or not getattr(c, "unfinished", False))
            and (tag is None or tag in c.tags) and (kind is None or c.kind == kind)
            and (model is None or c.model == model)]


def models_of(cases) -> list[str]:
    seen = []
    for c in cases:
        if c.model and c.model not in seen:
            seen.append(c.model)
    return seen


@dataclass
class Phases:
    """A time series split into cycles: rows k of cycle n have phase in [0, 1)."""
    cycle: np.ndarray = field(default_factory=lambda: np.zeros(0))
    phase: np.ndarray = field(default_factory=lambda: np.zeros(0))


def phases(case) -> Phases:
    ts = case.timeseries()
    period = 2 * case.params["t0"]
    # t counts from the start of the first cycle; a row at the very end of a
    # cycle belongs to it (phase 1), not to the next one.
    x = ts["t"] / period
    cyc = np.ceil(x - 1e-9).astype(int)
    cyc[cyc < 1] = 1
    ph = x - (cyc - 1)
    return Phases(cyc, ph)
