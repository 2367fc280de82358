"""Progress of long runs: a rich progress bar on a terminal, plain periodic
log lines (every 10 % of the stage) when the output is not a terminal."""
from __future__ import annotations

import sys
import time


class Progress:
    """``label`` from ``start_t`` (a resumed run: its checkpoint's time) to ``total`` [s]; the
    percentage and the ETA count from ``start_t``, never past 100 % or below zero."""

    def __init__(self, label: str, total: float, enabled: bool | None = None, start_t: float = 0.0):
        self.label, self.total, self.t0 = label, float(total), float(start_t)
        self.enabled = True if enabled is None else enabled
        self.tty = self.enabled and sys.stderr.isatty()
        self.start = time.perf_counter()
        self.next_log = 0.1
        self._bar = None
        if self.tty:
            from rich.progress import BarColumn, Progress as RichProgress, TextColumn, TimeRemainingColumn
            self._bar = RichProgress(TextColumn("{task.description}"), BarColumn(),
                                     TextColumn("t = {task.completed:.3f} / {task.total:.3f} s"),
                                     TextColumn("{task.fields[info]}"), TimeRemainingColumn(),
                                     transient=False)
            self._task = self._bar.add_task(label, total=self.total, info="")
            self._bar.start()

    def update(self, t: float, info: str = "") -> None:
        if not self.enabled:
            return
        if self._bar is not None:
            self._bar.update(self._task, completed=min(t, self.total), info=info)
        frac = self.fraction(t)
        if self.total > self.t0 and frac >= self.next_log - 1e-9:
            el = time.perf_counter() - self.start
            eta = max(el * (1 - frac) / frac, 0.0) if frac > 0 else float("nan")
            line = (f"[dumpflow] {self.label}: t = {t:.4f} s of {self.total:g} s ({100 * frac:.0f} %), "
                    f"wall {el:.1f} s, ETA {eta:.1f} s; {info}")
            if self._bar is not None:            # the bar shows it; the run's log gets the line
                from .runlog import note
                note(line)
            else:
                print(line, file=sys.stderr, flush=True)
            while self.next_log <= frac + 1e-9:
                self.next_log += 0.1

    def fraction(self, t: float) -> float:
        """How much of this stage is done, 0..1, counted from its start."""
        span = self.total - self.t0
        return min(max((t - self.t0) / span, 0.0), 1.0) if span > 0 else 1.0

    def close(self, message: str = "") -> None:
        """The end of the stage, with what it ended on (``settled at 0.61 s``) when there is one."""
        if self._bar is not None:
            self._bar.stop()
        if message and self.enabled:
            print(f"[dumpflow] {self.label}: {message}", file=sys.stderr, flush=True)
