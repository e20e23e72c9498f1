"""Figures to files, in the format their extension names, written aside and renamed over
the target."""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

from matplotlib.backend_bases import FigureCanvasBase
from matplotlib.figure import Figure

from teastar_ompl.files import write_atomically


def figure_format(path: str | Path) -> str:
    """The picture format of ``path`` by its extension (``png`` when it has none).

    Raises:
        ValueError: an extension matplotlib writes no format for.
    """
    ext = Path(path).suffix.lower().lstrip(".")
    if not ext:
        return "png"
    formats = FigureCanvasBase.get_supported_filetypes()
    if ext not in formats:
        raise ValueError(
            f"{path}: no picture format for {Path(path).suffix!r}; use one of "
            + ", ".join("." + f for f in sorted(formats))
        )
    return ext


def save_figure(fig: Figure, out: str | Path, *, dpi: float = 110) -> Path:
    """Write ``fig`` to ``out`` in the format of its extension (`figure_format`) on a white
    background (JPEG has no transparency); folders are made as needed, and the file is
    written aside, then renamed over ``out``.

    The picture is drawn in memory and then written: matplotlib's PDF writer, when a write
    fails (a full disk), fails again as it closes and raises an AttributeError that hides the
    OSError; our own write raises the OSError, which names the file."""
    fmt = figure_format(out)
    extra: dict[str, Any] = {"pil_kwargs": {"quality": 90}} if fmt in ("jpg", "jpeg") else {}

    def write(tmp: Path) -> None:
        picture = io.BytesIO()
        fig.savefig(
            picture,
            format=fmt,
            dpi=dpi,
            bbox_inches="tight",
            facecolor="white",
            edgecolor="white",
            transparent=False,
            **extra,
        )
        tmp.write_bytes(picture.getbuffer())

    return write_atomically(out, write)


__all__ = [
    "figure_format",
    "save_figure",
]
