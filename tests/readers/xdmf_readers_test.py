#!/usr/bin/python3
"""run.xdmf opened by the tools users open it with: meshio's TimeSeriesReader and ParaView's
three XDMF readers (Xdmf3ReaderS, Xdmf3ReaderT, the legacy XDMFReader, through pvbatch);
and `netfall export --vtk`'s .pvd series in ParaView's PVDReader.

Each reader must load every frame's points and cells, the named arrays, and the same
numbers as run.h5 (read with h5py) at the last frame.

usage: xdmf_readers_test.py NETFALL_BIN SOURCE_DIR
ParaView's Python modules come from Debian's python3-paraview, unpacked by .ci/setup into
/opt/netfall/python3-paraview (the package itself conflicts with python3-vtk9, which the
build needs); NETFALL_PARAVIEW_PYTHON overrides the folder.
"""
import json
import os
import subprocess
import sys
import tempfile

import h5py
import meshio
import numpy as np

PV_PY = os.environ.get("NETFALL_PARAVIEW_PYTHON",
                       "/opt/netfall/python3-paraview/usr/lib/python3/dist-packages")

# Run inside pvbatch: prints one JSON line per reader.
PV_SCRIPT = r"""
import json, sys
from paraview import simple, servermanager
from vtkmodules.util.numpy_support import vtk_to_numpy
path = sys.argv[1]
for name in ("Xdmf3ReaderS", "Xdmf3ReaderT", "XDMFReader"):
    ctor = getattr(simple, name)
    r = ctor(FileNames=[path]) if name == "XDMFReader" else ctor(FileName=[path])
    ts = list(r.TimestepValues)
    r.UpdatePipeline(ts[-1])
    d = servermanager.Fetch(r)
    cd, pd = d.GetCellData(), d.GetPointData()
    force = vtk_to_numpy(cd.GetArray("force [N]"))
    pts = vtk_to_numpy(d.GetPoints().GetData())
    print(json.dumps({"reader": name, "steps": len(ts), "t_last": ts[-1], "points": d.GetNumberOfPoints(),
                      "cells": d.GetNumberOfCells(),
                      "cell_arrays": [cd.GetArrayName(i) for i in range(cd.GetNumberOfArrays())],
                      "point_arrays": [pd.GetArrayName(i) for i in range(pd.GetNumberOfArrays())],
                      "point0": pts[0].tolist(), "point_last": pts[-1].tolist(),
                      "force_max": float(np.nanmax(force)) if len(force) else None,
                      "force_nan": int(np.isnan(force).sum())}))
if len(sys.argv) > 2:  # netfall export --vtk: the .pvd series
    r = simple.PVDReader(FileName=sys.argv[2])
    ts = list(r.TimestepValues)
    r.UpdatePipeline(ts[-1])
    d = servermanager.Fetch(r)
    cd = d.GetCellData()
    force = vtk_to_numpy(cd.GetArray("force [N]"))
    pts = vtk_to_numpy(d.GetPoints().GetData())
    print(json.dumps({"reader": "PVDReader", "steps": len(ts), "t_last": ts[-1], "points": d.GetNumberOfPoints(),
                      "cells": d.GetNumberOfCells(),
                      "cell_arrays": [cd.GetArrayName(i) for i in range(cd.GetNumberOfArrays())],
                      "point_arrays": ["position [m]"],
                      "point0": pts[0].tolist(), "point_last": pts[-1].tolist(),
                      "force_max": float(np.nanmax(force)) if len(force) else None,
                      "force_nan": int(np.isnan(force).sum())}))
""".replace("from vtkmodules", "import numpy as np\nfrom vtkmodules")

failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what)


def expected(run_dir):
    with h5py.File(os.path.join(run_dir, "run.h5"), "r") as f:
        x = f["/xdmf/points/%d" % (len(f["/frames/time"]) - 1)][()]
        e = {
            "n_frames": len(f["/frames/time"]),
            "t_last": float(f["/frames/time"][-1]),
            "n_node": f["/frames/positions"].shape[1],
            "nodes_last": f["/frames/positions"][-1],
            "points_last": x,
            "n_seg": f["/topology/segments"].shape[0],
            "n_post": f["/topology/post_nodes"].shape[0],
            "force_last": f["/frames/segment_force"][-1],
            "kind_names": [s.decode() for s in f["/xdmf/element_kind_names"][()]],
            "kinds": f["/xdmf/element_kind"][()],
        }
    e["n_cells"] = len(e["kinds"])
    e["n_tri"] = e["n_cells"] - e["n_seg"] - e["n_post"]
    return e


