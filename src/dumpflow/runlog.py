"""``DIR/run.log``: everything a run prints, each line with the time it was printed.

The command's standard output and error are teed, line by line, into the logger
``dumpflow.run`` (Python ``logging``).  Until the run folder is claimed (a folder holding
another run is refused and must stay byte-identical) the lines wait in memory; once it
is, they are written to ``run.log`` and every later line is appended as it comes
(``resume`` appends to the run's log).  A progress bar drawn on a terminal is not teed
(its redraws are escape codes); the progress goes to the log as a line every 10 % instead
(``note``), so a log written from a terminal says what one written from a pipe says.
"""
from __future__ import annotations

import contextlib
import io
import logging
import logging.handlers
import sys

LOG = logging.getLogger("dumpflow.run")
LOG.propagate = False
LOG.setLevel(logging.INFO)
_FORMAT = logging.Formatter("%(asctime)s.%(msecs)03d  %(message)s", "%Y-%m-%d %H:%M:%S")


class _Tee(io.TextIOBase):
    """A text stream that writes through to ``stream`` and logs each complete line."""

    def __init__(self, stream, tag: str):
        self.stream, self.tag, self.part = stream, tag, ""

    def write(self, text: str) -> int:
        n = self.stream.write(text)
        if "\x1b[" in text or "\r" in text:          # a terminal's redraws, not lines
            return n
        self.part += text
        *lines, self.part = self.part.split("\n")
        for line in lines:
            LOG.info(self.tag + line)
        return n

    def flush(self) -> None:
        self.stream.flush()

    def isatty(self) -> bool:
        return self.stream.isatty()

    def fileno(self) -> int:
        return self.stream.fileno()

    @property
    def encoding(self):
        return getattr(self.stream, "encoding", "utf-8")


_memory: logging.handlers.MemoryHandler | None = None
_file: logging.Handler | None = None


@contextlib.contextmanager
def teed():
    """Tee stdout and stderr into the run's log for the block (lines kept until ``attach``)."""
    global _memory, _file
    _memory = logging.handlers.MemoryHandler(capacity=1_000_000, flushLevel=logging.CRITICAL + 1)
    LOG.addHandler(_memory)
    out, err = sys.stdout, sys.stderr
    sys.stdout, sys.stderr = _Tee(out, ""), _Tee(err, "")
    try:
        yield
    finally:
        sys.stdout, sys.stderr = out, err
        for h in (_memory, _file):
            if h is not None:
                LOG.removeHandler(h)
                h.close()
        _memory = _file = None


def attach(path, append: bool = False) -> None:
    """From now on the log is ``path`` (the folder is ours): what waited is written first."""
    global _memory, _file
    if _memory is None or _file is not None:
        return                                   # not teeing (the API, a sweep member), or attached
    _file = logging.FileHandler(path, mode="a" if append else "w", encoding="utf-8")
    _file.setFormatter(_FORMAT)
    _memory.setTarget(_file)
    _memory.flush()
    LOG.removeHandler(_memory)
    _memory.close()
    _memory = None
    LOG.addHandler(_file)


def note(text: str) -> None:
    """A line for the log only (the progress of a run drawn as a bar on the terminal)."""
    LOG.info(text)
