"""Section 3: the ratcheting rate against the time step (law A, gear5)."""
import math

import numpy as np

from _common import (FAIL, INCONCLUSIVE, NOT_MEASURED, PASS, Target, common_cycles, done, fmt, plt, rate_fit, save,
                     window_text)

ORDER = 60
TITLE = "Time step — the rate against Δt (section 3)"
PAPER = [
    "“The time step is chosen by performing a set of simulations with 2000 loading cycles with different time step "
    "values. Then we found an error in the permanent deformation per cycle lower than 3% when the time step lower "
    "than Δt = 0.15√(m/k_n), where m is the minimal mass of the particles and k_n is the contact stiffness. Then we "
    "choose Δt = 0.1√(m/k_n).”",
]
TOLERANCE = 0.03


def _steps_per_cycle(case):
    """Steps of the case's first cycle (its timing.csv), or None."""
    steps = case.timing().get("steps", [])
    return float(steps[0]) if len(steps) else None


def _scene_step_case(cases, like):
    """The load case at the scene's own Δt (no dt_factor) with the time-step cases' amplitude, period, seed and
    preparation, with Δt / √(m_min/k_n) from its steps per cycle against `like`'s (the same period): the Δt the
    other figures use, shown beside the time-step cases (not in the criterion: Table 1's 2.5 µs is ≈ 0.152)."""
    steps = _steps_per_cycle(like)
    for c in done(cases, kind="ratchet", model=like.model):
        p = c.params
        if ("dt_factor" in p or p.get("preparation_mu") is not None or c.seed != like.seed
                or p["amplitude"] != like.params["amplitude"] or p["t0_ts"] != like.params["t0_ts"]):
            continue
        own = _steps_per_cycle(c)
        if steps and own:
            return c, like.params["dt_factor"] * steps / own
    return None, None


def plot(cases, out_dir):
    cs = sorted(done(cases, tag="timestep", kind="ratchet"), key=lambda c: c.params["dt_factor"])
    if len(cs) < 2:
        why = ("the profile has no time-step cases (the full profile has them; at the quick size the round-off "
               "spread of the rate, 52 % on 6 cycles of 100 grains per README, hides a 3 % effect)"
               if not any("timestep" in c.tags for c in cases) else "fewer than 2 finished time-step cases")
        return [Target("timestep.rate", "rate changes < 3 % for Δt < 0.15 √(m_min/k_n)", NOT_MEASURED, why,
                       model="lawA-cs")]
    f = np.array([c.params["dt_factor"] for c in cs])
    shared = common_cycles(cs)
    fits = [rate_fit(c, cycles=shared) for c in cs]
    r = np.array([x.slope for x in fits])
    se = np.array([x.slope_error for x in fits])
    fig, ax = plt.subplots(figsize=(6, 4.2))
    ax.errorbar(f, r, yerr=np.where(np.isfinite(se), se, 0), fmt="o-", capsize=3, label="time-step cases")
    scene_case, scene_factor = _scene_step_case(cases, cs[0])
    scene_text = ""
    if scene_case is not None:
        x = rate_fit(scene_case, cycles=shared)
        ax.errorbar([scene_factor], [x.slope], yerr=[x.slope_error if np.isfinite(x.slope_error) else 0], fmt="s",
                    color="C1", capsize=3, label=f"the scene's Δt ({scene_factor:.3f})")
        ax.legend(fontsize=8)
        scene_text = (f"; the scene's own Δt = {scene_factor:.3f} √(m_min/k_n) ({scene_case.name}, not in the "
                      f"criterion): {fmt(x.slope)}")
    ax.set_xlabel("Δt / √(m_min/k_n)")
    ax.set_ylabel("Δγ/ΔN")
    ax.axvline(0.15, color="k", ls=":", lw=0.8)
    ax.set_title(f"law A, Δσ = {cs[0].params['amplitude']:g} p0, t0/t_s = {cs[0].params['t0_ts']:g}, "
                 f"fit over {window_text(cs, shared)}", fontsize=9)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    save(fig, out_dir, "timestep")
    ref, sref = r[0], se[0]
    worst, noise = 0.0, 0.0
    for k in range(1, len(cs)):
        if f[k] <= 0.15 + 1e-12:
            worst = max(worst, abs(r[k] / ref - 1))
            noise = max(noise, math.hypot(se[k], sref) / abs(ref))
    st = PASS if worst <= TOLERANCE else (INCONCLUSIVE if worst <= 2 * noise else FAIL)
    return [Target("timestep.rate", "rate changes < 3 % for Δt < 0.15 √(m_min/k_n)", st,
                   ", ".join(f"{a:g}: {fmt(b)}" for a, b in zip(f, r)) +
                   f"; largest change from Δt = {f[0]:g}: {100 * worst:.1f} % (2 σ: {200 * noise:.1f} %); "
                   f"{window_text(cs, shared)}{scene_text}",
                   "|r(Δt)/r(Δt_min) − 1| ≤ 3 % for every Δt ≤ 0.15 √(m_min/k_n)",
                   "the paper's own 3 %; INCONCLUSIVE when the rates' noise is larger", model="lawA-cs",
                   value=worst)]
