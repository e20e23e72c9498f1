"""`teastar arena`: a benchmark database in Planner Arena on loopback, loaded in headless
Chromium (Debian's ``chromium`` package), which must show our planners' names."""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import ROOT

from teastar_ompl.bench.planner_sets import load_planner_set
from teastar_ompl.bench.problems import load_problem
from teastar_ompl.bench.runner import run_bench
from teastar_ompl.cli import main

CHROMIUM = Path("/usr/bin/chromium")
MAP = "type octile\nheight 8\nwidth 8\nmap\n" + "\n".join(
    ["........"] * 3 + ["..@@@..."] + ["........"] * 4
)
PROBLEM = 'name = "arena"\nmap = "a.map"\n[cases.one]\nstart = [0.5, 0.5]\ngoal = [7.5, 7.5]\n'
PLANNERS = '[planners.TEAstar]\ntype = "TEAstar"\n[planners.GridAstar]\ntype = "GridAstar"\n'


@pytest.fixture(scope="module")
def bench_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("arena")
    (folder / "a.map").write_text(MAP + "\n")
    (folder / "p.toml").write_text(PROBLEM)
    (folder / "s.toml").write_text(PLANNERS)
    problem, planners = load_problem(folder / "p.toml"), load_planner_set(folder / "s.toml")
    outcome = run_bench(problem, planners, folder / "out", runs=2, time_limit=0.5, progress=False)
    assert outcome.db is not None
    return outcome.out


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for_port(port: int, server: subprocess.Popen, timeout: float = 90.0) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if server.poll() is not None:
            raise AssertionError(f"the server exited: {server.communicate()[1][-2000:]}")
        with socket.socket() as s:
            if s.connect_ex(("127.0.0.1", port)) == 0:
                return
        time.sleep(0.25)
    raise AssertionError(f"nothing listens on 127.0.0.1:{port} after {timeout} s")


@pytest.mark.slow  # Planner Arena's imports and Chromium: 10-25 s
def test_planner_arena_shows_our_planners(bench_dir: Path, tmp_path: Path) -> None:
    if not CHROMIUM.exists():
        pytest.skip("no /usr/bin/chromium (Debian's chromium package; .ci/run installs it)")
    pytest.importorskip("plannerarena", reason="Planner Arena is the optional extra 'arena'")
    port = free_port()
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]),
    }
    server = subprocess.Popen(
        [sys.executable, "-m", "teastar_ompl.cli", "arena", str(bench_dir), "--port", str(port)],
        cwd=ROOT,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        wait_for_port(port, server)
        # The page is a Shiny app: the planner list arrives over its websocket after load, so
        # Chromium gets virtual time to run the scripts before it dumps the DOM.
        page = subprocess.run(
            [
                str(CHROMIUM),
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--disable-quic",
                "--no-first-run",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                f"--user-data-dir={tmp_path / 'chromium'}",
                "--virtual-time-budget=20000",
                "--dump-dom",
                f"http://127.0.0.1:{port}/",
            ],
            capture_output=True,
            text=True,
            timeout=120,
        )
    finally:
        server.terminate()
        try:
            server.wait(timeout=10)
        except subprocess.TimeoutExpired:
            server.kill()
            server.wait()
        shutil.rmtree(tmp_path / "chromium", ignore_errors=True)
    dom = page.stdout
    assert "Planner Arena" in dom, page.stderr[-2000:]
    assert 'value="TEAstar"' in dom and 'value="GridAstar"' in dom, dom[-3000:]


def test_arena_without_a_database_is_one_line(capsys, tmp_path: Path) -> None:
    code = main(["arena", str(tmp_path), "--port", str(free_port())])
    _, err = capsys.readouterr()
    assert code == 2 and err.count("\n") == 1 and "no benchmark.db here" in err
    (tmp_path / "x.db").write_text("not sqlite")
    code = main(["arena", str(tmp_path / "x.db")])
    _, err = capsys.readouterr()
    assert code == 2 and "not an SQLite database" in err


def test_arena_on_a_busy_port_is_one_line(capsys, bench_dir: Path) -> None:
    pytest.importorskip("plannerarena", reason="Planner Arena is the optional extra 'arena'")
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        code = main(["arena", str(bench_dir), "--port", str(busy.getsockname()[1])])
    _, err = capsys.readouterr()
    assert code == 2 and err.count("\n") == 1 and "cannot serve on 127.0.0.1" in err
