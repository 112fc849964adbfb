#!/usr/bin/python3
"""Checkpoints and restart, end to end, with the real `sprat` binary.

For each contact law (A: overlap area, B: spheropolygon) and scheme (gear5,
verlet, cvode_adams): a run killed with SIGKILL at a random moment — twice,
the second time while resuming — and resumed with `sprat ratchet --resume`
gives byte-identical cycles.csv and timeseries.csv to an uninterrupted run;
with [output] micro and vtk on, every file in micro/ and vtk/ too. Then, on law A / gear5: SIGINT and SIGTERM stop with 130 / 143 and a resume
line; damaged checkpoints (bit flip, truncation, other format version) are
refused, naming the next older valid one, which --checkpoint then resumes
from, identically; a full disk (RLIMIT_FSIZE) stops the run with the path in
the message and leaves CSV files that end on a whole row; an output folder
that cannot be created, or a checkpoint folder replaced by a file mid-run,
stops the run naming the path; and checkpoints do not change a fixed-step run (checkpoint_every = 0 gives the same bytes).

usage: kill_and_resume.py SPRAT WORKDIR [--seed S]
"""
import argparse
import os
import random
import resource
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

BASE = """
[sample]
cells_x = 7
cells_y = 7
seed = 3
radius = {radius}

[contact]
law = "{law}"

[integrator]
scheme = "{scheme}"
dt = {dt}

[preparation]
deposition_time = 0.01
ramp_time = 0.005
max_time = 0.05
kinetic_threshold = 1e-8

[loading]
period = 0.00125
cycles = {cycles}

[output]
every = {rows}
checkpoint_every = {every}
"""

LAWS = {"A": dict(law="overlap_area", radius=0.0, dt=2.5e-6), "B": dict(law="spheropolygon", radius=5e-4, dt=1e-6)}
FAILURES = []


def check(ok, what):
    print(("ok    " if ok else "FAIL  ") + what, flush=True)
    if not ok:
        FAILURES.append(what)


def run(sprat, *args, **kw):
    return subprocess.run([sprat, *args], capture_output=True, text=True, **kw)


def same_output(a, b):
    return all((a / f).read_bytes() == (b / f).read_bytes() for f in ("cycles.csv", "timeseries.csv"))


def same_tree(a, b, sub):
    """Every file under a/sub and b/sub: the same names and the same bytes. Returns (ok, how many, differing)."""
    files = sorted(p.relative_to(a) for p in (a / sub).rglob("*") if p.is_file())
    other = sorted(p.relative_to(b) for p in (b / sub).rglob("*") if p.is_file())
    differing = [str(f) for f in files if f not in other or (a / f).read_bytes() != (b / f).read_bytes()]
    return files == other and not differing and len(files) > 0, len(files), differing


def kill_at_random(cmd, delay_range, rng, folder, sig=signal.SIGKILL):
    """Starts cmd, waits until a checkpoint exists in folder, then a random delay, then sends sig.
    Returns (returncode, stderr, killed: whether the signal came before the run ended)."""
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    while p.poll() is None and not any((folder / "checkpoints").glob("*.ckpt")):
        time.sleep(0.01)
    time.sleep(rng.uniform(*delay_range))
    killed = p.poll() is None
    if killed:
        p.send_signal(sig)
    _, err = p.communicate()
    return p.returncode, err, killed


def kill_fresh_run(cmd, delay_range, rng, folder, sig=signal.SIGKILL):
    """kill_at_random on a fresh run; when the run ended before the signal (the machine is
    shared, so run times vary), it starts again with the delays halved, up to 6 times. So it
    does when a SIGINT or SIGTERM came after the cycles but before the process ended: sprat
    keeps their default effect outside the cycles (apps/signals.hpp), so it died of it
    (seen once in a CI run beside a build: "SIGINT: exit -2"); a run that never handles the
    signal dies of it every time and still fails the caller's check."""
    lo, hi = delay_range
    for _ in range(6):
        shutil.rmtree(folder, ignore_errors=True)
        code, err, killed = kill_at_random(cmd, (lo, hi), rng, folder, sig)
        if killed and not (sig != signal.SIGKILL and code == -sig):
            break
        lo, hi = lo / 2, hi / 2
    return code, err, killed


