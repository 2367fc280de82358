"""A run folder is a unit: claimed before anything is written, held while the run writes.

* A folder that already holds a run (its ``summary.json`` or ``case.toml``) is refused
  unless the caller says ``force`` (then the old run's outputs are removed first, so the
  new run's files are never mixed with the old ones), or it is resumed.
* ``.dumpflow.lock`` holds the writer's PID for the whole run: a second ``dumpflow run``
  or ``resume`` into the same folder is refused with that PID; a lock whose process is
  gone (killed with -9) is taken over, and the temporary files it left are removed.
  Where there is a ``/proc`` (Linux) the lock also names the writer's boot and start time
  (``process_identity``), so that a process that is gone is told from one that merely
  holds its PID now: a killed writer that its parent has not reaped yet (a zombie, which
  ``kill(pid, 0)`` still finds), or, after a reboot or a long while, another process
  given the same PID.  Either had kept a folder refused, the second until the lock was
  removed by hand.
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


def _proc_stat(pid: int):
    """(state, start time in clock ticks since boot) of ``pid`` from ``/proc/PID/stat``; None
    where the process does not exist; ``("", "")`` where there is no ``/proc`` to read."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except FileNotFoundError:
        return None if Path("/proc/self/stat").exists() else ("", "")
    except OSError:
        return ("", "")
    fields = text[text.rfind(")") + 2:].split()    # after "PID (comm) ": the comm may hold spaces
    return fields[0], fields[19]                   # state (field 3), starttime (field 22)


def _boot_id() -> str:
    try:
        return Path("/proc/sys/kernel/random/boot_id").read_text().strip()
    except OSError:
        return ""


def process_identity(pid: int | None = None) -> str:
    """What the lock holds: "PID BOOT_ID START_TICKS", or "PID" alone without ``/proc``."""
    pid = os.getpid() if pid is None else pid
    stat = _proc_stat(pid)
    boot = _boot_id()
    return f"{pid} {boot} {stat[1]}" if stat and stat[1] and boot else f"{pid}"


def _alive(identity: str) -> bool:
    """Whether the process a lock names (``process_identity``) still runs: not gone, not a
    zombie, and, where the lock names its boot and start time, the same process."""
    parts = identity.split()
    pid = int(parts[0])
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass
    stat = _proc_stat(pid)
    if stat is None or stat[0] in ("Z", "X"):      # gone meanwhile, or dead and not yet reaped
        return False
    if len(parts) == 3 and stat[1]:
        return parts[1] == _boot_id() and parts[2] == stat[1]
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
                    identity = path.read_text().strip()
                    pid = int(identity.split()[0]) if identity else 0
                except (OSError, ValueError):
                    identity, pid = "", 0
                if pid and pid != os.getpid() and _alive(identity):
                    raise DumpflowError(f"--out {self.out}: another dumpflow (PID {pid}) is writing this folder; "
                                        f"wait for it or choose another --out") from None
                path.unlink(missing_ok=True)             # its process is gone: take the lock over
                continue
            except OSError as e:
                raise DumpflowError(f"--out {self.out}: cannot write there ({e.strerror})") from None
            with os.fdopen(fd, "w") as f:
                f.write(process_identity() + "\n")
            self._locked = True
            return
        raise DumpflowError(f"--out {self.out}: cannot take the folder's lock {path}")

    def _unlock(self):
        if self._locked:
            (self.out / LOCK).unlink(missing_ok=True)
            self._locked = False
