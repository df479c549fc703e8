"""Progress of a sweep: what the driver reports after each chunk, and a bar that shows it.

The driver (:mod:`ladderjax.sweep.driver`) calls a callback with a :class:`SweepProgress`;
:class:`ProgressBar` is such a callback for the command line: one redrawn line on a terminal, a
plain line per report otherwise (logs, CI).
"""

from __future__ import annotations

import math
import sys
from typing import NamedTuple, TextIO


class SweepProgress(NamedTuple):
    """Where a sweep stands.

    Attributes:
        done: Problems with committed rows (this run and earlier ones).
        total: Problems in the sweep.
        resumed: Problems already done when this run started.
        elapsed_s: Wall time of this run so far.
        chunk_size: Problems per chunk now (halved after an out-of-memory error).
        last: What just happened, one line (e.g. the last chunk's outcome).
    """

    done: int
    total: int
    resumed: int
    elapsed_s: float
    chunk_size: int
    last: str = ""


def eta_s(p: SweepProgress) -> float:
    """Seconds left at this run's rate so far (NaN before its first chunk finishes)."""
    new = p.done - p.resumed
    if new <= 0:
        return math.nan if p.done < p.total else 0.0
    return p.elapsed_s / new * (p.total - p.done)


def format_duration(seconds: float) -> str:
    """``"1:05:03"`` / ``"4:09"``; ``"?"`` when unknown."""
    if not math.isfinite(seconds):
        return "?"
    s = round(seconds)
    h, rest = divmod(s, 3600)
    m, s = divmod(rest, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m}:{s:02d}"


def format_progress(p: SweepProgress, width: int = 24) -> str:
    """One line: bar, done/total, percent, elapsed and ETA, then ``last``."""
    frac = p.done / p.total if p.total else 1.0
    filled = round(width * frac)
    bar = "#" * filled + "-" * (width - filled)
    line = (
        f"[{bar}] {p.done}/{p.total} problems {100 * frac:3.0f}%  "
        f"elapsed {format_duration(p.elapsed_s)}  ETA {format_duration(eta_s(p))}"
    )
    return f"{line}  {p.last}" if p.last else line


class ProgressBar:
    """A progress callback printing to ``stream`` (default ``sys.stderr``).

    On a terminal it redraws one line; otherwise it prints one plain line per report.
    """

    def __init__(self, stream: TextIO | None = None, tty: bool | None = None) -> None:
        self.stream = sys.stderr if stream is None else stream
        self.tty = self.stream.isatty() if tty is None else tty
        self._open = False

    def __call__(self, p: SweepProgress) -> None:
        line = format_progress(p)
        if self.tty:
            self.stream.write(f"\r\033[K{line}")
            self._open = True
            if p.done >= p.total:
                self.close()
        else:
            self.stream.write(line + "\n")
        self.stream.flush()

    def close(self) -> None:
        """End the redrawn line (a no-op when nothing is open)."""
        if self._open:
            self.stream.write("\n")
            self.stream.flush()
            self._open = False