def reference_then_kill(sprat, scene, prepared, ref, vic, case, rng):
    """An uninterrupted run into ref, then the same run into vic killed with SIGKILL mid-run.
    Returns (the reference run's duration, the run command)."""
    t0 = time.monotonic()
    r = run(sprat, "ratchet", str(scene), "--sample", str(prepared), "--out", str(ref), "--quiet")
    duration = time.monotonic() - t0
    check(r.returncode == 0, f"{case}: uninterrupted run ({duration:.1f} s) {r.stderr.strip()}")
    cmd = [sprat, "ratchet", str(scene), "--sample", str(prepared), "--out", str(vic), "--quiet"]
    code, err, killed = kill_fresh_run(cmd, (0, 0.8 * duration), rng, vic)
    check(killed and code == -signal.SIGKILL, f"{case}: killed with SIGKILL mid-run (code {code})")
    return duration, cmd


def scene_file(work, name, law, scheme, every=1, rows=100, output=""):
    """output: more [output] keys (the table BASE ends with)."""
    path = work / f"{name}.toml"
    # CVODE: ~20× the cost per step here. The fixed-step runs last ≈ 0.4 s:
    # with 3 cycles (≈ 0.1 s, ~0.03 s a cycle) a loaded machine's scheduling
    # (the polling sleeps, the process start) could outlast the whole window
    # between the first checkpoint and the end, six tries in a row (seen: 1
    # of 15 runs, "killed with SIGKILL mid-run (code 0)").
    cycles = 2 if scheme.startswith("cvode") else 10
    path.write_text(BASE.format(scheme=scheme, every=every, rows=rows, cycles=cycles, **LAWS[law]) + output)
    return path


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("sprat")
    ap.add_argument("work", type=Path)
    ap.add_argument("--seed", type=int, default=int(time.time()))
    a = ap.parse_args()
    rng = random.Random(a.seed)
    print(f"seed {a.seed} (rerun with --seed {a.seed})")
    shutil.rmtree(a.work, ignore_errors=True)
    a.work.mkdir(parents=True)
    sprat = a.sprat

    for law in LAWS:
        # One prepared sample per law (gear5), cycled by every scheme.
        prepared = a.work / f"prepared_{law}.toml"
        r = run(sprat, "prepare", str(scene_file(a.work, f"prep_{law}", law, "gear5")), "-o", str(prepared))
        check(r.returncode == 0, f"law {law}: prepare ({r.stderr.strip()})")
        for scheme in ("gear5", "verlet", "cvode_adams"):
            case = f"law {law}, {scheme}"
            scene = scene_file(a.work, f"{law}_{scheme}", law, scheme)
            ref, vic = a.work / f"ref_{law}_{scheme}", a.work / f"vic_{law}_{scheme}"
            duration, _ = reference_then_kill(sprat, scene, prepared, ref, vic, case, rng)
            resume = [sprat, "ratchet", "--resume", str(vic), "--quiet"]
            code, err, killed2 = kill_at_random(resume, (0, 0.5 * duration), rng, vic)
            check(code in (0, -signal.SIGKILL), f"{case}: first resume (killed again: {killed2}) {err.strip()}")
            r = run(*resume)
            check(r.returncode == 0, f"{case}: final resume {r.stderr.strip()}")
            check(same_output(ref, vic), f"{case}: resumed run's cycles.csv and timeseries.csv byte-identical")

    # Micromechanics and ParaView output: their state is in the checkpoint too.
    prepared = a.work / "prepared_A.toml"
    scene = scene_file(a.work, "A_micro", "A", "gear5", rows=20,
                       output="micro = true\nvtk = true\nmicro_every = 1\nmicro_tracked = 5\n")
    ref, vic = a.work / "ref_A_micro", a.work / "vic_A_micro"
    duration, cmd = reference_then_kill(sprat, scene, prepared, ref, vic, "micro + vtk", rng)
    r = run(sprat, "ratchet", "--resume", str(vic), "--quiet")
    check(r.returncode == 0, f"micro + vtk: resume {r.stderr.strip()}")
    check(same_output(ref, vic), "micro + vtk: resumed run's cycles.csv and timeseries.csv byte-identical")
    for sub in ("micro", "vtk"):
        ok, n, differing = same_tree(ref, vic, sub)
        check(ok, f"micro + vtk: the resumed run's {sub}/ files byte-identical ({n} files; differing: {differing})")
    # A finished shorter run extended (`--resume DIR --cycles N`) is the longer run, and its scene says so.
    short = a.work / "short_A_micro"
    r = run(sprat, "ratchet", str(scene), "--sample", str(prepared), "--out", str(short), "--cycles", "4", "--quiet")
    check(r.returncode == 0, f"micro + vtk: 4-cycle run {r.stderr.strip()}")
    r = run(sprat, "ratchet", "--resume", str(short), "--cycles", "10", "--quiet")
    same = all(same_tree(ref, short, sub)[0] for sub in ("micro", "vtk"))
    says = "\ncycles = 10\n" in (short / "scene.toml").read_text()
    check(r.returncode == 0 and same_output(ref, short) and same and says,
          f"4 cycles extended to 10: identical output to 10 cycles run at once, scene.toml cycles = 10 ({says}) "
          f"{r.stderr.strip()}")
    # SIGINT early (mostly in cycle 1, while every pair's trajectory is still buffered): the
    # checkpoint written on the signal holds that buffer.
    code, err, killed = kill_fresh_run(cmd, (0, 0.3 * duration), rng, vic, signal.SIGINT)
    r = run(sprat, "ratchet", "--resume", str(vic), "--quiet")
    same = all(same_tree(ref, vic, sub)[0] for sub in ("micro", "vtk"))
    check(killed and code == 130 and r.returncode == 0 and same_output(ref, vic) and same,
          f"micro + vtk: stopped by SIGINT ({err.strip()!r}) and resumed: identical output")
    # A scene whose micro / vtk keys were changed after the run started is refused.
    off = ("\nmicro = true\n", "\nmicro = false\n"), ("\nvtk = true\n", "\nvtk = false\n")
    for name, source, edits in (("micro turned off", ref, off[:1]), ("both turned off", ref, off),
                                ("micro turned on", a.work / "ref_A_gear5", (off[0][::-1],))):
        edited = a.work / "edited"
        shutil.rmtree(edited, ignore_errors=True)
        shutil.copytree(source, edited)
        text = (edited / "scene.toml").read_text()
        found = all(old in text for old, _ in edits)
        for old, new in edits:
            text = text.replace(old, new)
        (edited / "scene.toml").write_text(text)
        r = run(sprat, "ratchet", "--resume", str(edited), "--cycles", "4", "--quiet")
        check(found and r.returncode == 2 and "[output] micro / vtk must be as when the run started" in r.stderr,
              f"resume refused after {name}: {r.stderr.strip()!r}")

    # Law A, gear5: signals, damaged checkpoints, full disk, runs without checkpoints.
    scene = a.work / "A_gear5.toml"
    ref = a.work / "ref_A_gear5"
    for sig, code_expected in ((signal.SIGINT, 130), (signal.SIGTERM, 143)):
        vic = a.work / f"sig_{sig.name}"
        cmd = [sprat, "ratchet", str(scene), "--sample", str(prepared), "--out", str(vic), "--quiet"]
        code, err, killed = kill_fresh_run(cmd, (0.05, 0.3), rng, vic, sig)
        check(killed and code == code_expected and "resume with: sprat ratchet --resume" in err,
              f"{sig.name}: exit {code} (expected {code_expected}), message: {err.strip()!r}")
        r = run(sprat, "ratchet", "--resume", str(vic), "--quiet")
        check(r.returncode == 0 and same_output(ref, vic), f"{sig.name}: resumed run identical to the uninterrupted one")

    damaged = a.work / "damaged"
    shutil.copytree(ref, damaged)
    newest, older = sorted((damaged / "checkpoints").glob("*.ckpt"), reverse=True)[:2]
    original = newest.read_bytes()
    for what, data, expect in (
        ("bit flip", original[:-9] + bytes([original[-9] ^ 0x10]) + original[-8:], "bad checksum"),
        ("truncation", original[: len(original) // 2], "truncated"),
        ("other version", original[:8] + (999).to_bytes(4, "little") + original[12:], "format version 999"),
    ):
        newest.write_bytes(data)
        r = run(sprat, "ratchet", "--resume", str(damaged), "--quiet")
        check(r.returncode == 2 and expect in r.stderr and str(older) in r.stderr and "--checkpoint" in r.stderr,
              f"damaged checkpoint ({what}) refused, next older offered: {r.stderr.strip()!r}")
    r = run(sprat, "ratchet", "--resume", str(damaged), "--checkpoint", str(older), "--quiet")
    check(r.returncode == 0 and same_output(ref, damaged), "resume from the offered older checkpoint: identical output")

    # A full disk: writes beyond 400 kB fail (EFBIG, SIGXFSZ ignored). A row
    # every step makes the time series outgrow that, the checkpoints do not.
    full = a.work / "full"
    every_step = scene_file(a.work, "every_step", "A", "gear5", rows=1)

    def limit_file_size():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (400_000, 400_000))

    r = subprocess.run([sprat, "ratchet", str(every_step), "--sample", str(prepared), "--out", str(full), "--quiet"],
                       capture_output=True, text=True, preexec_fn=limit_file_size)
    check(r.returncode == 1 and str(full / "timeseries.csv") in r.stderr and "--resume" in r.stderr,
          f"full disk: exit {r.returncode}, message names the file and how to resume: {r.stderr.strip()!r}")
    for f in ("timeseries.csv", "cycles.csv", "timing.csv"):
        text = (full / f).read_text() if (full / f).exists() else ""
        rows = text.splitlines()
        whole = text.endswith("\n") and len({row.count(",") for row in rows}) <= 1
        check(whole, f"full disk: {f} ends on a whole row ({len(rows)} rows)")
    check(not list((full / "checkpoints").glob("*.tmp")), "full disk: no half-written checkpoint left")

    # An output folder that cannot be created (its path runs through a file) is named.
    (a.work / "a_file").write_text("")
    r = run(sprat, "ratchet", str(scene), "--sample", str(prepared), "--out", str(a.work / "a_file" / "run"), "--quiet")
    check(r.returncode == 1 and f"{a.work / 'a_file' / 'run'}: cannot create the output folder: Not a directory" in r.stderr,
          f"output folder through a file: exit {r.returncode}, {r.stderr.strip()!r}")
    # The checkpoint folder turned into a file mid-run: the run stops, naming it, and says what is left.
    gone = a.work / "gone"
    shutil.rmtree(gone, ignore_errors=True)
    p = subprocess.Popen([sprat, "ratchet", str(scene), "--sample", str(prepared), "--out", str(gone), "--quiet"],
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    first = gone / "checkpoints" / "step-000000001000.ckpt"
    while p.poll() is None and not first.exists():
        time.sleep(0.005)
    replaced = p.poll() is None
    if replaced:
        # Moved away in one step (a rename), not deleted file by file: the run
        # may be writing its next checkpoint there, and rmtree then fails on
        # a folder that is not empty any more.
        os.rename(gone / "checkpoints", gone / "checkpoints.moved")
        (gone / "checkpoints").write_text("")
    _, err = p.communicate()
    check(not replaced or (p.returncode == 1 and f"{gone / 'checkpoints'}: cannot create the output folder" in err
                           and "no checkpoint to resume from" in err),
          f"checkpoint folder replaced by a file mid-run (replaced in time: {replaced}): exit {p.returncode}, {err.strip()!r}")

    for scheme in ("gear5", "verlet"):
        plain = a.work / f"plain_{scheme}"
        s = scene_file(a.work, f"plain_{scheme}", "A", scheme, every=0)
        r = run(sprat, "ratchet", str(s), "--sample", str(prepared), "--out", str(plain), "--quiet")
        check(r.returncode == 0 and same_output(a.work / f"ref_A_{scheme}", plain),
              f"{scheme}: a run without checkpoints gives the same bytes as one with")

    print(f"{len(FAILURES)} failure(s)")
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
