"""The compiled kernels' cache is keyed by the package's sources (``_numba``): Numba checks only
a kernel's own file, and a kernel whose callee in another file changed kept running the old
callee (measured: the 3D hopper's DEM 7.1 s from such a cache, 5.1 s compiled afresh)."""
import os
import subprocess
import sys
from pathlib import Path

import dumpflow
from dumpflow._numba import source_stamp


def test_the_stamp_changes_with_any_source_file(tmp_path):
    root = tmp_path / "pkg"
    (root / "sub").mkdir(parents=True)
    (root / "a.py").write_text("x = 1\n")
    (root / "sub" / "b.py").write_text("y = 2\n")
    (root / "notes.txt").write_text("not a source")
    s0 = source_stamp(root)
    assert source_stamp(root) == s0
    (root / "notes.txt").write_text("still not a source")
    assert source_stamp(root) == s0
    (root / "sub" / "b.py").write_text("y = 3\n")
    s1 = source_stamp(root)
    assert s1 != s0
    (root / "sub" / "b.py").rename(root / "b.py")           # the same contents under another name
    assert source_stamp(root) not in (s0, s1)


def test_the_kernels_are_cached_in_the_folder_of_these_sources(tmp_path):
    stamp = source_stamp(Path(dumpflow.__file__).resolve().parent)
    # a process of its own, with a cache home of its own: the folder is made there, named by the stamp,
    # and a user's NUMBA_CACHE_DIR is respected
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["XDG_CACHE_HOME"] = str(tmp_path / "cache")
    code = "import dumpflow._numba as n, numba; print(numba.config.CACHE_DIR)"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True).stdout
    assert out.strip() == str(tmp_path / "cache" / "dumpflow" / f"numba-{stamp}")
    assert (tmp_path / "cache" / "dumpflow" / f"numba-{stamp}").is_dir()
    env["NUMBA_CACHE_DIR"] = str(tmp_path / "mine")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True).stdout
    assert out.strip() == str(tmp_path / "mine")


def test_a_second_copy_of_the_same_sources_loads_the_kernels_the_first_compiled(tmp_path):
    """The same sources in two folders (``pip install .`` then ``pip install -e .``, as CI does) share
    their compiled kernels (``_numba.PackageCacheLocator``): Numba alone named a kernel's cache by its
    file's absolute folder and compiled everything again for the second copy."""
    import shutil
    src = Path(dumpflow.__file__).resolve().parent
    for name in ("a", "b"):
        shutil.copytree(src, tmp_path / name / "dumpflow", ignore=shutil.ignore_patterns("__pycache__"))
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "PYTHONPATH")}
    env["XDG_CACHE_HOME"] = str(tmp_path / "cache")
    code = ("import numpy as np, dumpflow; from dumpflow.case.build import _closest_gap as f; "
            "x = np.zeros((2, 3)); x[1, 0] = 1.0; r = np.full(2, 0.1); print(f(x, r, x, r)[0]); "
            "print(dumpflow.__file__); print(sum(f.stats.cache_hits.values()), sum(f.stats.cache_misses.values()))")
    seen = []
    for name in ("a", "b"):
        env["PYTHONPATH"] = str(tmp_path / name)
        out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True,
                             cwd=tmp_path).stdout.split()
        assert out[1] == str(tmp_path / name / "dumpflow" / "__init__.py")      # that copy ran
        seen.append((float(out[0]), int(out[2]), int(out[3])))
    assert seen[0][1:] == (0, 1)              # the first copy compiled the kernel
    assert seen[1][1:] == (1, 0)              # the second loaded it: no compile
    assert seen[0][0] == seen[1][0] == -0.2   # the same result (a sphere against itself: a gap of -2 r)
