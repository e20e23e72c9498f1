"""`teastar arena`: a benchmark database in Planner Arena on loopback, loaded in headless
Chromium (Debian's ``chromium`` package), which must show our planners' names."""

from __future__ import annotations

import base64
import contextlib
import http.client
import json
import os
import shutil
import socket
import sqlite3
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
    server = serve_arena(bench_dir, port)
    try:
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
        err = stop(server)
        shutil.rmtree(tmp_path / "chromium", ignore_errors=True)
    dom = page.stdout
    assert "Planner Arena" in dom, page.stderr[-2000:]
    assert 'value="TEAstar"' in dom and 'value="GridAstar"' in dom, dom[-3000:]
    assert "deprecated" not in err, err[-2000:]  # the page's session ran, without noise


def serve_arena(bench_dir: Path, port: int) -> subprocess.Popen:
    """``teastar arena`` in a process of its own, listening on ``port``."""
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
    wait_for_port(port, server)
    return server


def stop(server: subprocess.Popen) -> str:
    """Stop the server; its stderr."""
    server.terminate()
    try:
        _, err = server.communicate(timeout=10)
    except subprocess.TimeoutExpired:
        server.kill()
        _, err = server.communicate()
    return err


def get(port: int, host: str, headers: dict[str, str] | None = None) -> tuple[int, bytes]:
    """GET / with this ``Host`` header (http.client would send its own)."""
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
    try:
        conn.putrequest("GET", "/", skip_host=True)
        conn.putheader("Host", host)
        for name, value in (headers or {}).items():
            conn.putheader(name, value)
        conn.endheaders()
        response = conn.getresponse()
        return response.status, response.read()
    finally:
        conn.close()


def upgrade(port: int, host: str, origin: str | None) -> tuple[int, socket.socket]:
    """A WebSocket upgrade of Shiny's ``/websocket/``; the status and the open socket."""
    sock = socket.create_connection(("127.0.0.1", port), timeout=30)
    lines = [
        "GET /websocket/ HTTP/1.1",
        f"Host: {host}",
        "Upgrade: websocket",
        "Connection: Upgrade",
        f"Sec-WebSocket-Key: {base64.b64encode(os.urandom(16)).decode()}",
        "Sec-WebSocket-Version: 13",
    ]
    if origin is not None:
        lines.append(f"Origin: {origin}")
    sock.sendall(("\r\n".join(lines) + "\r\n\r\n").encode())
    head = b""
    while b"\r\n\r\n" not in head:
        chunk = sock.recv(4096)
        if not chunk:
            break
        head += chunk
    return int(head.split(b" ", 2)[1]), sock


def send_text(sock: socket.socket, text: str) -> None:
    """One masked WebSocket text frame (a client's frames are masked)."""
    data, mask = text.encode(), os.urandom(4)
    assert len(data) < 126
    sock.sendall(
        bytes([0x81, 0x80 | len(data)]) + mask + bytes(b ^ mask[i % 4] for i, b in enumerate(data))
    )


@pytest.fixture(scope="module")
def served(bench_dir: Path):
    """A served arena's port and process."""
    pytest.importorskip("plannerarena", reason="Planner Arena is the optional extra 'arena'")
    port = free_port()
    server = serve_arena(bench_dir, port)
    yield port, server
    if server.poll() is None:
        stop(server)


@pytest.mark.parametrize("host", ["127.0.0.1:{port}", "localhost:{port}", "LOCALHOST:{port}"])
def test_arena_serves_its_page_on_loopback_names(served, host: str) -> None:
    port, _ = served
    status, body = get(port, host.format(port=port))
    assert status == 200 and b"Planner Arena" in body


@pytest.mark.parametrize(
    "host",
    ["evil.example", "evil.example:{port}", "127.0.0.1", "127.0.0.1:1", "localhost.evil:{port}"],
)
def test_arena_refuses_a_foreign_host(served, host: str) -> None:
    port, _ = served
    status, body = get(port, host.format(port=port))
    assert status == 403 and b"<html" not in body.lower()


def test_arena_refuses_a_cross_site_request(served) -> None:
    port, _ = served
    status, _ = get(port, f"127.0.0.1:{port}", {"Origin": "http://evil.example"})
    assert status == 403
    assert get(port, f"127.0.0.1:{port}", {"Origin": f"http://127.0.0.1:{port}"})[0] == 200


@pytest.mark.parametrize(
    "origin",
    ["http://evil.example", "null", None, "http://localhost:{port}", "https://127.0.0.1:{port}"],
)
def test_arena_refuses_a_websocket_from_another_origin(served, origin: str | None) -> None:
    port, _ = served
    status, sock = upgrade(port, f"127.0.0.1:{port}", origin and origin.format(port=port))
    sock.close()
    assert status in (400, 403)


def test_arena_session_from_its_own_page_has_no_deprecation_noise(bench_dir: Path) -> None:
    """A Shiny session opened as the page opens it (same origin, then ``init``) runs the
    app's server function, where plannerarena's download handlers warn; the server's stderr
    holds none of it."""
    pytest.importorskip("plannerarena", reason="Planner Arena is the optional extra 'arena'")
    port = free_port()
    server = serve_arena(bench_dir, port)
    try:
        status, sock = upgrade(port, f"127.0.0.1:{port}", f"http://127.0.0.1:{port}")
        assert status == 101
        with sock:
            send_text(sock, json.dumps({"method": "init", "data": {}}))
            received = b""
            deadline = time.monotonic() + 60
            while b"values" not in received and time.monotonic() < deadline:
                chunk = sock.recv(65536)
                if not chunk:
                    break
                received += chunk
        assert b"values" in received, received[-500:]  # the session's first outputs
    finally:
        err = stop(server)
    assert "deprecated" not in err, err[-2000:]


def test_arena_refuses_a_database_that_is_not_a_benchmark(capsys, tmp_path: Path) -> None:
    other = tmp_path / "other.db"
    with contextlib.closing(sqlite3.connect(other)) as conn:
        conn.execute("CREATE TABLE runs (id INTEGER)")
        conn.commit()
    code = main(["arena", str(other), "--port", str(free_port())])
    _, err = capsys.readouterr()
    assert code == 2 and err.count("\n") == 1
    assert "not a benchmark database (no experiments, plannerConfigs tables" in err
    broken = tmp_path / "broken.db"
    broken.write_bytes(b"SQLite format 3\x00" + b"\xff" * 200)
    code = main(["arena", str(broken), "--port", str(free_port())])
    _, err = capsys.readouterr()
    assert code == 2 and err.count("\n") == 1 and "not a readable benchmark database" in err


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
