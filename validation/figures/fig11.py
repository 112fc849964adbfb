"""Fig. 11: orientation distribution Ω^s(φ) of the sliding contacts per loading and unloading phase, with eq. 7."""
import math

import numpy as np

import _micro
from _common import FAIL, INCONCLUSIVE, NOT_MEASURED, PASS, Target, label, models_of, plt, save

TITLE = "Fig. 11 — orientation of the sliding contacts Ω^s(φ) and eq. 7"
PAPER = [
    "“During the first cycle, sliding contacts whose normal force is oriented nearly parallel to the load direction "
    "leave the sliding condition during the loading phase, and some of them slip during the unload phase. On the "
    "other hand, the sliding contacts whose normal force is oriented nearly perpendicular to the load direction slip "
    "during the loading phase, and leave the sliding condition during the unload phase. In the first approximation, "
    "the anisotropy can be given by Ω^s(φ) ≈ (N0 n_s/2π)(1 − cos 2φ) in the loading phase, (N0 n_s/2π)(1 − sin 2φ) "
    "in the unloading phase (7) […] This description uses a single fabric coefficient n_s, which is accurate for "
    "intermediate loading amplitudes. For small loads the approximation is questionable due to the scarce number of "
    "sliding contacts. For large loads, a significant number of contacts reach the sliding contacts in both the load "
    "and unload phase, so that higher order fabric coefficients are required.” (section 4.2)",
    "Fig. 11 caption: “Distribution of the orientation φ of the contacts reaching the sliding condition during the "
    "first two load–unload phases.”",
]

INTERMEDIATE = 0.0707  # the paper's "intermediate" amplitude (one of Fig. 12's); the nearest in log is used
DRAWN = (0.424, 0.0707)
SIMS = 400
AXES = {"vertical": math.pi / 2, "+x": 0.0}  # φ's zero: the load axis (the text's reading) or +x


def shape(phase, phi, axis):
    d = phi - axis
    return 1 - np.cos(2 * d) if phase == "loading" else 1 - np.sin(2 * d)


def halves(c, cycle):
    """Ω^s of the loading and unloading halves of one cycle: {phase: (phi centres, omega, counts)}."""
    so = _micro.micro_file(c, "sliding_orientation.csv")
    out = {}
    for ph in ("loading", "unloading"):
        sel = (so["phase"] == ph) & (so["cycle"] == cycle)
        if sel.any():
            out[ph] = (0.5 * (so["phi_lo"][sel] + so["phi_hi"][sel]), so["omega"][sel], so["count"][sel])
    return out


def fit(phase, phi, omega, axis):
    g = shape(phase, phi, axis)
    a = float((omega * g).sum() / (g * g).sum())
    tot = ((omega - omega.mean()) ** 2).sum()
    r2 = 1 - float(((omega - a * g) ** 2).sum() / tot) if tot > 0 else 0.0
    return a, r2


def _draws(rng, phase, phi, pairs, axis, isotropic):
    """SIMS histograms (SIMS × bins) of `pairs` sliding pairs drawn from eq. 7's shape (or uniformly), each pair
    counted at ψ and ψ + π like the files."""
    nb = len(phi)
    fine = (np.arange(3600) + 0.5) * math.pi / 3600  # ψ on [0, π), 0.05° cells
    prob = np.ones_like(fine) if isotropic else shape(phase, fine, axis)
    psi = rng.choice(fine, size=(SIMS, pairs), p=prob / prob.sum())
    width = 2 * math.pi / nb
    rows = np.repeat(np.arange(SIMS), pairs)
    h = np.zeros((SIMS, nb))
    for ang in (psi, psi + math.pi):
        k = np.minimum((ang.ravel() / width).astype(int), nb - 1)
        h += np.bincount(rows * nb + k, minlength=SIMS * nb).reshape(SIMS, nb)
    return h


