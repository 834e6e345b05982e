"""kinfk.view.viewer's server against requests meant for another host, its --port, and what close() frees.

Every test starts and stops its own server and talks to 127.0.0.1 only, with raw HTTP (http.client
or a socket), so the Host header says what the test wants: a DNS-rebinding page (``evil.example``
resolving to 127.0.0.1) reaches the socket but its browser sends ``Host: evil.example:PORT``.
"""

from __future__ import annotations

import http.client
import os
import signal
import socket
import subprocess
import threading
import time
from collections.abc import Iterator
from urllib.parse import urlparse

import numpy as np
import psutil
import pytest

import kinfk
from kinfk.cli import main
from kinfk.errors import ArgumentError
from kinfk.view import Viewer
from kinfk.view.server import REFUSED_HOST, host_allowed

from conftest import ROBOTS, one_line, serve_view

UR5 = ROBOTS / "ur5.urdf"
TIMEOUT_S = 10  # for a socket answer or a process to end; a time-out is a failure, never a pass
RELEASE_S = 2.0  # ZeroMQ closes its sockets in its own I/O thread, a little after close() returns
FD_SLACK = 3  # fds allowed to differ after ten open/close cycles (a leak of one per cycle is 10)
WS_UPGRADE = (
    "Upgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n"
)


@pytest.fixture(scope="module")
def ur5() -> kinfk.Robot:
    return kinfk.load(UR5)


@pytest.fixture
def viewer(ur5: kinfk.Robot) -> Iterator[Viewer]:
    with Viewer(ur5) as opened:
        opened.update(np.zeros(ur5.dof))
        yield opened


def port_of(viewer: Viewer) -> int:
    port = urlparse(viewer.url).port
    assert port is not None, viewer.url
    return port


def get(port: int, host: str | None, path: str = "/static/", method: str = "GET") -> tuple[int, str]:
    """Status and body of one request to 127.0.0.1:``port`` with ``Host: host`` (None: no Host header)."""
    connection = http.client.HTTPConnection("127.0.0.1", port, timeout=TIMEOUT_S)
    try:
        connection.putrequest(method, path, skip_host=True, skip_accept_encoding=True)
        if host is not None:
            connection.putheader("Host", host)
        connection.endheaders()
        response = connection.getresponse()
        return response.status, response.read().decode()
    finally:
        connection.close()


def upgrade(port: int, host: str, extra: str = "") -> bytes:
    """The status line the server answers a websocket upgrade of ``/`` with ``Host: host`` to."""
    with socket.create_connection(("127.0.0.1", port), timeout=TIMEOUT_S) as client:
        client.sendall(f"GET / HTTP/1.1\r\nHost: {host}\r\n{WS_UPGRADE}{extra}\r\n".encode())
        reply = b""
        while b"\r\n" not in reply and (chunk := client.recv(256)):
            reply += chunk
    return reply.split(b"\r\n", 1)[0]


def listening_ports(process: psutil.Process) -> set[tuple[str, int]]:
    return {(c.laddr.ip, c.laddr.port) for c in process.net_connections(kind="inet") if c.status == psutil.CONN_LISTEN}


# --- the Host header -----------------------------------------------------------------------------
@pytest.mark.parametrize("host", ["127.0.0.1:{port}", "localhost:{port}", "LocalHost:{port}", "[::1]:{port}"])
def test_page_is_served_to_a_loopback_host(viewer: Viewer, host: str) -> None:
    port = port_of(viewer)
    status, body = get(port, host.format(port=port))
    assert status == 200 and "MeshCat.Viewer" in body, (status, body[:200])


@pytest.mark.parametrize(
    "host",
    [
        "evil.example:{port}",
        "evil.example",
        "127.0.0.1.evil.example:{port}",
        "localhost.evil.example:{port}",
        "127.0.0.1:{other}",  # right name, wrong port
        "127.0.0.1",  # no port means 80
        "127.0.0.1:{port}:{port}",
        "::1:{port}",  # IPv6 without brackets
        "",
    ],
)
@pytest.mark.parametrize("path", ["/static/", "/static/main.min.js", "/no-such-page", "/"])
def test_every_route_refuses_another_host(viewer: Viewer, host: str | None, path: str) -> None:
    port = port_of(viewer)
    header = None if host is None else host.format(port=port, other=port + 1 if port < 65535 else port - 1)
    status, body = get(port, header, path)
    assert (status, body) == (403, REFUSED_HOST)


