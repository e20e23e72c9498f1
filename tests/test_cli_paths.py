"""The path-quality settings on the command line: --shorten, --bound and --planner theta in
`teastar plan` and `teastar scen`, with what `scen` reports of them."""

from __future__ import annotations

import json

import pytest
from conftest import DATA

from teastar_ompl.cli import main

SCEN = DATA / "arena2.map.scen"


def _run(capsys, *argv: object) -> tuple[int, dict]:
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    assert not err, err
    return code, json.loads(out)


def test_scen_reports_the_bound_and_the_shortening(capsys) -> None:
    _, plain = _run(capsys, "scen", SCEN, "--json", "--threads", 1)
    code, bounded = _run(capsys, "scen", SCEN, "--bound", 0.0389, "--shorten", "--json")
    assert code == 0 and bounded["solved"] == 910
    assert plain["beyond_length_bound"] > 0 and bounded["beyond_length_bound"] == 0
    assert bounded["worst_length_ratio"] <= 1.0389 * (1 + 1e-5)
    assert 0 < bounded["fell_back"] < bounded["scenarios"]
    assert bounded["mean_length_ratio"] < bounded["mean_raw_length_ratio"] <= 1.0389
    assert 0 < bounded["shorten_time_s"] < bounded["search_time_s"]
    assert "fell_back" not in plain and "shorten_time_s" not in plain


def test_scen_with_theta_and_threads(capsys) -> None:
    _, one = _run(capsys, "scen", SCEN, "--planner", "theta", "--json", "--threads", 1)
    _, two = _run(capsys, "scen", SCEN, "--planner", "theta", "--json", "--threads", 2)
    assert one["mean_length_ratio"] == two["mean_length_ratio"] <= 0.97
    assert one["worst_length_ratio"] <= 1 + 1e-5


@pytest.mark.parametrize(
    "argv",
    [
        ("--planner", "theta"),
        ("--shorten",),
        ("--bound", "0.0389", "--search", "jps"),
    ],
)
def test_plan_takes_the_path_settings(capsys, argv) -> None:
    code, out = _run(
        capsys,
        "plan",
        DATA / "arena2.map",
        "--start",
        "11.5,101.5",
        "--goal",
        "273.5,1.5",
        "--json",
        *argv,
    )
    assert code == 0 and out["solved"]
    assert out["path_length"] <= 363.92388153 * 1.0389  # the 8-connected optimum, bounded


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (("--planner", "jps", "--bound", "0.1"), "--bound does not apply to --planner jps"),
        (("--bound", "-1"), "--bound"),
        (("--bound", "0.1", "--weight", "2"), "bound needs weight 1"),
        (("--planner", "theta", "--connectivity", "4"), "connectivity"),
        (("--threads", "0"), "threads"),
    ],
)
def test_bad_path_settings_are_one_line(capsys, argv, message) -> None:
    code = main(["scen", str(SCEN), *argv])
    _, err = capsys.readouterr()
    assert code == 2 and err.count("\n") == 1 and message in err, err
