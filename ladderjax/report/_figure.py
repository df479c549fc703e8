"""Matplotlib figures without pyplot: each figure gets its own Agg canvas, so reports render the
same headless, in a notebook or in a test, and never touch pyplot's global state.

matplotlib is an optional dependency (the ``notebook`` extra); it is imported only here, when a
figure is made.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from matplotlib.figure import Figure


def new_figure(width_in: float, height_in: float) -> Figure:
    """A figure of the given size (inches) with constrained layout on an Agg canvas.

    Raises:
        ImportError: matplotlib is not installed.
    """
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError as e:  # pragma: no cover - depends on the install
        raise ImportError(
            "ladderjax.report draws with matplotlib: pip install 'ladderjax[notebook]'"
        ) from e
    fig = Figure(figsize=(width_in, height_in), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def save_figure(fig: Figure, path: str | Path, dpi: int) -> Path:
    """Write ``fig`` as PNG to ``path`` (its folder is created) and return the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi, format="png")
    return path