def _r2s(phase, phi, h, axis):
    """R² of eq. 7's one-coefficient fit of each row of h (R² is scale free: counts stand for Ω)."""
    g = shape(phase, phi, axis)
    a = h @ g / (g @ g)
    res = ((h - a[:, None] * g[None, :]) ** 2).sum(axis=1)
    tot = ((h - h.mean(axis=1, keepdims=True)) ** 2).sum(axis=1)
    return np.where(tot > 0, 1 - res / np.where(tot > 0, tot, 1), 0.0)


def test_eq7(c, cycle, axis, seed=7):
    """Mean R² of eq. 7 over the two halves of `cycle`, and where it falls among R²s of synthetic histograms with
    the same numbers of sliding pairs drawn from eq. 7 itself and from an isotropic Ω^s (the counting noise)."""
    hs = halves(c, cycle)
    if len(hs) < 2 or any(h[2].sum() < 2 for h in hs.values()):
        return None
    rng = np.random.default_rng(seed)
    r2 = {ph: fit(ph, phi, om, axis)[1] for ph, (phi, om, cnt) in hs.items()}
    sims = {}
    for kind in ("eq7", "iso"):
        sims[kind] = np.mean([_r2s(ph, phi, _draws(rng, ph, phi, int(round(cnt.sum() / 2)), axis, kind == "iso"),
                                   axis) for ph, (phi, om, cnt) in hs.items()], axis=0)
    q7, q0 = np.quantile(sims["eq7"], 0.05), np.quantile(sims["iso"], 0.95)
    obs = float(np.mean(list(r2.values())))
    if q7 <= q0:
        st = INCONCLUSIVE
    else:
        st = PASS if obs >= q7 else FAIL
    pairs = {ph: int(round(h[2].sum() / 2)) for ph, h in hs.items()}
    return dict(status=st, r2=r2, obs=obs, q7=float(q7), q0=float(q0), pairs=pairs)


def fourier(c, amp):
    """Direction of the maximum (degrees from +x) and modulation of the free second-order fit, cycle 1 halves."""
    fab = _micro.micro_file(c, "fabric.csv")
    out = []
    for ph in ("loading", "unloading"):
        sel = (fab["phase"] == ph) & (fab["cycle"] == 1)
        if sel.any():
            c0, cc, ss = fab["fourier_c0"][sel][0], fab["fourier_cos2"][sel][0], fab["fourier_sin2"][sel][0]
            mod = math.hypot(cc, ss) / c0 if c0 > 0 else math.nan
            out.append(f"{ph} {math.degrees(0.5 * math.atan2(ss, cc)):.0f}°, {mod:.2f}")
    return f"Δσ = {amp:g}: " + ", ".join(out)


