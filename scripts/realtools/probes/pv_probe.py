# pvbatch pv_probe.py INPUT: what ParaView makes of a grains series, as one JSON object on stdout.
# INPUT is a .pvd file or a folder holding ptcl.vtk.series (the legacy frames). Reports the reader, the
# time steps (and whether they are only file indices), point and cell counts of the first and last
# step, the point and cell arrays with their component counts, the last step's bounds (m), the
# bounds over every step (`bounds_all`, of the points: particle centres), the range of the
# velocity magnitude (m/s) over every step, and `array_ranges_all`: for every point array, the
# range over every step of its values (one component) or of its magnitude (vectors).
import json
import os
import sys

from paraview import servermanager
from paraview.simple import ForceTime, OpenDataFile

path = sys.argv[1]
if os.path.isdir(path):
    path = os.path.join(path, "ptcl.vtk.series")
reader = OpenDataFile(path)
if reader is None:
    print(json.dumps({"error": "ParaView cannot open %s" % path}))
    sys.exit(1)
times = list(reader.TimestepValues) if reader.TimestepValues else []


def fetch(t):
    # ForceTime pins the step: Fetch alone would bring whatever time the pipeline last ran at.
    forced = ForceTime(Input=reader, ForcedTime=t, IgnorePipelineTime=1)
    return servermanager.Fetch(forced)


def arrays(data):
    return {data.GetArray(k).GetName(): data.GetArray(k).GetNumberOfComponents() for k in range(data.GetNumberOfArrays())}


first = fetch(times[0] if times else 0.0)
last = fetch(times[-1] if times else 0.0)
speed = [None, None]
ranges = {}
bounds_all = None
for t in times or [0.0]:
    d = fetch(t)
    pd = d.GetPointData()
    arr = pd.GetArray("velocity") or pd.GetArray("trans_velocity")
    if arr is not None:
        lo, hi = arr.GetRange(-1)
        speed = [lo if speed[0] is None else min(speed[0], lo), hi if speed[1] is None else max(speed[1], hi)]
    for k in range(pd.GetNumberOfArrays()):
        a = pd.GetArray(k)
        if a is None or a.GetNumberOfTuples() == 0:
            continue
        lo, hi = a.GetRange(0 if a.GetNumberOfComponents() == 1 else -1)
        r = ranges.get(a.GetName())
        ranges[a.GetName()] = [lo, hi] if r is None else [min(r[0], lo), max(r[1], hi)]
    if d.GetNumberOfPoints():
        b = list(d.GetBounds())
        bounds_all = b if bounds_all is None else [min(bounds_all[i], b[i]) if i % 2 == 0 else max(bounds_all[i], b[i]) for i in range(6)]
out = {
    "reader": reader.GetXMLName(),
    "n_timesteps": len(times),
    "times": times,
    "time_range": [times[0], times[-1]] if times else [None, None],
    "times_are_indices": len(times) > 1 and all(t == k for k, t in enumerate(times)),
    "n_points_first": first.GetNumberOfPoints(),
    "n_points_last": last.GetNumberOfPoints(),
    "n_cells_first": first.GetNumberOfCells(),
    "point_arrays": arrays(first.GetPointData()),
    "cell_arrays": arrays(first.GetCellData()),
    "bounds_last": list(last.GetBounds()),
    "velocity_magnitude_range_all": speed,
    "array_ranges_all": ranges,
    "bounds_all": bounds_all,
}
print(json.dumps(out))
