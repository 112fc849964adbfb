#!/usr/bin/python3
"""The paper's two accuracy checks (section 2), on a prepared sample:

1. ratcheting rate against the time step for gear5 (the paper: < 3 % change
   for dt < 0.15 sqrt(m_min/k_n));
2. round-off sensitivity: an ensemble of runs whose initial positions differ
   by 1e-15 l ([loading] perturbation), the spread of the rate (the paper's
   two-compiler test: 1.7 %).

    validation/accuracy_checks.py [--scene SCENE] [--out DIR] [--sprat BIN]
        [--factors 0.04,0.08,0.12,0.15,0.2] [--ensemble 5] [--cycles N]

The rate is the least-squares slope of gamma_N over the second half of the
cycles (as `sprat compare`). Default scene: validation/scenes/quickstart.toml
(100 grains, law A; the 400-grain sample is the same command with
--scene validation/scenes/table1.toml, hours instead of minutes).
"""
import argparse
import csv
import os
import subprocess
import sys


def rate(cycles_csv):
    rows = list(csv.DictReader(open(cycles_csv)))
    n = [float(r["N"]) for r in rows]
    g = [float(r["gamma_N"]) for r in rows]
    h = len(n) // 2
    x, y = n[h:], g[h:]
    mx, my = sum(x) / len(x), sum(y) / len(y)
    return sum((a - mx) * (b - my) for a, b in zip(x, y)) / sum((a - mx) ** 2 for a in x)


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


def main():
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scene", default=os.path.join(root, "validation/scenes/quickstart.toml"))
    ap.add_argument("--out", default=os.path.join(root, "out/accuracy_checks"))
    ap.add_argument("--sprat", default=os.path.join(root, "build/release/sprat"))
    ap.add_argument("--factors", default="0.04,0.08,0.12,0.15,0.2")
    ap.add_argument("--ensemble", type=int, default=5)
    ap.add_argument("--cycles", type=int, default=None)
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    text = open(a.scene).read()
    # The scene's own dt would fight dt_factor: drop it.
    text = "\n".join(l for l in text.splitlines() if not l.strip().startswith("dt ="))

    def sprat(*args):
        r = subprocess.run([a.sprat, *args], capture_output=True, text=True)
        if r.returncode != 0:
            sys.exit(f"sprat {' '.join(args)} failed ({r.returncode}):\n{r.stderr}")
        return r.stdout

    prepared = os.path.join(a.out, "prepared.toml")
    if not os.path.exists(prepared):
        base = os.path.join(a.out, "base.toml")
        open(base, "w").write(with_keys(text, {"dt_factor": 0.04}, {}))
        sprat("prepare", base, "-o", prepared)
    cycles = ["--cycles", str(a.cycles)] if a.cycles else []

    def run(name, integrator, loading):
        scene = os.path.join(a.out, name + ".toml")
        open(scene, "w").write(with_keys(text, integrator, loading))
        d = os.path.join(a.out, name)
        sprat("ratchet", scene, "--sample", prepared, "--out", d, "--force", "--quiet", *cycles)
        return rate(os.path.join(d, "cycles.csv"))

    print("1. rate against dt (gear5), dt in units of sqrt(m_min/k_n)")
    factors = [float(f) for f in a.factors.split(",")]
    rates = {f: run(f"dt_{f}", {"dt_factor": f}, {}) for f in factors}
    ref = rates[min(factors)]
    for f in factors:
        print(f"   {f:6.3f}  rate {rates[f]:.6e}  change from dt = {min(factors)}: {100 * (rates[f] / ref - 1):+.2f} %")
    print(f"2. round-off: {a.ensemble} runs, positions perturbed by 1e-15 l (dt_factor {min(factors)})")
    ens = [run(f"seed_{k}", {"dt_factor": min(factors)}, {"perturbation": 1e-15, "perturbation_seed": k})
           for k in range(1, a.ensemble + 1)]
    mean = sum(ens) / len(ens)
    sd = (sum((r - mean) ** 2 for r in ens) / (len(ens) - 1)) ** 0.5 if len(ens) > 1 else 0.0
    for k, r in enumerate(ens, 1):
        print(f"   seed {k}: rate {r:.6e}")
    print(f"   unperturbed {ref:.6e}; ensemble mean {mean:.6e}, sd {sd:.3e} ({100 * sd / abs(mean):.2f} %), "
          f"range {100 * (max(ens) - min(ens)) / abs(mean):.2f} %")


if __name__ == "__main__":
    main()
