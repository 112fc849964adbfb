#!/usr/bin/python3
"""The paper's two accuracy checks (section 2), on one prepared sample:

1. ratcheting rate against the time step for gear5 (the paper: < 3 % change
   for dt < 0.15 sqrt(m_min/k_n), found with 2000 cycles per dt);
2. round-off sensitivity: an ensemble of runs whose initial positions differ
   by 1e-15 l ([loading] perturbation), the spread of the rate (the paper's
   two-compiler test: 1.7 %).

    validation/accuracy_checks.py [--scene SCENE] [--sample PREPARED] [--out DIR]
        [--sprat BIN] [--factors 0.05,0.1,0.15,0.2] [--base-factor 0.1]
        [--ensemble 5] [--cycles N] [--jobs J]

The rate is the least-squares slope of gamma_N over the second half of the
cycles (as `sprat compare`), given with its standard error (from the
scatter about the line); beside it the mean rate since the first cycle,
(gamma_N(N) - gamma_N(1)) / (N - 1), less noisy on short runs but weighted
towards the transient. Every case is an ordinary `sprat ratchet` run in
DIR/<case>; a case whose folder has checkpoints is resumed (and extended
when --cycles grew), so an interrupted or too short set of runs continues
where it stopped. Writes DIR/accuracy.csv and DIR/accuracy.png.
Default scene: validation/scenes/quickstart.toml (100 grains, law A);
the paper's sample: --scene validation/scenes/table1.toml.
"""
import argparse
import concurrent.futures
import csv
import glob
import os
import subprocess
import sys


def rate(cycles_csv):
    """Slope of gamma_N over the second half of the cycles, its standard error, the cycles fitted, and the mean
    rate since the first cycle, (gamma_N(last) - gamma_N(1)) / (last - 1)."""
    rows = list(csv.DictReader(open(cycles_csv)))
    n = [float(r["N"]) for r in rows]
    g = [float(r["gamma_N"]) for r in rows]
    h = len(n) // 2
    x, y = n[h:], g[h:]
    if len(x) < 3:
        sys.exit(f"{cycles_csv}: {len(rows)} cycles, too few for a rate (need at least 6)")
    mx, my = sum(x) / len(x), sum(y) / len(y)
    sxx = sum((a - mx) ** 2 for a in x)
    slope = sum((a - mx) * (b - my) for a, b in zip(x, y)) / sxx
    resid = sum((b - my - slope * (a - mx)) ** 2 for a, b in zip(x, y))
    return slope, (resid / (len(x) - 2) / sxx) ** 0.5, len(x), (g[-1] - g[0]) / (n[-1] - n[0])


def with_keys(scene_text, integrator, loading):
    """The scene with [integrator] / [loading] keys added (the scene must not set them already)."""
    out = []
    for line in scene_text.splitlines():
        out.append(line)
        if line.strip() == "[integrator]":
            out += [f"{k} = {v}" for k, v in integrator.items()]
            integrator = {}
        if line.strip() == "[loading]":
            out += [f"{k} = {v}" for k, v in loading.items()]
            loading = {}
    if integrator:
        out += ["[integrator]"] + [f"{k} = {v}" for k, v in integrator.items()]
    if loading:
        out += ["[loading]"] + [f"{k} = {v}" for k, v in loading.items()]
    return "\n".join(out) + "\n"


def plot(path, factors, rates, base, ens):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.5, 4))
    ax.errorbar(factors, [rates[f][0] for f in factors], yerr=[rates[f][1] for f in factors], fmt="o-",
                capsize=3, label="gear5, one run per Δt (± standard error of the slope)")
    ax.plot(factors, [rates[f][3] for f in factors], "s--", mfc="none", color="C0", alpha=0.6,
            label="mean rate since cycle 1")
    if ens:
        rs = [r[0] for r in ens]
        ax.plot([base] * len(rs), rs, "x", color="C3", label=f"{len(rs)} runs perturbed by 1e-15 ℓ")
        ax.plot([base] * len(rs), [r[3] for r in ens], "+", color="C3", alpha=0.6,
                label="the same, mean rate since cycle 1")
    ax.axvline(0.15, color="grey", lw=0.8, ls=":")
    ax.set_xlabel("Δt / √(m_min / k_n)")
    ax.set_ylabel("ratcheting rate dγ/dN")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=150)


