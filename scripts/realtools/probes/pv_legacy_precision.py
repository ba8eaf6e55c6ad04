# pvbatch probe: read one legacy .vtk frame with ParaView's legacy reader and print, as JSON, the
# data type of its points and its first point as ParaView holds it (repr, full precision).
#   pvbatch pv_legacy_precision.py FILE.vtk
import json
import sys

from paraview import servermanager as sm
from paraview import simple as pv

reader = pv.LegacyVTKReader(FileNames=[sys.argv[1]])
data = sm.Fetch(reader)
pts = data.GetPoints()
print("PRECISION_JSON: " + json.dumps({
    "data_type": pts.GetData().GetDataTypeAsString(),
    "first_point": [float(x) for x in pts.GetPoint(0)],
}))
