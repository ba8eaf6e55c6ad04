#!/usr/bin/env python3
"""Compare a LIGGGHTS `dump custom` trajectory with a grains motion_data.txt (python3 stdlib only).

  compare.py LIGGGHTS.dump GRAINS_motion_data.txt [--tol 1e-6] [--name CASE]

The dump must hold the columns id x y z vx vy vz omegax omegay omegaz (any order, any extra columns).
The grains file is CSV with a header; columns are read by name (step, id, radius, x..z, vx..vz,
wx..wz); `id` may be absent when there is one particle. LIGGGHTS ids are 1-based in creation order,
grains ids 0-based in file order: LIGGGHTS id k is grains id k-1. Rows are matched by (step, particle)
over the steps present in both files; the last LIGGGHTS step must be among them.

Errors, relative to a scale taken from the LIGGGHTS run:
  position          max |x_g - x_L| / (max over the run of |x_L| + largest radius)
  velocity          max |v_g - v_L| / max over the run of |v_L|
  angular velocity  max |w_g - w_L| / max over the run of |w_L|
(|.| the Euclidean norm of the 3-vector). Exit 0 if all three are <= tol, 1 if not, 2 on bad input.
"""
import argparse
import csv
import math
import sys


def fail_input(msg):
    print(f"compare: ERROR: {msg}", file=sys.stderr)
    sys.exit(2)


def read_dump(path):
    """-> {step: {id: (x, v, w)}}"""
    frames = {}
    with open(path) as fh:
        lines = fh.read().splitlines()
    i = 0
    need = ["id", "x", "y", "z", "vx", "vy", "vz", "omegax", "omegay", "omegaz"]
    while i < len(lines):
        if not lines[i].startswith("ITEM: TIMESTEP"):
            i += 1
            continue
        step = int(lines[i + 1].split()[0])
        if not lines[i + 2].startswith("ITEM: NUMBER OF ATOMS"):
            fail_input(f"{path}: line {i + 3}: expected ITEM: NUMBER OF ATOMS")
        n = int(lines[i + 3])
        j = i + 4
        while j < len(lines) and not lines[j].startswith("ITEM: ATOMS"):
            j += 1
        if j >= len(lines):
            fail_input(f"{path}: no ITEM: ATOMS after timestep {step}")
        cols = lines[j].split()[2:]
        missing = [c for c in need if c not in cols]
        if missing:
            fail_input(f"{path}: dump lacks columns {missing}")
        ix = {c: cols.index(c) for c in need}
        atoms = {}
        for k in range(n):
            f = lines[j + 1 + k].split()
            g = lambda c: float(f[ix[c]])
            atoms[int(f[ix["id"]])] = ((g("x"), g("y"), g("z")), (g("vx"), g("vy"), g("vz")),
                                       (g("omegax"), g("omegay"), g("omegaz")))
        frames[step] = atoms
        i = j + 1 + n
    if not frames:
        fail_input(f"{path}: no frames found (is it a LIGGGHTS dump custom file?)")
    return frames


def read_grains(path):
    """-> ({step: {id0: (x, v, w)}}, max radius)"""
    frames = {}
    rmax = 0.0
    with open(path, newline="") as fh:
        rd = csv.DictReader(fh)
        if rd.fieldnames is None:
            fail_input(f"{path}: empty file")
        names = [c.strip() for c in rd.fieldnames]
        rd.fieldnames = names
        need = ["step", "x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz"]
        missing = [c for c in need if c not in names]
        if missing:
            fail_input(f"{path}: header lacks {missing} (was motion_velocities = true set?)")
        has_id = "id" in names
        for row in rd:
            step = int(float(row["step"]))
            pid = int(row["id"]) if has_id else 0
            g = lambda c: float(row[c])
            frames.setdefault(step, {})[pid] = ((g("x"), g("y"), g("z")), (g("vx"), g("vy"), g("vz")),
                                                (g("wx"), g("wy"), g("wz")))
            if "radius" in names:
                rmax = max(rmax, g("radius"))
    if not frames:
        fail_input(f"{path}: no rows")
    return frames, rmax


def dist(a, b):
    return math.sqrt(sum((p - q) ** 2 for p, q in zip(a, b)))


def mag(a):
    return math.sqrt(sum(p * p for p in a))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dump")
    ap.add_argument("grains")
    ap.add_argument("--tol", type=float, default=1e-6)
    ap.add_argument("--name", default=None, help="case name for the report line")
    ap.add_argument("--radius", type=float, default=None,
                    help="radius for the position scale when the grains file has no radius column")
    a = ap.parse_args()
    name = a.name or a.dump
    lig = read_dump(a.dump)
    gr, rmax = read_grains(a.grains)
    if a.radius is not None:
        rmax = a.radius

    steps = sorted(set(lig) & set(gr))
    last = max(lig)
    if len(steps) < 2 or last not in gr:
        print(f"FAIL {name}: steps do not line up: LIGGGHTS has {len(lig)} frames (0..{last}), grains "
              f"{len(gr)} frames ({min(gr)}..{max(gr)}), {len(steps)} in common; the last LIGGGHTS step "
              f"{'is' if last in gr else 'is not'} in the grains file")
        return 1

    xs = max(mag(x) for fr in lig.values() for (x, v, w) in fr.values()) + rmax
    vs = max(mag(v) for fr in lig.values() for (x, v, w) in fr.values())
    ws = max(mag(w) for fr in lig.values() for (x, v, w) in fr.values())
    vs = vs if vs > 0 else 1.0
    ws = ws if ws > 0 else 1.0

    worst = {"position": (0.0, None), "velocity": (0.0, None), "angular velocity": (0.0, None)}
    nrows = 0
    for s in steps:
        lf, gf = lig[s], gr[s]
        for lid, (lx, lv, lw) in lf.items():
            gid = lid - 1
            if gid not in gf:
                print(f"FAIL {name}: step {s}: LIGGGHTS particle {lid} (grains id {gid}) missing from grains")
                return 1
            gx, gv, gw = gf[gid]
            nrows += 1
            for key, err in (("position", dist(gx, lx) / xs), ("velocity", dist(gv, lv) / vs),
                             ("angular velocity", dist(gw, lw) / ws)):
                if err > worst[key][0]:
                    worst[key] = (err, (s, lid))
        extra = set(gf) - {k - 1 for k in lf}
        if extra:
            print(f"FAIL {name}: step {s}: grains has particles {sorted(extra)} that LIGGGHTS does not")
            return 1

    ok = all(e <= a.tol for e, _ in worst.values())
    parts = []
    for key, (e, where) in worst.items():
        at = f" (step {where[0]}, particle {where[1]})" if where else ""
        parts.append(f"{key} {e:.3e}{at}")
    print(f"{'PASS' if ok else 'FAIL'} {name}: {len(steps)} steps, {nrows} rows; max relative difference: "
          + "; ".join(parts) + f"; tolerance {a.tol:g}; scales |x| {xs:.6g} m, |v| {vs:.6g} m/s, |w| {ws:.6g} rad/s")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