def test_a_request_without_host_is_refused(viewer: Viewer) -> None:
    status, body = get(port_of(viewer), None)  # tornado itself answers HTTP/1.1 without Host with 400
    assert status in (400, 403) and "MeshCat" not in body, (status, body[:200])


@pytest.mark.parametrize("method", ["HEAD", "POST", "OPTIONS"])
def test_other_methods_refuse_another_host_too(viewer: Viewer, method: str) -> None:
    port = port_of(viewer)
    assert get(port, f"evil.example:{port}", "/static/", method)[0] == 403


def test_websocket_upgrade_with_another_host_is_refused(viewer: Viewer) -> None:
    port = port_of(viewer)
    assert upgrade(port, f"127.0.0.1:{port}") == b"HTTP/1.1 101 Switching Protocols"  # the same request, right Host
    assert upgrade(port, f"evil.example:{port}") == b"HTTP/1.1 403 Forbidden"
    # the rebinding page's own Origin agrees with its Host: only the Host check stops it
    assert upgrade(port, f"evil.example:{port}", f"Origin: http://evil.example:{port}\r\n") == b"HTTP/1.1 403 Forbidden"


def test_websocket_from_another_site_is_still_refused(viewer: Viewer) -> None:
    # tornado's check_origin: a page on evil.example opening ws://127.0.0.1:PORT (Host is right)
    port = port_of(viewer)
    origin = "Origin: http://evil.example\r\n"
    assert upgrade(port, f"127.0.0.1:{port}", origin) == b"HTTP/1.1 403 Forbidden"
    same = f"Origin: http://127.0.0.1:{port}\r\n"
    assert upgrade(port, f"127.0.0.1:{port}", same) == b"HTTP/1.1 101 Switching Protocols"


@pytest.mark.parametrize(
    ("header", "host", "local_ip", "allowed"),
    [
        ("127.0.0.1:7000", "127.0.0.1", None, True),
        ("localhost:7000", "127.0.0.1", None, True),
        ("[::1]:7000", "127.0.0.1", None, True),
        ("[0:0:0:0:0:0:0:1]:7000", "::1", None, True),  # the same address written out
        ("[::1]:7000", "::1", None, True),
        ("robot.lan:7000", "robot.lan", None, True),  # --host robot.lan
        ("ROBOT.LAN:7000", "robot.lan", None, True),
        ("192.168.1.5:7000", "192.168.1.5", None, True),  # --host 192.168.1.5
        ("192.168.1.5:7000", "0.0.0.0", "192.168.1.5", True),  # --host 0.0.0.0, reached on that address
        ("[fe80::1]:7000", "::", "fe80::1", True),
        ("0.0.0.0:7000", "0.0.0.0", "127.0.0.1", True),  # the --host value itself
        ("192.168.1.6:7000", "0.0.0.0", "192.168.1.5", False),  # not the address the request came in on
        ("192.168.1.5:7000", "127.0.0.1", "127.0.0.1", False),
        ("robot.lan:7000", "0.0.0.0", "192.168.1.5", False),  # a name nobody chose
        ("evil.example:7000", "127.0.0.1", None, False),
        ("127.0.0.1:7001", "127.0.0.1", None, False),
        ("127.0.0.1:07000", "127.0.0.1", None, True),  # a port is a number
        ("127.0.0.1:7000x", "127.0.0.1", None, False),
        ("127.0.0.1:", "127.0.0.1", None, False),  # empty port: 80
        ("[::1:7000", "::1", None, False),
        ("[::1]x:7000", "::1", None, False),
        (":7000", "", "127.0.0.1", False),
        ("", "127.0.0.1", None, False),
    ],
)
def test_host_allowed(header: str, host: str, local_ip: str | None, allowed: bool) -> None:
    assert host_allowed(header, host, 7000, local_ip) is allowed


def test_host_without_port_means_port_80() -> None:
    assert host_allowed("127.0.0.1", "127.0.0.1", 80)
    assert not host_allowed("127.0.0.1", "127.0.0.1", 8080)


