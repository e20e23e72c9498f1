"""Errors the package raises for bad input; the CLI turns them into one line and exit code 2."""

from __future__ import annotations


class TeastarError(ValueError):
    """Bad input: a file, map, scenario, query or setting that cannot be used.

    The message is one line naming the problem (and the file, where there is one).
    """


class MapError(TeastarError):
    """A map file or array that cannot be read as a grid map."""


class ScenarioError(TeastarError):
    """A Moving AI ``.scen`` file that cannot be read, or that does not fit its map."""


class BenchFileError(TeastarError):
    """A problem file or a planner-set file (TOML) that cannot be used."""


class QueryError(TeastarError):
    """A start or goal that is outside the map, on an obstacle or in unknown space."""


class SettingError(TeastarError):
    """A setting or option with a value out of its range, of the wrong type, or unknown.

    ``setting`` names the setting when one is to blame, so that a front end can say it its
    own way (the ``teastar`` command: as the option's flag).
    """

    def __init__(self, message: str = "", setting: str | None = None) -> None:
        super().__init__(message)
        self.setting = setting


__all__ = [
    "BenchFileError",
    "MapError",
    "QueryError",
    "ScenarioError",
    "SettingError",
    "TeastarError",
]
