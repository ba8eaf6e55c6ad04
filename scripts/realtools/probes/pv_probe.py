# pvbatch pv_probe.py INPUT: what ParaView makes of a grains series, as one JSON object on stdout.
# INPUT is a .pvd file or a folder holding ptcl.vtk.series (the legacy frames). Reports the reader, the
# time steps (and whether they are only file indices), point and cell counts of the first and last
# step, the point and cell arrays with their component counts, the last step's bounds (m) and the
# range of the velocity magnitude (m/s) over every step.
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
for t in times or [0.0]:
    d = fetch(t)
    pd = d.GetPointData()
    arr = pd.GetArray("velocity") or pd.GetArray("trans_velocity")
    if arr is not None:
        lo, hi = arr.GetRange(-1)
        speed = [lo if speed[0] is None else min(speed[0], lo), hi if speed[1] is None else max(speed[1], hi)]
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
}
print(json.dumps(out))
