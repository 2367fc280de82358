"""When writers write: exact instants of simulated time.

Every instant is made by the same rounding (to 1e-12 s, so that 3 x 0.05 is the 0.15 of a run
that ends there: a 2e-17 s difference in the last step broke bitwise resume), so that the run
loop matches an instant to a writer by equality, not by a tolerance.
"""
from __future__ import annotations


def instant(t: float) -> float:
    return round(float(t), 12)


def every(interval: float, end: float, start: bool = False, last_at_end: bool = False) -> tuple:
    """k * interval for k = 1 .. round(end / interval), none past ``end`` (and the last one
    ``end`` itself with ``last_at_end``: the time series always ends with the run), and 0 with
    ``start``; none for an interval of 0."""
    if interval <= 0:
        return (0.0,) if start else ()
    n = int(round(end / interval))          # an interval past half the run: none (but the series' end)
    if last_at_end:
        n = max(1, n)
    times = [min(instant(k * interval), end) for k in range(1, n + 1)]
    if last_at_end:
        times[-1] = end
    return ((0.0,) if start else ()) + tuple(times)


def listed(times, end: float) -> tuple:
    """The listed times within (0, end], sorted."""
    return tuple(sorted({instant(t) for t in times if 0 < t <= end}))


def first_at_or_after(targets: tuple, interval: float, t0: float) -> tuple:
    """The instants of ``targets`` at which a writer due every ``interval`` (counted from
    ``t0``) writes: the first target at or after each due time (the checkpoints: at a time the
    run stops at anyway, so that they do not change its steps)."""
    if interval <= 0:
        return ()
    out, due = [], (int(t0 / interval + 1e-9) + 1) * interval
    for t in targets:
        if t <= t0 + 1e-12:
            continue
        if t >= due - 1e-12:
            out.append(t)
            due += interval
    return tuple(out)