# --- --port --------------------------------------------------------------------------------------
@pytest.mark.parametrize("port", ["99999", "65536", "-1"])
def test_out_of_range_port_is_a_usage_error(port: str, capsys: pytest.CaptureFixture[str]) -> None:
    me = psutil.Process()
    before = listening_ports(me)
    assert main(["view", str(UR5), "--port", port]) == 2
    out, err = capsys.readouterr()
    assert out == "" and one_line(err) and f"--port {port}" in err and "65535" in err, err
    assert listening_ports(me) == before


def test_viewer_refuses_an_out_of_range_port(ur5: kinfk.Robot) -> None:
    with pytest.raises(ArgumentError, match="port 99999: expected 0 to 65535"):
        Viewer(ur5, port=99999)


def test_port_zero_gives_the_ephemeral_port_bound(ur5: kinfk.Robot) -> None:
    with Viewer(ur5, port=0) as viewer:
        port = port_of(viewer)
        assert port != 0
        assert ("127.0.0.1", port) in listening_ports(psutil.Process())
        assert get(port, f"127.0.0.1:{port}")[0] == 200


def test_a_taken_port_is_a_usage_error(capsys: pytest.CaptureFixture[str]) -> None:
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        assert main(["view", str(UR5), "--port", str(port)]) == 2
    last = capsys.readouterr().err.splitlines(keepends=True)[-1]  # after a note on joints left at 0
    assert one_line(last) and f"cannot start the viewer server on 127.0.0.1:{port}" in last, last


def serve(*options: str) -> tuple[subprocess.Popen[str], str]:
    """``python -m kinfk view robots/ur5.urdf OPTIONS`` and the URL it prints."""
    return serve_view(UR5, *options, timeout_s=TIMEOUT_S)


def test_kinfk_view_port_zero_prints_the_port_it_listens_on() -> None:
    proc, url = serve("--port", "0")
    try:
        port = urlparse(url).port
        assert urlparse(url).hostname == "127.0.0.1" and port not in (None, 0), url
        assert ("127.0.0.1", port) in listening_ports(psutil.Process(proc.pid))
        assert get(port, f"127.0.0.1:{port}")[0] == 200
        assert get(port, f"evil.example:{port}")[0] == 403
        proc.send_signal(signal.SIGINT)
        code = proc.wait(timeout=TIMEOUT_S)
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.communicate(timeout=TIMEOUT_S)
    assert code == 0


# --- what close() frees --------------------------------------------------------------------------
def fd_count() -> int:
    return len(os.listdir("/proc/self/fd"))


def settled_fd_count(limit: int) -> int:
    """The number of open fds, waiting up to RELEASE_S for it to fall to ``limit`` (ZeroMQ's I/O
    thread closes its TCP connections shortly after the sockets are closed)."""
    deadline = time.monotonic() + RELEASE_S
    while (count := fd_count()) > limit and time.monotonic() < deadline:
        time.sleep(0.01)
    return count


def test_open_and_close_ten_times_leaves_no_fds_or_threads(ur5: kinfk.Robot) -> None:
    with Viewer(ur5) as warm_up:  # ZeroMQ's context starts its I/O thread (and its fds) once
        warm_up.update(np.zeros(ur5.dof))
    threads, before = set(threading.enumerate()), fd_count()
    for _ in range(10):
        with Viewer(ur5) as viewer:
            viewer.update(np.zeros(ur5.dof))
            port = port_of(viewer)
            assert get(port, f"127.0.0.1:{port}")[0] == 200  # a served connection, closed by close()
    after = settled_fd_count(before + FD_SLACK)
    assert after <= before + FD_SLACK, f"{after - before} more fds after ten Viewer open/close cycles"
    assert set(threading.enumerate()) <= threads


def test_a_viewer_that_cannot_start_leaves_no_fds(ur5: kinfk.Robot) -> None:
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        with pytest.raises(ArgumentError):
            Viewer(ur5, port=port)  # warm-up
        before = fd_count()
        for _ in range(10):
            with pytest.raises(ArgumentError, match="cannot start the viewer server"):
                Viewer(ur5, port=port)
        after = settled_fd_count(before + FD_SLACK)
    assert after <= before + FD_SLACK, f"{after - before} more fds after ten failed starts"
