"""The settled bed, kept (``simulation.settled``): a run that pours in the bed an earlier run
settled is that run to the bit; the key changes with what the settle stage depends on (the
particles, the laws, the stage) and with nothing else (the water, the end time); a kept file
that cannot serve is said so, settled again and replaced."""
import json

import numpy as np
import pytest

import dumpflow
from dumpflow.case import load_case
from dumpflow.case.build import build_simulation
from dumpflow.output import checkpoint
from dumpflow.simulation import settled

# 200 beads in the hopper, released into the empty tank: a settle stage of ~0.5 s in ~0.5 s
SMALL = ["particles.count=200", "time.end=0.05", "time.output_interval=0.01", "output.figures=false"]


@pytest.fixture
def store(tmp_path, monkeypatch):
    """The kept beds in a folder of this test's own (the kernels' cache stays where it is:
    its folder was fixed when dumpflow was imported)."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    return tmp_path / "cache" / "dumpflow" / "settled"


def _run(tmp_path, name, *extra):
    out = tmp_path / name
    s = dumpflow.run("hopper-dem", out=out, overrides=SMALL + list(extra))
    return s, (out / "particles_final.csv").read_bytes(), (out / "timeseries.csv").read_bytes()


def test_a_kept_bed_gives_the_run_that_settles_to_the_bit(tmp_path, store):
    s1, p1, t1 = _run(tmp_path, "first")
    assert s1["settle"]["reused"] is False and s1["settle"]["at_rest"]
    kept = list(store.glob("*.npz"))
    assert len(kept) == 1
    s2, p2, t2 = _run(tmp_path, "second")
    assert s2["settle"]["reused"] is True
    assert p2 == p1 and t2 == t1                              # the same bed, so the same run after it
    own = ("reused", "wall_time_s")                            # what this run did, and how long it took
    assert {k: v for k, v in s2["settle"].items() if k not in own} == \
        {k: v for k, v in s1["settle"].items() if k not in own}
    assert s2["dem_steps"] == s1["dem_steps"]
    # settle.reuse = false settles again (the same bed: the stage is deterministic) and keeps nothing new
    before = kept[0].stat().st_mtime_ns
    s3, p3, t3 = _run(tmp_path, "again", "settle.reuse=false")
    assert s3["settle"]["reused"] is False and p3 == p1 and t3 == t1
    assert list(store.glob("*.npz")) == kept and kept[0].stat().st_mtime_ns == before


def _key(*overrides):
    sim = build_simulation(load_case("hopper", ["output.markers=0", *overrides]), None, progress=False)
    return settled.bed_key(sim.dem, sim.settle_stage)


def test_the_key_follows_what_the_settle_stage_depends_on_and_nothing_else():
    base = _key()
    assert base == _key()                                     # built twice: the same key
    # the water, the drag, the end time and the outputs do not reach the settle stage
    for other in (["fluid.water.0.level=0.13"], ["coupling.drag.type=ergun-wen-yu"], ["time.end=0.5"],
                  ["output.paraview_interval=0.05"]):
        assert _key(*other) == base, other
    # the particles, their laws, the walls and the stage do
    friction = 'dem.contact={type="linear", k_n=254.35, k_s=97.82, c_n=0.46, c_s=0.28, friction=0.3}'
    for other in (["particles.insertion.seed=2"], ["particles.density=2600.0"], [friction], ["dem.skin=0.001"],
                  ["settle.kinetic_energy_ratio=1e-5"], ["walls.1.a=[-0.11, 0.3, 0.0]"]):
        assert _key(*other) != base, other


def test_a_damaged_kept_bed_is_said_so_settled_again_and_replaced(tmp_path, store, capfd):
    s1, p1, _ = _run(tmp_path, "first")
    (kept,) = store.glob("*.npz")
    good = kept.read_bytes()
    # the arrays changed behind the checksum's back: the file is refused
    with np.load(kept) as z:
        raw = {k: z[k].copy() for k in z.files}
    manifest = json.loads(bytes(raw["manifest"]).decode())
    name, group, offset, _ = next(e for e in manifest["arrays"] if e[0].endswith("particles.pos"))
    raw[f"g{group}"][offset] += 1e-3                  # the first particle's x
    np.savez(kept.with_suffix(""), **raw)             # writes kept (np.savez adds .npz)
    capfd.readouterr()
    s2, p2, _ = _run(tmp_path, "second")
    err = capfd.readouterr().err
    assert "cannot be used" in err and str(kept) in err and "settling again" in err
    assert s2["settle"]["reused"] is False and p2 == p1
    assert kept.read_bytes() == good                          # replaced by the bed settled again
    # not a checkpoint at all
    kept.write_bytes(b"not an npz")
    s3, p3, _ = _run(tmp_path, "third")
    assert s3["settle"]["reused"] is False and p3 == p1 and "cannot be used" in capfd.readouterr().err


def test_only_the_most_recently_used_beds_are_kept(tmp_path):
    import os
    for i in range(5):
        f = tmp_path / f"{i}.npz"
        f.write_bytes(b"x")
        os.utime(f, (1000 + i, 1000 + i))
    settled._prune(tmp_path, keep=3)
    assert sorted(p.name for p in tmp_path.glob("*.npz")) == ["2.npz", "3.npz", "4.npz"]
    (tmp_path / "4.npz").write_bytes(b"x" * 10)                # the newest: kept whatever its size
    os.utime(tmp_path / "4.npz", (1004, 1004))
    settled._prune(tmp_path, keep=3, max_bytes=11)             # 4 (10 bytes) and 3 (1) fit, 2 does not
    assert sorted(p.name for p in tmp_path.glob("*.npz")) == ["3.npz", "4.npz"]
    settled._prune(tmp_path, keep=3, max_bytes=1)
    assert sorted(p.name for p in tmp_path.glob("*.npz")) == ["4.npz"]