def main():
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scene", default=os.path.join(root, "validation/scenes/quickstart.toml"))
    ap.add_argument("--sample", default=None, help="a prepared sample (default: prepared here at dt_factor 0.04)")
    ap.add_argument("--out", default=os.path.join(root, "out/accuracy_checks"))
    ap.add_argument("--sprat", default=os.path.join(root, "build/release/sprat"))
    ap.add_argument("--factors", default="0.05,0.1,0.15,0.2")
    ap.add_argument("--base-factor", type=float, default=0.1, help="dt factor of the ensemble (the paper's choice)")
    ap.add_argument("--ensemble", type=int, default=5)
    ap.add_argument("--cycles", type=int, default=None)
    ap.add_argument("--jobs", type=int, default=1, help="cases run at once (each on one thread when > 1)")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    text = open(a.scene).read()
    # The scene's own dt would fight dt_factor: drop it.
    text = "\n".join(l for l in text.splitlines() if not l.strip().startswith("dt ="))
    env = dict(os.environ, OMP_NUM_THREADS="1") if a.jobs > 1 else None

    def sprat(*args):
        r = subprocess.run([a.sprat, *args], capture_output=True, text=True, env=env)
        if r.returncode != 0:
            sys.exit(f"sprat {' '.join(args)} failed ({r.returncode}):\n{r.stderr}")
        return r.stdout

    prepared = a.sample or os.path.join(a.out, "prepared.toml")
    if not os.path.exists(prepared):
        base = os.path.join(a.out, "base.toml")
        open(base, "w").write(with_keys(text, {"dt_factor": 0.04}, {}))
        sprat("prepare", base, "-o", prepared)
    cycles = ["--cycles", str(a.cycles)] if a.cycles else []

    def run(name, integrator, loading):
        d = os.path.join(a.out, name)
        if glob.glob(os.path.join(d, "checkpoints", "*.ckpt")):
            sprat("ratchet", "--resume", d, "--quiet", *cycles)
        else:
            scene = os.path.join(a.out, name + ".toml")
            open(scene, "w").write(with_keys(text, integrator, loading))
            sprat("ratchet", scene, "--sample", prepared, "--out", d, "--force", "--quiet", *cycles)
        return rate(os.path.join(d, "cycles.csv"))

    factors = sorted(float(f) for f in a.factors.split(","))
    cases = {("dt", f): (f"dt_{f}", {"dt_factor": f}, {}) for f in factors}
    for k in range(1, a.ensemble + 1):
        cases[("seed", k)] = (f"seed_{k}", {"dt_factor": a.base_factor},
                              {"perturbation": 1e-15, "perturbation_seed": k})
    # Longest runs (smallest dt) first, so the pool ends evenly.
    order = sorted(cases, key=lambda c: c[1] if c[0] == "dt" else a.base_factor)
    print(f"{len(order)} cases in {a.out}, {a.jobs} at a time (each resumable: rerun the same command)", flush=True)
    results = {}
    with concurrent.futures.ThreadPoolExecutor(max_workers=a.jobs) as pool:
        futures = {pool.submit(run, *cases[c]): c for c in order}
        for f in concurrent.futures.as_completed(futures):
            c = futures[f]
            results[c] = f.result()
            print(f"  {cases[c][0]} done ({len(results)} of {len(order)}): rate {results[c][0]:.4e}", flush=True)

    rates = {f: results[("dt", f)] for f in factors}
    ens = [results[("seed", k)] for k in range(1, a.ensemble + 1)]
    with open(os.path.join(a.out, "accuracy.csv"), "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["case", "dt_factor", "perturbation_seed", "rate", "rate_stderr", "cycles_fitted",
                    "mean_rate_since_cycle_1"])
        for f in factors:
            w.writerow([f"dt_{f}", f, "", *rates[f]])
        for k, r in enumerate(ens, 1):
            w.writerow([f"seed_{k}", a.base_factor, k, *r])
    plot(os.path.join(a.out, "accuracy.png"), factors, rates, a.base_factor, ens)

    ref_f = a.base_factor if a.base_factor in rates else factors[0]
    ref, ref_mean = rates[ref_f][0], rates[ref_f][3]
    print(f"1. rate against dt (gear5), dt in units of sqrt(m_min/k_n); change from dt = {ref_f}")
    for f in factors:
        r, se, n, m = rates[f]
        print(f"   {f:6.3f}  rate {r:.6e} ± {se:.2e} ({n} cycles fitted), change {100 * (r / ref - 1):+.2f} %;"
              f"  mean rate since cycle 1 {m:.6e}, change {100 * (m / ref_mean - 1):+.2f} %")

    def spread(values):
        mean = sum(values) / len(values)
        sd = (sum((v - mean) ** 2 for v in values) / (len(values) - 1)) ** 0.5 if len(values) > 1 else 0.0
        return (f"mean {mean:.6e}, sd {sd:.3e} ({100 * sd / abs(mean):.2f} %), "
                f"range {100 * (max(values) - min(values)) / abs(mean):.2f} %")

    if ens:
        print(f"2. round-off: {len(ens)} runs, positions perturbed by 1e-15 l (dt_factor {a.base_factor})")
        for k, (r, se, _, m) in enumerate(ens, 1):
            print(f"   seed {k}: rate {r:.6e} ± {se:.2e}; mean rate since cycle 1 {m:.6e}")
        print(f"   rate: {spread([r[0] for r in ens])}; a run's standard error "
              f"{100 * sum(r[1] for r in ens) / len(ens) / abs(sum(r[0] for r in ens) / len(ens)):.2f} % of the mean")
        print(f"   mean rate since cycle 1: {spread([r[3] for r in ens])}")
    print(f"wrote {os.path.join(a.out, 'accuracy.csv')} and accuracy.png")


if __name__ == "__main__":
    main()
