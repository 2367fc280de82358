"""The animation: drawn frame by frame (in the figure worker while the run goes on) it is the
file drawn at once from the same frames; frames the drawing process lacks are drawn at the end;
an abandoned one leaves nothing."""
import numpy as np
import pytest

from dumpflow.case import load_case
from dumpflow.case.build import build_simulation
from dumpflow.plotting import animation, worker
from dumpflow.plotting.redraw import load_snapshots


def _frames(n=4, seed=0):
    """Frames as ``simulation.writers.take_frame`` takes them: water over a 30 x 10 grid of the
    hopper's box, 50 beads (two fixed) falling."""
    rng = np.random.default_rng(seed)
    xf, yf = np.linspace(-0.45, 0.45, 31), np.linspace(0.0, 0.3, 11)
    out = []
    for k in range(n):
        F = np.zeros((30, 10), np.float32)
        F[:, : 6 + k % 3] = 1.0
        p = np.column_stack([rng.uniform(-0.1, 0.1, 50), rng.uniform(0.05, 0.28, 50)]).astype(np.float32)
        out.append({"t": 0.02 * k, "water_fraction": F, "x_faces": xf, "y_faces": yf, "particles": p,
                    "mobile": np.arange(50) >= 2})
    return out


@pytest.mark.parametrize("fmt", ["mp4", "gif"])
def test_frame_by_frame_is_the_animation_drawn_at_once(tmp_path, fmt):
    case = load_case("hopper", [f'output.animation_format="{fmt}"'])
    frames = _frames()
    whole = animation.write_animation(tmp_path / "a" / "animation", case, frames)
    spec = animation.spec(case)
    for k, fr in enumerate(frames[:3]):
        animation.draw_frame(tmp_path / "b" / "animation", spec, k, fr)
    # the last frame comes with the finish, as the run's last one does
    parts = animation.finish(tmp_path / "b" / "animation", spec, frames, 3)
    assert whole.name == parts.name == f"animation.{fmt}"
    assert whole.read_bytes() == parts.read_bytes()
    assert sorted(p.name for p in parts.parent.iterdir()) == [parts.name]      # no temporary file left
    if fmt == "mp4":
        import imageio_ffmpeg
        assert imageio_ffmpeg.count_frames_and_secs(str(parts))[0] == 4


def test_frames_the_process_did_not_draw_are_drawn_at_the_finish(tmp_path):
    """A frame that does not follow those drawn is left (the worker broke, or a resumed run
    sends what was drawn before its checkpoint); the finish draws every frame it lacks."""
    case = load_case("hopper")
    frames, spec = _frames(), animation.spec(case)
    whole = animation.write_animation(tmp_path / "a" / "animation", case, frames).read_bytes()
    path = tmp_path / "b" / "animation"
    animation.draw_frame(path, spec, 0, frames[0])
    animation.draw_frame(path, spec, 2, frames[2])             # frame 1 never came: left
    assert animation.finish(path, spec, frames, 3).read_bytes() == whole
    # none drawn here at all (the frames went to a worker that is gone)
    assert animation.finish(tmp_path / "c" / "animation", spec, frames, 4).read_bytes() == whole
    # a run before into the same folder that never finished: frame 0 starts afresh
    animation.draw_frame(tmp_path / "d" / "animation", spec, 0, frames[1])
    for k, fr in enumerate(frames[:2]):
        animation.draw_frame(tmp_path / "d" / "animation", spec, k, fr)
    assert animation.finish(tmp_path / "d" / "animation", spec, frames, 2).read_bytes() == whole
    assert not animation._open


def test_an_abandoned_animation_leaves_no_file(tmp_path):
    case = load_case("hopper")
    frames, spec = _frames(), animation.spec(case)
    path = tmp_path / "animation"
    for k, fr in enumerate(frames[:2]):
        animation.draw_frame(path, spec, k, fr)
    assert list(tmp_path.iterdir())                            # the encoder's file, being written
    animation.drop(path, spec)
    assert not list(tmp_path.iterdir()) and not animation._open
    # the partial file of a process that is gone (a worker that broke) is removed too
    stale = tmp_path / ".animation.mp4.tmp.mp4"
    stale.write_bytes(b"partial")
    animation.drop(path, spec)
    assert not stale.exists()


def test_the_run_draws_its_frames_in_the_worker_as_they_are_taken(tmp_path):
    """With the figure worker running, every frame is handed to it during the run (none is drawn
    in the run's process), and the file is the one drawn at once from frames.npz."""
    case = load_case("hopper", ["settle.max_time=0.1", "time.end=0.06", "output.markers=0",
                                "output.paraview_interval=0", "output.snapshot_times=[]",
                                "output.contact_force_times=[]", "output.checkpoint_interval=0"])
    jobs = worker.FigureJobs()
    jobs.submit(int, "1", start_worker=True)                   # the worker, as the command starts it
    jobs.wait()
    try:
        sim = build_simulation(case, out=tmp_path / "run")
        sim.run()
        frames = load_snapshots(tmp_path / "run" / "frames.npz")
        assert len(frames) == 4 and sim.writer("animation").sent == 4
        drawn = (tmp_path / "run" / "figures" / "animation.mp4").read_bytes()
        assert drawn == animation.write_animation(tmp_path / "once" / "animation", case, frames).read_bytes()
    finally:
        worker.stop()


@pytest.mark.parametrize("status", ["completed", "failed"])
def test_the_writer_hands_each_frame_over_and_saves_or_drops_at_the_end(tmp_path, monkeypatch, status):
    """``AnimationWriter`` with a stand-in for the worker (a thread of this process): each frame
    handed over as it is taken; a completed run's file is the one drawn at once, a failed run's
    leaves nothing."""
    from concurrent.futures import ThreadPoolExecutor
    from types import SimpleNamespace
    from dumpflow.simulation.writers import AnimationWriter
    case = load_case("hopper")
    frames = _frames()
    pool = ThreadPoolExecutor(max_workers=1)
    monkeypatch.setattr(worker, "_executor", lambda start: pool)
    taken = []
    sim = SimpleNamespace(out=tmp_path, status="running", step_wall_time=0.0,
                          writer=lambda name: SimpleNamespace(records=lambda: taken) if name == "frames" else None)
    w = AnimationWriter(case, [0.02 * k for k in range(1, len(frames))])
    for k, fr in enumerate(frames):
        taken.append(fr)
        (w.start if k == 0 else w.write)(sim)
        assert w.sent == k + 1
    sim.status = status
    w.finish(sim)
    w.close(sim)
    pool.shutdown()
    files = sorted(p.name for p in (tmp_path / "figures").iterdir())
    if status == "completed":
        once = animation.write_animation(tmp_path / "once" / "animation", case, frames)
        assert files == ["animation.mp4"] and (tmp_path / "figures" / "animation.mp4").read_bytes() == once.read_bytes()
    else:
        assert files == [] and not animation._open
