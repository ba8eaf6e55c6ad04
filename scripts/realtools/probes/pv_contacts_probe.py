# pvbatch pv_contacts_probe.py RUN_DIR: what ParaView makes of a run's contact network
# (RUN_DIR/contacts.pvd), as one JSON object on stdout; {"absent": true} when the run wrote none.
#
# Reports the reader, the time steps, the cell arrays with their component counts and VTK types,
# the number of contacts (Line cells) and points at every step, the range of each scalar cell
# array over every step, and, checked against the particles ParaView reads from particles.pvd at
# the same time (at most 12 steps, the last included):
# - `max_end_error`: largest distance (m) between a line's two points and the centres of the
#   particles `id_i`, `id_j`;
# - `max_overlap_error`: largest | |x_i - x_j| - (r_i + r_j - overlap) | (m);
# - `max_normal_error`: largest | force . (x_i - x_j)/|x_i - x_j| - normal_force | (N), the
#   force on i from j projected on the line from j to i (> 0 repulsive);
# - `max_split_error`: largest | |force|^2 - normal_force^2 - tangential_force^2 |^(1/2) (N);
# - `sliding_ratio_range`: the range of tangential_force / normal_force over sliding contacts
#   (the sliding friction coefficient, at the Coulomb limit);
# and `normal_force_p99_median`: the median (entry n // 2 of the n sorted values) over the steps
# with contacts of each step's 99th percentile of normal_force (the sorted values' entry
# floor(0.99 (n - 1))).
import json
import math
import os
import sys

from paraview import servermanager
from paraview.simple import ForceTime, PVDReader

run = sys.argv[1]
path = os.path.join(run, "contacts.pvd")
if not os.path.isfile(path):
    print(json.dumps({"absent": True}))
    sys.exit(0)
net = PVDReader(FileName=path)
parts = PVDReader(FileName=os.path.join(run, "particles.pvd"))
times = list(net.TimestepValues) if net.TimestepValues else []
ptimes = list(parts.TimestepValues) if parts.TimestepValues else []


def fetch(src, t):
    return servermanager.Fetch(ForceTime(Input=src, ForcedTime=t, IgnorePipelineTime=1))


def cell_arrays(data):
    cd = data.GetCellData()
    return {cd.GetArray(k).GetName(): [cd.GetArray(k).GetNumberOfComponents(), cd.GetArray(k).GetDataTypeAsString()]
            for k in range(cd.GetNumberOfArrays())}


out = {"reader": net.GetXMLName(), "n_timesteps": len(times), "times": times,
       "particle_times": ptimes, "n_cells": [], "n_points": [], "lines_only": True}
ranges = {}
checked = sorted(set(list(range(0, len(times), max(1, len(times) // 11))) + [len(times) - 1])) if times else []
err = {"max_end_error": 0.0, "max_overlap_error": 0.0, "max_normal_error": 0.0, "max_split_error": 0.0}
ratios = []
p99 = []
for k, t in enumerate(times):
    d = fetch(net, t)
    n = d.GetNumberOfCells()
    out["n_cells"].append(n)
    out["n_points"].append(d.GetNumberOfPoints())
    if k == 0 or "cell_arrays" not in out or (n > 0 and not out.get("arrays_from_nonempty")):
        out["cell_arrays"] = cell_arrays(d)
        out["arrays_from_nonempty"] = n > 0
    if any(d.GetCellType(i) != 3 for i in range(n)):  # VTK_LINE
        out["lines_only"] = False
    cd = d.GetCellData()
    for a in range(cd.GetNumberOfArrays()):
        arr = cd.GetArray(a)
        if arr.GetNumberOfComponents() == 1 and arr.GetNumberOfTuples() > 0:
            lo, hi = arr.GetRange(0)
            r = ranges.get(arr.GetName())
            ranges[arr.GetName()] = [lo, hi] if r is None else [min(r[0], lo), max(r[1], hi)]
    nf = cd.GetArray("normal_force")
    if nf is not None and nf.GetNumberOfTuples() > 0:
        vals = sorted(nf.GetValue(i) for i in range(nf.GetNumberOfTuples()))
        p99.append(vals[int(math.floor(0.99 * (len(vals) - 1)))])
    if k not in checked or n == 0:
        continue
    p = fetch(parts, t)
    pid = p.GetPointData().GetArray("id")
    prad = p.GetPointData().GetArray("radius")
    where = {int(pid.GetValue(i)): i for i in range(p.GetNumberOfPoints())}
    ii, jj = cd.GetArray("id_i"), cd.GetArray("id_j")
    fn, ft, fv, ov, sl = (cd.GetArray(x) for x in ("normal_force", "tangential_force", "force", "overlap", "sliding"))
    for c in range(n):
        cell = d.GetCell(c)
        a, b = d.GetPoint(cell.GetPointId(0)), d.GetPoint(cell.GetPointId(1))
        i, j = where[int(ii.GetValue(c))], where[int(jj.GetValue(c))]
        xi, xj = p.GetPoint(i), p.GetPoint(j)
        err["max_end_error"] = max(err["max_end_error"], math.dist(a, xi), math.dist(b, xj))
        dist = math.dist(a, b)
        err["max_overlap_error"] = max(err["max_overlap_error"],
                                       abs(dist - (prad.GetValue(i) + prad.GetValue(j) - ov.GetValue(c))))
        f = fv.GetTuple3(c)
        nrm = [(a[m] - b[m]) / dist for m in range(3)]
        err["max_normal_error"] = max(err["max_normal_error"], abs(sum(f[m] * nrm[m] for m in range(3)) - fn.GetValue(c)))
        split = sum(x * x for x in f) - fn.GetValue(c) ** 2 - ft.GetValue(c) ** 2
        err["max_split_error"] = max(err["max_split_error"], math.sqrt(abs(split)))
        if sl.GetValue(c) == 1 and fn.GetValue(c) > 0:
            ratios.append(ft.GetValue(c) / fn.GetValue(c))
out.update(err)
out["checked_steps"] = checked
out["normal_force_p99_median"] = sorted(p99)[len(p99) // 2] if p99 else 0.0
out["cell_array_ranges_all"] = ranges
out["n_sliding_checked"] = len(ratios)
out["sliding_ratio_range"] = [min(ratios), max(ratios)] if ratios else None
print(json.dumps(out))