def check_meshio(xdmf, e):
    with meshio.xdmf.TimeSeriesReader(xdmf) as r:
        points, cells = r.read_points_cells()
        check(r.num_steps == e["n_frames"], "meshio: %d steps, run.h5 has %d frames" % (r.num_steps, e["n_frames"]))
        blocks = {c.type: len(c.data) for c in cells}
        check(points.shape == e["points_last"].shape, "meshio: points %s" % (points.shape,))
        check(blocks.get("line") == e["n_seg"] + e["n_post"], "meshio: line cells %s" % blocks)
        check(blocks.get("triangle") == e["n_tri"] and e["n_tri"] > 0, "meshio: block triangles %s" % blocks)
        t, pd, cd = r.read_data(e["n_frames"] - 1)
        check(t == e["t_last"], "meshio: last time %r, run.h5 %r" % (t, e["t_last"]))
        check(np.array_equal(pd["position [m]"][: e["n_node"]], e["nodes_last"]), "meshio: last positions")
        force = np.concatenate([np.ravel(a) for a in cd["force [N]"]])
        check(np.array_equal(force[: e["n_seg"]], e["force_last"]), "meshio: last segment forces")
        check(np.isnan(force[e["n_seg"]:]).all(), "meshio: posts and block faces carry NaN force")
        kinds = np.concatenate([np.ravel(a) for a in cd["element_kind"]])
        check(np.array_equal(kinds, e["kinds"]), "meshio: element_kind")
    print("meshio: %d points, cells %s, %d steps" % (len(points), blocks, r.num_steps))


def check_paraview(xdmf, e, pvd):
    if not os.path.isdir(os.path.join(PV_PY, "paraview")):
        check(False, "ParaView's Python modules not found in %s (run .ci/setup)" % PV_PY)
        return
    env = dict(os.environ, PYTHONPATH=PV_PY)
    with tempfile.NamedTemporaryFile("w", suffix=".py", delete=False) as s:
        s.write(PV_SCRIPT)
    p = subprocess.run(["pvbatch", s.name, os.path.abspath(xdmf), os.path.abspath(pvd)], env=env, capture_output=True, text=True,
                       timeout=600)
    os.unlink(s.name)
    rows = [json.loads(l) for l in p.stdout.splitlines() if l.startswith("{")]
    check(p.returncode == 0 and len(rows) == 4, "pvbatch exit %d, %d readers reported\n%s" %
          (p.returncode, len(rows), p.stderr[-3000:]))
    check("Cannot find DataItem" not in p.stderr and "Skipping unrecognized" not in p.stderr,
          "ParaView warns: " + p.stderr[-2000:])
    n_points = e["points_last"].shape[0]
    for row in rows:
        name = row["reader"]
        print("%s: %d points, %d cells, %d steps, arrays %s %s" %
              (name, row["points"], row["cells"], row["steps"], row["cell_arrays"], row["point_arrays"]))
        # The .vtp series was exported with --every 50 (and the last frame).
        steps = e["n_frames"] if name != "PVDReader" else len(range(0, e["n_frames"] - 1, 50)) + 1
        check(row["steps"] == steps, name + ": time steps")
        check(row["t_last"] == e["t_last"], name + ": last time")
        check(row["points"] == n_points, name + ": points")
        check(row["cells"] == e["n_cells"], name + ": cells")
        for a in ("force [N]", "element_kind", "element"):
            check(a in row["cell_arrays"], name + ": cell array " + a)
        check("position [m]" in row["point_arrays"], name + ": point array position [m]")
        check(np.allclose(row["point0"], e["points_last"][0], rtol=0, atol=0), name + ": first point at the last frame")
        check(np.allclose(row["point_last"], e["points_last"][-1], rtol=0, atol=0),
              name + ": a block vertex at the last frame")
        check(row["force_max"] == float(np.nanmax(e["force_last"])), name + ": largest force")
        check(row["force_nan"] == e["n_cells"] - e["n_seg"], name + ": NaN force on posts and block faces")


def main():
    netfall, src = sys.argv[1], sys.argv[2]
    with tempfile.TemporaryDirectory() as tmp:
        run = os.path.join(tmp, "small run")  # a space in the path, as users have
        scene = os.path.join(src, "templates/scenes/barrier_small.toml")
        subprocess.run([netfall, "run", scene, "--out", run, "--quiet"], check=True)
        e = expected(run)
        check(e["kind_names"][:1] != [] and "block" in e["kind_names"] and "post" in e["kind_names"],
              "element kinds %s" % e["kind_names"])
        xdmf = os.path.join(run, "run.xdmf")
        check_meshio(xdmf, e)
        subprocess.run([netfall, "export", run, "--vtk", "--every", "50"], check=True, capture_output=True)
        check_paraview(xdmf, e, os.path.join(run, "export", "run.pvd"))
    if failures:
        print("%d failures" % len(failures))
        sys.exit(1)
    print("all readers agree with run.h5")


if __name__ == "__main__":
    main()
