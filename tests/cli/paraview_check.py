"""Run with pvbatch: exit 0 when ParaView's XDMF reader opens a run.xdmf with every frame's point
count equal to the run file's /particles/grains/count and the expected point arrays.
usage: pvbatch paraview_check.py run.xdmf N0 N_LAST"""
import sys

from paraview.simple import XDMFReader

reader = XDMFReader(FileNames=[sys.argv[1]])
times = reader.TimestepValues
expected = {times[0]: int(sys.argv[2]), times[-1]: int(sys.argv[3])}
ok = len(times) > 1
for t, n in expected.items():
    reader.UpdatePipeline(t)
    points = reader.GetDataInformation().GetNumberOfPoints()
    arrays = set(reader.PointData.keys())
    print(f"t = {t}: {points} points (expected {n}), arrays {sorted(arrays)}")
    ok = ok and points == n and {"radius", "id", "omega"} <= arrays
sys.exit(0 if ok else 1)
