"""Progress of long runs: a rich progress bar on a terminal, plain periodic
log lines (every 10 % of the stage) when the output is not a terminal."""
from __future__ import annotations

import sys
import time


class Progress:
    def __init__(self, label: str, total: float, enabled: bool | None = None):
        self.label, self.total = label, float(total)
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
        elif self.total > 0 and t / self.total >= self.next_log - 1e-9:
            el = time.perf_counter() - self.start
            frac = t / self.total
            eta = el * (1 - frac) / frac if frac > 0 else float("nan")
            print(f"[dumpflow] {self.label}: t = {t:.4f} s of {self.total:g} s ({100 * frac:.0f} %), "
                  f"wall {el:.1f} s, ETA {eta:.1f} s {info}", file=sys.stderr, flush=True)
            while self.next_log <= frac + 1e-9:
                self.next_log += 0.1

    def close(self) -> None:
        if self._bar is not None:
            self._bar.stop()
