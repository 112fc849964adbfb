"""The cases of `validation/run`'s profiles.

A profile is a list of case specifications (dicts); `validation/run` turns
each into a folder `DIR/cases/<name>/` with its scene file. Kinds:

- `pack`: `sprat pack --stats` of one seed (Voronoi statistics);
- `prepare`: `sprat prepare` of one model and seed (deposition, isotropic
  compression); its prepared sample is shared by every load case of that
  model and seed;
  with `preparation_mu`, a variant prepared at that friction coefficient
  (the coordination's sensitivity to the preparation, which the paper does
  not describe), used only by the load case below;
- `ratchet`: `sprat ratchet --sample` of one model, seed, amplitude Δσ/p0
  (0: the no-load baseline, the drift of γ_N the preparation leaves),
  period t0 (given as t0/t_s, t_s = √(m/k_n) with m = ρℓ², the mean grain
  mass) and number of cycles; with `preparation_mu`, Fig. 5's case and the
  no-load case started from that preparation variant (tags
  `fig05_preparation`, `fig05_preparation_baseline`; no other figure uses
  them).

Tags say which figure uses a case (`fig05`, `fig06`, `fig06_baseline`,
`fig07`, `timestep`, `coordination`: only the coordination while cycling); a
case used by several figures is run once. A case
with `dt_factor` runs at Δt = dt_factor · √(m_min/k_n) (the time-step check).
A load case with `micro` writes the micromechanics files (`[output] micro =
true`, Figs. 9–11, 13–15) whether or not the runner is given `--micro`.
"""

# Time step per law: Table 1's 2.5 µs for law A; law B's vertex–edge springs
# are stiffer (README: gear5 unstable at 2.5 µs, stable at 1 µs).
DT = {"lawA-cs": 2.5e-6, "lawB-cs": 1e-6, "lawB-anch": 1e-6}
# Law-B grains: the Voronoi cells eroded and swept by 0.05 ℓ (as `sprat compare`).
LAW_B_RADIUS = 0.05
PAPER_T0_TS = 4000  # Table 1: t0 = 0.1 s, t_s = √(0.1 kg / 1.6e8 N/m) = 25 µs


