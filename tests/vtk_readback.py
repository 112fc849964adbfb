#!/usr/bin/python3
"""Reads sprat's ParaView output back with a real VTK reader (Debian's
python3-vtk9) and checks it against the CSV files of the same run.

Usage: vtk_readback.py SPRAT SCENE WORKDIR

Runs `SPRAT ratchet` on SCENE with `[output] micro = true, vtk = true` into
WORKDIR, then for every entry of vtk/particles.pvd and vtk/contacts.pvd:
the time steps are 0 and the cycle ends (N * 2 t0); a particles file has
one polygon per particle, as many points as vertices, and its velocity,
displacement and rotation arrays equal the columns of
micro/particles_cycle_N.csv; each polygon's area-weighted centroid is the
particle's centre (law A: the polygon is the grain); a contacts file has one
line per particle-particle row of micro/cycle_N_contacts.csv, between the
centres of i and j, with the same fn, ft and sliding flag.
Exit code 77 (ctest: skipped) when the vtk module is missing.
"""
import csv
import math
import os
import subprocess
import sys
import xml.etree.ElementTree as ET

try:
    from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
    from vtkmodules.util.numpy_support import vtk_to_numpy
except ImportError as e:  # python3-vtk9 not installed
    print(f"skipped: {e} (apt install python3-vtk9)")
    sys.exit(77)

failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what)


def close(a, b, rel=1e-12, abs_=1e-300):
    return abs(a - b) <= max(rel * max(abs(a), abs(b)), abs_)


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def read_vtp(path):
    r = vtkXMLPolyDataReader()
    r.SetFileName(path)
    r.Update()
    check(r.GetErrorCode() == 0, f"{path}: reader error {r.GetErrorCode()}")
    return r.GetOutput()


def cell_array(poly, name):
    a = poly.GetCellData().GetArray(name)
    check(a is not None, f"cell array {name} missing")
    return vtk_to_numpy(a)


def pvd_entries(path):
    root = ET.parse(path).getroot()
    return [(float(d.get("timestep")), d.get("file")) for d in root.iter("DataSet")]


def polygon_centroid(pts):
    a = cx = cy = 0.0
    for k in range(len(pts)):
        x0, y0 = pts[k][0], pts[k][1]
        x1, y1 = pts[(k + 1) % len(pts)][0], pts[(k + 1) % len(pts)][1]
        c = x0 * y1 - x1 * y0
        a += c
        cx += (x0 + x1) * c
        cy += (y0 + y1) * c
    return cx / (3 * a), cy / (3 * a)