def plot(cases, out_dir):
    targets = []
    models = [m for m in models_of(cases) if _micro.micro_cases(cases, m)]
    if not models:
        return [Target("fig11.eq7", "Ω^s(φ) of the loading/unloading phases fitted by eq. 7's single coefficient",
                       NOT_MEASURED, "no finished load case with micro/ files (run with --micro)")]
    rows = []
    for m in models:
        for amp in DRAWN:
            cs = _micro.micro_cases(cases, m, amp)
            if cs:
                rows.append((m, cs[0]))
    fig = plt.figure(figsize=(14, 3.6 * len(rows)))
    for r, (m, c) in enumerate(rows):
        last = int(_micro.micro_file(c, "fabric.csv")["cycle"].max())
        fab = _micro.micro_file(c, "fabric.csv")
        for k, (cycle, ph) in enumerate([(1, "loading"), (1, "unloading"), (last, "loading"), (last, "unloading")]):
            a = fig.add_subplot(len(rows), 4, 4 * r + k + 1, projection="polar")
            h = halves(c, cycle).get(ph)
            if h is None:
                continue
            phi, om, cnt = h
            width = 2 * math.pi / len(phi)
            a.bar(phi, om, width=width, color="tab:blue" if ph == "loading" else "tab:orange", alpha=0.6,
                  edgecolor="k", linewidth=0.3)
            fine = np.linspace(0, 2 * math.pi, 361)
            coef, r2 = fit(ph, phi, om, AXES["vertical"])
            a.plot(fine, coef * shape(ph, fine, AXES["vertical"]), "k-", lw=1.2)
            sel = (fab["phase"] == ph) & (fab["cycle"] == cycle)
            ns = fab["slid_fraction"][sel][0] if sel.any() else math.nan
            a.set_title(f"{label(m)}, Δσ = {c.params['amplitude']:g} p0\ncycle {cycle} {ph}: "
                        f"{int(round(cnt.sum() / 2))} sliding pairs (n_s = {ns:.2f}); eq. 7 R² = {r2:.2f}", fontsize=7)
            a.tick_params(labelsize=6)
            a.set_rlabel_position(100)
    fig.suptitle("Fig. 11: Ω^s(φ) of the contacts that slid during each half-cycle (bars; φ from +x, the load is "
                 "vertical) and eq. 7's one-coefficient fit with φ measured from the load axis (line)", fontsize=10, y=0.998)
    fig.subplots_adjust(left=0.03, right=0.97, bottom=0.03, top=1 - 0.85 / (3.6 * len(rows)), hspace=0.5, wspace=0.35)
    # (fixed margins: tight_layout on 16 polar axes costs seconds)
    save(fig, out_dir, "fig11")

    for m in models:
        cs = _micro.micro_cases(cases, m)
        amps = sorted({c.params["amplitude"] for c in cs})
        head = min(amps, key=lambda a: abs(math.log(a / INTERMEDIATE)))
        results = {}
        for amp in amps:
            c = _micro.micro_cases(cases, m, amp)[0]
            results[amp] = {name: test_eq7(c, 1, axis) for name, axis in AXES.items() if name == "vertical" or amp == head}
        res = results[head]["vertical"]
        if res is None:
            targets.append(Target("fig11.eq7", "Ω^s(φ) of the loading/unloading phases fitted by eq. 7's single "
                                  "coefficient", NOT_MEASURED, f"too few sliding contacts in cycle 1 at Δσ = {head:g} p0",
                                  model=m))
            continue

        def line(amp, name):
            x = results[amp][name]
            if x is None:
                return f"Δσ = {amp:g}: too few sliding pairs"
            return (f"Δσ = {amp:g} ({x['pairs']['loading']}/{x['pairs']['unloading']} sliding pairs): R² loading "
                    f"{x['r2']['loading']:.2f}, unloading {x['r2']['unloading']:.2f}, mean {x['obs']:.2f} — {x['status']}"
                    f" (eq. 7's 5 % quantile {x['q7']:.2f}, isotropy's 95 % {x['q0']:.2f})")
        targets.append(Target(
            "fig11.eq7", "Ω^s(φ) of the loading/unloading phases fitted by eq. 7's single coefficient", res["status"],
            f"cycle 1, φ from the load axis: {line(head, 'vertical')}. Other amplitudes: "
            + "; ".join(line(a, "vertical") for a in amps if a != head)
            + f". φ from +x instead, Δσ = {head:g}: {line(head, '+x')}. Free fit c0 + c cos 2φ + s sin 2φ of cycle 1 "
            "(angles from +x; eq. 7 read from the load axis has its maximum at 0° loading, 45° unloading, "
            "modulation √(c² + s²)/c0 = 1): "
            + "; ".join(fourier(_micro.micro_cases(cases, m, a)[0], a) for a in amps),
            f"at the intermediate amplitude Δσ = {head:g} p0: the mean R² of the two halves is at least the 5 % "
            "quantile of the R²s eq. 7 itself gives with the same numbers of sliding pairs; INCONCLUSIVE when that "
            "quantile is not above the 95 % quantile of an isotropic Ω^s (too few sliding contacts to tell the two)",
            f"counting noise from {SIMS} synthetic histograms per hypothesis (fixed seed). The paper calls eq. 7 "
            "accurate at intermediate amplitudes only, so the other amplitudes are reported, not judged",
            model=m, value=res["obs"]))
    return targets
