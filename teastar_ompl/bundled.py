"""Where the bundled map/problem files (``maps/``) and planner sets (``planners/``) live.

In a source checkout they are the repository's folders; an installed wheel carries them as
the packages ``teastar_ompl.bundled_maps`` and ``teastar_ompl.bundled_planners``.
"""

from __future__ import annotations

from pathlib import Path

KINDS = ("maps", "planners")


def bundled_dir(kind: str) -> Path:
    """The folder of bundled ``maps`` or ``planners``."""
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {KINDS}, got {kind!r}")
    here = Path(__file__).resolve().parent
    installed = here / f"bundled_{kind}"
    return installed if installed.is_dir() else here.parent / kind


def bundled_names(kind: str, suffix: str = ".toml") -> list[str]:
    """The names of the bundled files of ``kind`` with ``suffix``, sorted: the problems
    (``maps``) or the planner sets (``planners``)."""
    return sorted(p.name.removesuffix(suffix) for p in bundled_dir(kind).glob(f"*{suffix}"))


def resolve(name: str | Path, kind: str, suffix: str = ".toml") -> Path:
    """``name`` as given when it is a file or has a folder part; otherwise the bundled file of
    that name (with or without ``suffix``); otherwise ``name`` unchanged, for the caller to
    report missing. (A folder called ``paper`` where you stand does not hide the bundled
    ``paper`` set.)"""
    path = Path(name)
    if path.is_file() or path.parent != Path("."):
        return path
    folder = bundled_dir(kind)
    for candidate in (folder / path.name, folder / f"{path.name}{suffix}"):
        if candidate.is_file():
            return candidate
    return path


__all__ = [
    "KINDS",
    "bundled_dir",
    "bundled_names",
    "resolve",
]