def main():
    sprat, scene_in, work = sys.argv[1], sys.argv[2], sys.argv[3]
    os.makedirs(work, exist_ok=True)
    scene = os.path.join(work, "scene.toml")
    text = open(scene_in).read()
    assert "[output]" in text, "the scene needs an [output] table"
    text = text.replace("[output]", "[output]\nmicro = true\nvtk = true\nmicro_tracked = 3", 1)
    with open(scene, "w") as f:
        f.write(text)
    out = os.path.join(work, "out")
    subprocess.run([sprat, "ratchet", scene, "--out", out, "--force", "--quiet"], check=True)

    cycles = read_csv(os.path.join(out, "cycles.csv"))
    period = None
    for line in open(os.path.join(out, "scene.toml")):
        if line.startswith("period ="):
            period = float(line.split("=")[1])
    expected_times = [0.0] + [2 * period * int(r["N"]) for r in cycles]

    particles = pvd_entries(os.path.join(out, "vtk", "particles.pvd"))
    contacts = pvd_entries(os.path.join(out, "vtk", "contacts.pvd"))
    check(len(particles) == len(expected_times), f"particles.pvd: {len(particles)} entries, expected {len(expected_times)}")
    check(len(contacts) == len(expected_times), f"contacts.pvd: {len(contacts)} entries, expected {len(expected_times)}")

    for cycle, ((t, pfile), (tc, cfile)) in enumerate(zip(particles, contacts)):
        check(close(t, expected_times[cycle], 1e-9), f"particles.pvd entry {cycle}: time {t}, expected {expected_times[cycle]}")
        check(t == tc, f"pvd times differ at entry {cycle}")
        rows = read_csv(os.path.join(out, "micro", f"particles_cycle_{cycle}.csv"))
        n = len(rows)

        poly = read_vtp(os.path.join(out, "vtk", pfile))
        check(poly.GetNumberOfPolys() == n and poly.GetNumberOfCells() == n,
              f"{pfile}: {poly.GetNumberOfCells()} cells, expected {n} particles")
        points = vtk_to_numpy(poly.GetPoints().GetData())
        polys = vtk_to_numpy(poly.GetPolys().GetData())  # legacy layout: count, ids..., count, ids...
        check(poly.GetNumberOfPoints() == len(polys) - n, f"{pfile}: points != vertices")
        ids, velocity = cell_array(poly, "id"), cell_array(poly, "velocity")
        displacement, rotation = cell_array(poly, "displacement"), cell_array(poly, "rotation")
        displacement_cycle = cell_array(poly, "displacement_cycle")
        at = 0
        for k, row in enumerate(rows):
            count = int(polys[at])
            vertex_ids = polys[at + 1:at + 1 + count]
            at += 1 + count
            check(int(ids[k]) == int(row["i"]), f"{pfile}: id {ids[k]} at cell {k}")
            for got, col in ((velocity[k][0], "vx"), (velocity[k][1], "vy"), (displacement[k][0], "ux_total"),
                             (displacement[k][1], "uy_total"), (rotation[k], "rotation_total"),
                             (displacement_cycle[k][0], "ux"), (displacement_cycle[k][1], "uy")):
                check(close(float(got), float(row[col])), f"{pfile}: cell {k} {col}: vtp {got}, csv {row[col]}")
            cx, cy = polygon_centroid([points[v] for v in vertex_ids])
            scale = max(abs(float(row["x"])), abs(float(row["y"])), 1e-300)
            check(abs(cx - float(row["x"])) < 1e-9 * scale and abs(cy - float(row["y"])) < 1e-9 * scale,
                  f"{pfile}: polygon {k} centroid ({cx}, {cy}) is not the centre ({row['x']}, {row['y']})")

        pairs = [r for r in read_csv(os.path.join(out, "micro", f"cycle_{cycle}_contacts.csv")) if int(r["j"]) >= 0]
        lines = read_vtp(os.path.join(out, "vtk", cfile))
        check(lines.GetNumberOfLines() == len(pairs), f"{cfile}: {lines.GetNumberOfLines()} lines, csv {len(pairs)}")
        check(lines.GetNumberOfPoints() == n, f"{cfile}: {lines.GetNumberOfPoints()} points, expected {n}")
        centres = vtk_to_numpy(lines.GetPoints().GetData())
        for k, row in enumerate(rows):
            check(close(centres[k][0], float(row["x"])) and close(centres[k][1], float(row["y"])),
                  f"{cfile}: point {k} is not particle {k}'s centre")
        conn = vtk_to_numpy(lines.GetLines().GetData())
        fn, ft, sliding = cell_array(lines, "fn"), cell_array(lines, "ft"), cell_array(lines, "sliding")
        for k, r in enumerate(pairs):
            check(conn[3 * k] == 2 and conn[3 * k + 1] == int(r["i"]) and conn[3 * k + 2] == int(r["j"]),
                  f"{cfile}: line {k} is not ({r['i']}, {r['j']})")
            check(close(float(fn[k]), float(r["fn"])) and close(float(ft[k]), float(r["ft"])),
                  f"{cfile}: line {k} forces differ from the csv")
            check(int(sliding[k]) == int(r["sliding"]), f"{cfile}: line {k} sliding flag")
        if cycle == len(particles) - 1:
            check(len(pairs) > 0, f"{cfile}: no contacts at all")
            check(sum(int(s) for s in sliding) > 0, f"{cfile}: no sliding contact (the check would be vacuous)")

    if failures:
        print(f"{len(failures)} check(s) failed")
        sys.exit(1)
    print(f"ok: {len(particles)} snapshots read back with VTK")


if __name__ == "__main__":
    main()
