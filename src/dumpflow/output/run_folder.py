"""A run folder is a unit: claimed before anything is written, held while the run writes.

* A folder that already holds a run (its ``summary.json`` or ``case.toml``) is refused
  unless the caller says ``force`` (then the old run's outputs are removed first, so the
  new run's files are never mixed with the old ones), or it is resumed.
* ``.dumpflow.lock`` holds the writer's PID for the whole run: a second ``dumpflow run``
  or ``resume`` into the same folder is refused with that PID; a lock whose process is
  gone (killed with -9) is taken over, and the temporary files it left are removed.
"""
from __future__ import annotations

import os
import shutil
from pathlib import Path

from ..errors import DumpflowError

LOCK = ".dumpflow.lock"
OUTPUTS = ("summary.json", "timeseries.csv", "case.toml", "checkpoint.npz", "checkpoint.pkl", "history.h5",
           "particles_final.csv", "snapshots.npz", "frames.npz", "figures", "paraview", "run.log", "report.html",
           "deposit_profile.csv", "deposit_map.nc")


def holds_a_run(out: Path) -> bool:
    return (out / "summary.json").exists() or (out / "case.toml").exists()


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


class RunFolder:
    """``with RunFolder(out, force=..., resume=...):`` the folder is checked, cleared (force)
    and locked for the block; the lock is removed when the block ends, however it ends."""

    def __init__(self, out, force: bool = False, resume: bool = False):
        self.out = Path(out)
        self.force, self.resume = force, resume
        self._locked = False

    def __enter__(self):
        out = self.out
        if out.exists() and not out.is_dir():
            raise DumpflowError(f"--out {out}: exists and is not a folder")
        try:
            out.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise DumpflowError(f"--out {out}: cannot make the folder ({e.strerror})") from None
        if not os.access(out, os.W_OK | os.X_OK):
            raise DumpflowError(f"--out {out}: the folder is not writable")
        self._lock()
        # holding the lock, any temporary file here is a dead writer's (killed with -9 mid-write)
        for stale in list(out.glob(".*.tmp")) + list(out.glob("paraview/.*")):
            stale.unlink(missing_ok=True)
        try:
            if not self.resume and holds_a_run(out):
                if not self.force:
                    raise DumpflowError(f"--out {out} holds a run already (summary.json / case.toml): nothing was "
                                        f"changed; --force replaces it, dumpflow resume {out} continues it")
                for name in OUTPUTS:
                    p = out / name
                    if p.is_dir():
                        shutil.rmtree(p)
                    elif p.exists():
                        p.unlink()
        except BaseException:
            self._unlock()
            raise
        return self

    def __exit__(self, *exc):
        self._unlock()
        return False

    def _lock(self):
        path = self.out / LOCK
        for _ in range(2):
            try:
                fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            except FileExistsError:
                try:
                    pid = int(path.read_text().strip() or 0)
                except (OSError, ValueError):
                    pid = 0
                if pid and pid != os.getpid() and _alive(pid):
                    raise DumpflowError(f"--out {self.out}: another dumpflow (PID {pid}) is writing this folder; "
                                        f"wait for it or choose another --out") from None
                path.unlink(missing_ok=True)             # its process is gone: take the lock over
                continue
            except OSError as e:
                raise DumpflowError(f"--out {self.out}: cannot write there ({e.strerror})") from None
            with os.fdopen(fd, "w") as f:
                f.write(f"{os.getpid()}\n")
            self._locked = True
            return
        raise DumpflowError(f"--out {self.out}: cannot take the folder's lock {path}")

    def _unlock(self):
        if self._locked:
            (self.out / LOCK).unlink(missing_ok=True)
            self._locked = False