def _cases(base, cells, pack_seeds, models, seeds, fig05, fig06_amplitudes, fig06_t0, fig07_t0s, fig07_amplitude,
           fig07_seeds, cycles, rows_per_cycle, fit_from, fig05_models=None, baseline=True, dt_factors=(),
           micro=False, preparation_mus=(), fig05_only_amplitudes=()):
    out = [{"kind": "pack", "seed": s, "cells": 20} for s in pack_seeds]
    used = set()

    def ratchet(model, seed, amplitude, t0_ts, tags):
        key = (model, seed, amplitude, t0_ts)
        for c in out:
            if c.get("key") == key:
                c["tags"] |= set(tags)
                return
        used.add((model, seed))
        out.append({"kind": "ratchet", "key": key, "model": model, "seed": seed, "cells": cells,
                    "amplitude": amplitude, "t0_ts": t0_ts, "cycles": cycles, "dt": DT[model],
                    "rows_per_cycle": rows_per_cycle, "fit_from": fit_from, "tags": set(tags), "micro": micro})

    for m in fig05_models or models:
        for s in seeds:
            ratchet(m, s, fig05, fig06_t0, ["fig05", "fig06"] if m in models else ["fig05"])
    # The models of Fig. 5 only, also at these amplitudes (first seed): the coordination while cycling is
    # stated for Δσ < 0.5 Δσ_max, which Fig. 5's 0.424 p0 may exceed.
    for m in sorted(set(fig05_models or models) - set(models)):
        for a in fig05_only_amplitudes:
            ratchet(m, seeds[0], a, fig06_t0, ["coordination"])
    for m in models:
        for s in seeds:
            for a in fig06_amplitudes:
                ratchet(m, s, a, fig06_t0, ["fig06"])
            if baseline:  # no load: the drift of γ_N left from the preparation, the floor of Fig. 6's rates
                ratchet(m, s, 0.0, fig06_t0, ["fig06_baseline"])
        for s in fig07_seeds:
            for t in fig07_t0s:
                ratchet(m, s, fig07_amplitude, t, ["fig07"])
    # Time-step check (section 3: < 3 % change of the rate for Δt < 0.15 √(m_min/k_n)): law A, seed 1,
    # Δσ = fig05, Δt = factor · √(m_min/k_n) on the sample prepared at the law's default Δt.
    for f in dt_factors:
        used.add(("lawA-cs", seeds[0]))
        out.append({"kind": "ratchet", "model": "lawA-cs", "seed": seeds[0], "cells": cells, "amplitude": fig05,
                    "t0_ts": fig06_t0, "cycles": cycles, "dt": DT["lawA-cs"], "dt_factor": f,
                    "rows_per_cycle": rows_per_cycle, "fit_from": fit_from, "tags": {"timestep"}})
    # Fig. 5's load case on the sample prepared at each preparation_mu (first seed; the cycles at the law's μ):
    # how much the rate owes to the coordination the preparation leaves (the paper's 4.4 needs μ = 0 here).
    # With its no-load baseline: the drift that preparation leaves.
    for mu in preparation_mus:
        for m in models:
            for amplitude, tag in [(fig05, "fig05_preparation")] + ([(0.0, "fig05_preparation_baseline")]
                                                                    if baseline else []):
                out.append({"kind": "ratchet", "model": m, "seed": seeds[0], "cells": cells, "amplitude": amplitude,
                            "t0_ts": fig06_t0, "cycles": cycles, "dt": DT[m], "preparation_mu": mu,
                            "rows_per_cycle": rows_per_cycle, "fit_from": fit_from, "tags": {tag}})
    prepares = [{"kind": "prepare", "model": m, "seed": s, "cells": cells, "dt": DT[m]} for m, s in sorted(used)]
    prepares += [dict(c, preparation_mu=mu, tags={"coordination"}) for mu in preparation_mus
                 for c in prepares if c["seed"] == seeds[0] and c["model"] in models]
    for c in out:
        c.pop("key", None)
        c["base"] = base
    for c in prepares:
        c["base"] = base
    return out[:len(pack_seeds)] + prepares + out[len(pack_seeds):]


def quick():
    """Minutes: 10 × 10 grains, t0/t_s = 400 (t0 = 10 ms), 10 cycles, one
    seed, both laws with the Cundall–Strack spring, micromechanics files on."""
    return _cases(base="validation_quick.toml", cells=10, pack_seeds=[1, 2, 3, 4, 5],
                  models=["lawA-cs", "lawB-cs"], seeds=[1],
                  fig05=0.424, fig06_amplitudes=[0.01, 0.0707, 0.424], fig06_t0=400,
                  fig07_t0s=[100, 200, 400], fig07_amplitude=0.424, fig07_seeds=[1],
                  cycles=10, rows_per_cycle=80, fit_from=0.5,
                  micro=True,  # Figs. 9–15 in CI: +2 % CPU for the cases, ≈ 11 CPU s for the figures
                  preparation_mus=[0.0])


def full():
    """The paper's sizes: 20 × 20 grains (Table 1, validation/scenes/table1.toml),
    t0 = 0.1 s (t0/t_s = 4000), Δσ/p0 from 1e-3 to 0.424, 5 seeds, both laws
    (and law B with the anchored spring at Δσ = 0.424 p0, and at 0.2 p0 for the coordination while
    cycling), 100 cycles."""
    return _cases(base="table1.toml", cells=20, pack_seeds=list(range(1, 11)),
                  models=["lawA-cs", "lawB-cs"], seeds=[1, 2, 3, 4, 5],
                  fig05=0.424, fig06_amplitudes=[0.001, 0.003, 0.01, 0.03, 0.1, 0.2, 0.424],
                  fig06_t0=PAPER_T0_TS, fig07_t0s=[250, 500, 1000, 2000, 4000], fig07_amplitude=0.424,
                  fig07_seeds=[1], cycles=100, rows_per_cycle=100, fit_from=0.5,
                  fig05_models=["lawA-cs", "lawB-cs", "lawB-anch"], dt_factors=[0.05, 0.1, 0.15],
                  preparation_mus=[0.0], fig05_only_amplitudes=[0.2])


PROFILES = {"quick": quick, "full": full}
