"""The ParaView files (output.vtk): what is written reads back, in VTK's order; the view opens them."""
import numpy as np
import pytest

from dumpflow.output.vtk import read_vtk, write_points_vtu, write_vtr


def test_rectilinear_grid_cells_are_in_vtk_order_x_fastest(tmp_path):
    x, y, z = np.linspace(0, 1, 4), np.linspace(0, 2, 3), np.array([0.0, 0.5])
    a = np.arange(3 * 2 * 1, dtype=float).reshape(3, 2, 1) + 0.5        # (nx, ny, nz)
    v = np.stack([a, -a, 2 * a], axis=-1)
    write_vtr(tmp_path / "f.vtr", x, y, z, {"a": a, "v": v})
    head = (tmp_path / "f.vtr").read_bytes()[:600].decode("latin-1")
    assert 'WholeExtent="0 3 0 2 0 1"' in head and 'type="RectilinearGrid"' in head
    r = read_vtk(tmp_path / "f.vtr")
    np.testing.assert_array_equal(r["x"], x)
    np.testing.assert_array_equal(r["z"], z)
    for i in range(3):
        for j in range(2):
            flat = i + 3 * j                                        # VTK: x varies fastest
            assert r["a"][flat] == a[i, j, 0]
            np.testing.assert_array_equal(r["v"][flat], v[i, j, 0])


def test_points_keep_their_values_and_integer_types(tmp_path):
    rng = np.random.default_rng(1)
    pts = rng.random((50, 3))
    data = {"velocity": rng.random((50, 3)), "diameter": rng.random(50), "id": np.arange(50, dtype=np.int64),
            "fixed": (rng.random(50) > 0.5)}
    write_points_vtu(tmp_path / "p.vtu", pts, data)
    head = (tmp_path / "p.vtu").read_bytes()[:2000].decode("latin-1")
    assert 'NumberOfPoints="50"' in head and 'Name="fixed" NumberOfComponents="1" type="Int32"' in head
    r = read_vtk(tmp_path / "p.vtu")
    np.testing.assert_array_equal(r["points"], pts)
    np.testing.assert_array_equal(r["velocity"], data["velocity"])
    np.testing.assert_array_equal(r["id"], data["id"])
    np.testing.assert_array_equal(r["fixed"], data["fixed"].astype(np.int32))
    np.testing.assert_array_equal(r["types"], np.ones(50))                   # VTK_VERTEX cells
    np.testing.assert_array_equal(r["offsets"], np.arange(1, 51))
    assert not list(tmp_path.glob(".*"))                                     # written atomically


def test_a_wrong_shape_is_refused(tmp_path):
    import pytest
    with pytest.raises(ValueError, match="shape"):
        write_vtr(tmp_path / "f.vtr", np.arange(3.0), np.arange(3.0), np.arange(2.0), {"a": np.zeros((3, 3, 1))})
    assert not (tmp_path / "f.vtr").exists()


def test_the_paraview_view_is_a_state_that_opens_the_series_of_the_run(tmp_path):
    import ast
    import os
    import shutil
    import subprocess
    from .test_cli import run_cli
    out = tmp_path / "db"
    code, _, err = run_cli(["run", "dam-break-obstacle", "--out", str(out), "--no-progress", "--set", "time.end=0.04",
                            "--set", "time.output_interval=0.01", "--set", "output.paraview_interval=0.02"])
    assert code == 0, err
    text = (out / "paraview" / "view.py").read_text()
    ast.parse(text)                                                   # a Python state ParaView can load
    assert "SERIES, DIMENSION = ['fields'], 2" in text and "LOWER, UPPER = [0.0, 0.0, 0.0], [0.584, 0.584, 0.0]" in text
    if not (shutil.which("pvbatch") and shutil.which("xvfb-run")):
        pytest.skip("ParaView's pvbatch (Debian paraview) and xvfb-run are not installed: the state was not opened")
    moved = tmp_path / "moved"                                        # the folder moved: found beside view.py
    shutil.copytree(out / "paraview", moved)
    shutil.rmtree(out / "paraview")
    png = tmp_path / "view.png"
    for _ in range(3):                       # a virtual X server started on a busy machine may not answer
        r = subprocess.run(["xvfb-run", "-a", "-s", "-screen 0 1280x1024x24", "pvbatch", str(moved / "view.py")],
                           capture_output=True, text=True, timeout=180, env=dict(os.environ, DUMPFLOW_VIEW_PNG=str(png)))
        if "bad X server connection" not in r.stderr:
            break
    else:
        pytest.skip("the virtual X server (xvfb-run) did not answer three times: the state was not rendered")
    assert r.returncode == 0 and png.stat().st_size > 5000, r.stderr[-2000:]
