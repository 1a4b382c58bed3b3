"""Progress display for long runs: simulated time, wall time, ETA and work rate.

Uses rich when the output is a terminal; otherwise prints one plain line per
update interval so that logs of batch runs stay readable.
"""

from __future__ import annotations

import sys
import time

__all__ = ["Progress"]


class Progress:
    """Report the advance of a run from ``t0`` to ``t_end`` (seconds of simulated time).

    Parameters
    ----------
    t0, t_end : float, s
        Start and end of the simulated interval.
    enabled : bool, optional (default is True)
        Print nothing when False (tests, MPI ranks other than 0).
    unit_name : str, optional (default is "particle-steps")
        Name of the work unit counted by :meth:`update`.
    min_interval : float, s, optional (default is 2.0)
        Least wall time between two plain-text lines.
    """

    def __init__(self, t0: float, t_end: float, *, enabled: bool = True,
                 unit_name: str = "particle-steps", min_interval: float = 2.0):
        self.t0, self.t_end = float(t0), float(t_end)
        self.enabled = enabled
        self.unit_name = unit_name
        self.min_interval = min_interval
        self._wall0 = time.perf_counter()
        self._last_print = -1e30
        self._rich = None
        if enabled and sys.stderr.isatty():
            try:
                from rich.progress import (BarColumn, Progress as RichProgress, TextColumn,
                                           TimeElapsedColumn, TimeRemainingColumn)
                self._rich = RichProgress(
                    TextColumn("t = {task.fields[t]:.4g} s"), BarColumn(),
                    TextColumn("{task.percentage:>5.1f} %"), TimeElapsedColumn(),
                    TextColumn("ETA"), TimeRemainingColumn(),
                    TextColumn("{task.fields[rate]}"), transient=False)
                self._task = self._rich.add_task("run", total=max(self.t_end - self.t0, 1e-300),
                                                 t=self.t0, rate="")
                self._rich.start()
            except ImportError:  # rich is a dependency, but never fail a run on a display
                self._rich = None

    def update(self, t: float, work_done: float) -> None:
        """Show simulated time ``t`` [s] and cumulative work ``work_done`` [work units]."""
        if not self.enabled:
            return
        wall = time.perf_counter() - self._wall0
        frac = min(max((t - self.t0) / max(self.t_end - self.t0, 1e-300), 0.0), 1.0)
        rate = work_done / wall if wall > 0 else 0.0
        rate_txt = f"{rate:.3g} {self.unit_name}/s"
        if self._rich is not None:
            self._rich.update(self._task, completed=t - self.t0, t=t, rate=rate_txt)
            return
        if wall - self._last_print >= self.min_interval or frac >= 1.0:
            self._last_print = wall
            eta = wall * (1 - frac) / frac if frac > 0 else float("nan")
            print(f"t = {t:.6g} s ({100 * frac:5.1f} %), wall {wall:.1f} s, ETA {eta:.1f} s, {rate_txt}",
                  file=sys.stderr, flush=True)

    def close(self) -> None:
        if self._rich is not None:
            self._rich.stop()
            self._rich = None
