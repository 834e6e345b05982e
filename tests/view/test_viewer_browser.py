"""kinfk.view.viewer in a real headless Chromium: what the page holds and draws, and what the server exposes.

One browser for the module (tests/browser.py launches it offline with the flags from the project
notes); each test opens its own page and closes its own servers. Every network connection stays on
127.0.0.1: the pages load from the viewer's loopback server or from file://.

How long a page takes to draw, and how fast updates reach it, was measured once and is never
asserted: docs/performance.md ("Measured once"). A burst of updates reaches the screen seconds
later: SwiftShader's page applies poses more slowly than update() sends them.
"""

from __future__ import annotations

import re
import signal
import socket
import subprocess
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from urllib.parse import urlparse

import numpy as np
import psutil
import pytest
import zmq
from browser import (
    VIEWPORT,
    WAIT_MS,
    changed_fraction,
    look_at_robot,
    mesh_count,
    next_frames,
    random_q,
    scene_poses,
    screenshot,
    set_robot_visible,
    wait_drawn,
    wait_for_pose,
)
from playwright.sync_api import Browser, Page

import kinfk
from kinfk.cli import main
from kinfk.view import Viewer

from conftest import FLOAT32_TOL, ROBOTS, SEED, erd_share, serve_view

UR5 = ROBOTS / "ur5.urdf"
PANDA = "example-robot-data/robots/panda_description/urdf/panda.urdf"
MIN_CHANGED = 0.005  # fraction of pixels that must change when the robot moves or disappears
LOOPBACK = {"127.0.0.1", "::1"}
PROCESS_TIMEOUT_S = 10
RELEASE_S = 2.0


# --- fixtures ------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def ur5() -> kinfk.Robot:
    return kinfk.load(UR5)


@pytest.fixture(scope="module")
def panda() -> kinfk.Robot:
    return kinfk.load(erd_share() / PANDA)


# --- helpers -------------------------------------------------------------------------------------
def show(page: Page, viewer: Viewer, poses: dict[str, np.ndarray]) -> None:
    """Open the viewer's page and wait until it is fully drawn at ``poses``."""
    page.goto(viewer.url)
    page.wait_for_function("window.viewer !== undefined && viewer.connection.readyState === WebSocket.OPEN")
    wait_drawn(page, viewer.robot.model)
    wait_for_pose(page, poses)
    look_at_robot(page)
    next_frames(page)


def assert_poses_equal(page: Page, expected: dict[str, np.ndarray], tol: float = FLOAT32_TOL) -> None:
    actual = scene_poses(page, list(expected))
    errors = {link: float(np.abs(actual[link] - T).max()) for link, T in expected.items()}
    assert max(errors.values()) <= tol, f"page vs Robot.fk, max abs difference per link: {errors}"


def assert_loopback_only(requests: list[str], netloc: str) -> None:
    assert requests, "the page made no request at all"
    outside = [url for url in requests if urlparse(url).netloc != netloc]
    assert not outside, f"requests not to {netloc}: {outside}"


def listening(process: psutil.Process) -> set[tuple[str, int]]:
    return {(c.laddr.ip, c.laddr.port) for c in process.net_connections(kind="inet") if c.status == psutil.CONN_LISTEN}


def ports_still_listening(process: psutil.Process, ports: set[int]) -> set[int]:
    """Those of ``ports`` ``process`` still listens on, waiting up to RELEASE_S for them to go: ZeroMQ
    closes a socket in its own I/O thread, a little after Viewer.close() has returned."""
    deadline = time.monotonic() + RELEASE_S
    while (still := ports & {port for _, port in listening(process)}) and time.monotonic() < deadline:
        time.sleep(0.01)
    return still


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


# --- what the page draws -------------------------------------------------------------------------
def test_robot_is_drawn_and_hiding_it_changes_the_picture(page: Page, requests: list[str], ur5: kinfk.Robot) -> None:
    q = random_q(ur5, np.random.default_rng(SEED))
    with Viewer(ur5) as viewer:
        viewer.update(q)
        show(page, viewer, ur5.fk(q))
        shown = screenshot(page)
        set_robot_visible(page, False)
        page.wait_for_function("(path) => viewer.scene_tree.find(path).object.visible === false", arg=["meshcat", "kinfk"])
        next_frames(page)
        hidden = screenshot(page)
        assert_loopback_only(requests, urlparse(viewer.url).netloc)
    assert changed_fraction(shown, hidden) > MIN_CHANGED


def test_two_poses_give_two_pictures(page: Page, ur5: kinfk.Robot) -> None:
    q_zero = np.zeros(ur5.dof)
    q_bent = q_zero.copy()
    q_bent[ur5.joint_names.index("shoulder_lift_joint")] = -np.pi / 2
    q_bent[ur5.joint_names.index("elbow_joint")] = np.pi / 2
    with Viewer(ur5) as viewer:
        viewer.update(q_zero)
        show(page, viewer, ur5.fk(q_zero))
        first = screenshot(page)
        viewer.update(q_bent)
        wait_for_pose(page, ur5.fk(q_bent))
        next_frames(page)
        second = screenshot(page)
    assert changed_fraction(first, second) > MIN_CHANGED


def test_link_matrices_in_the_page_equal_the_library(page: Page, ur5: kinfk.Robot) -> None:
    q = random_q(ur5, np.random.default_rng(SEED + 1))
    expected = ur5.fk(q)
    with Viewer(ur5) as viewer:
        viewer.update(q)
        show(page, viewer, expected)
        assert_poses_equal(page, expected)


def test_static_html_renders_from_file_without_any_request_out(
    page: Page, requests: list[str], ur5: kinfk.Robot, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "ur5.html"
    assert main(["view", str(UR5), "--html", str(out)]) == 0
    capsys.readouterr()
    page.goto(out.as_uri())
    wait_drawn(page, ur5.model)
    wait_for_pose(page, ur5.fk(np.zeros(ur5.dof)))
    look_at_robot(page)
    next_frames(page)
    shown = screenshot(page)
    set_robot_visible(page, False)
    next_frames(page)
    assert changed_fraction(shown, screenshot(page)) > MIN_CHANGED
    assert requests
    assert all(url.startswith(("file:", "data:", "blob:")) for url in requests), requests


# --- what the server exposes ---------------------------------------------------------------------
def test_viewer_listens_on_loopback_only_and_close_releases_it(page: Page, ur5: kinfk.Robot) -> None:
    me = psutil.Process()
    threads_before, listening_before = set(threading.enumerate()), listening(me)
    viewer = Viewer(ur5)
    try:
        opened = listening(me) - listening_before
        new_threads = set(threading.enumerate()) - threads_before
        assert {ip for ip, _ in opened} <= LOOPBACK, opened
        assert urlparse(viewer.url).port in {port for _, port in opened}
        assert len(opened) >= 2, f"expected the web and the ZeroMQ listener: {opened}"
        assert new_threads, "the viewer runs its server in a thread"
        viewer.update(np.zeros(ur5.dof))
        show(page, viewer, ur5.fk(np.zeros(ur5.dof)))  # a browser is connected when it closes
    finally:
        viewer.close()
    still = ports_still_listening(me, {port for _, port in opened})
    assert not still, f"ports still listening {RELEASE_S} s after close(): {still}"
    assert not new_threads & set(threading.enumerate()), f"threads left running: {new_threads}"


def test_close_drops_a_websocket_that_does_not_answer(ur5: kinfk.Robot) -> None:
    viewer = Viewer(ur5)
    port = urlparse(viewer.url).port
    assert port is not None
    try:
        client = socket.create_connection(("127.0.0.1", port), timeout=PROCESS_TIMEOUT_S)
        client.sendall(
            f"GET / HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
            "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n".encode()
        )
        assert client.recv(12) == b"HTTP/1.1 101", "the viewer did not accept a websocket"
    finally:
        viewer.close()
    try:
        left = [c for c in psutil.Process().net_connections(kind="inet") if c.laddr.port == port]
        assert not left, f"server sockets on port {port} after close(): {[(c.laddr, c.raddr, c.status) for c in left]}"
    finally:
        client.close()


def test_a_new_viewer_on_the_same_port_loads_in_the_same_browser(page: Page, ur5: kinfk.Robot) -> None:
    # Chromium reuses an idle kept-alive connection to the same port: a closed Viewer that left its
    # accepted connections open (and unserved) made this reload hang.
    port, q = free_port(), np.zeros(ur5.dof)
    with Viewer(ur5, port=port) as first:
        first.update(q)
        show(page, first, ur5.fk(q))
    with Viewer(ur5, port=port) as second:
        second.update(q)
        page.goto(second.url)
        wait_drawn(page, ur5.model)


def test_viewer_serves_on_ipv6_loopback(ur5: kinfk.Robot) -> None:
    # Not loaded in the browser: the module's traffic stays on 127.0.0.1.
    with Viewer(ur5, host="::1") as viewer:
        assert urlparse(viewer.url).hostname == "::1", viewer.url
        assert {ip for ip, _ in listening(psutil.Process())} <= LOOPBACK


def test_zmq_command_socket_stays_on_loopback_whatever_the_page_host(monkeypatch: pytest.MonkeyPatch, ur5: kinfk.Robot) -> None:
    # Nothing here listens beyond loopback: every bind, TCP or ZeroMQ, is recorded and then made on 127.0.0.1.
    tcp_binds: list[str] = []
    zmq_binds: list[str] = []
    real_tcp_bind, real_zmq_bind = socket.socket.bind, zmq.Socket.bind

    def tcp_bind(self: socket.socket, address: tuple[str, int]) -> None:
        tcp_binds.append(address[0])
        real_tcp_bind(self, ("::1" if self.family == socket.AF_INET6 else "127.0.0.1", *address[1:]))

    def zmq_bind(self: zmq.Socket, addr: str) -> object:
        zmq_binds.append(addr)
        return real_zmq_bind(self, re.sub(r"//.*:(\d+)$", r"//127.0.0.1:\1", addr))

    monkeypatch.setattr(socket.socket, "bind", tcp_bind)
    monkeypatch.setattr(zmq.Socket, "bind", zmq_bind)
    with Viewer(ur5, host="0.0.0.0"):
        assert {ip for ip, _ in listening(psutil.Process())} <= LOOPBACK
    assert "0.0.0.0" in tcp_binds, f"the page was meant to be served on 0.0.0.0: {tcp_binds}"
    assert zmq_binds and all(urlparse(url).hostname == "127.0.0.1" for url in zmq_binds), zmq_binds


# --- `kinfk view` as a process -------------------------------------------------------------------
def start_view(port: int) -> tuple[subprocess.Popen[str], str]:
    """``python -m kinfk view robots/ur5.urdf --port PORT`` and the URL it prints."""
    return serve_view(UR5, "--port", str(port), timeout_s=PROCESS_TIMEOUT_S)


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_kinfk_view_serves_loopback_and_stops_cleanly_on_signal(page: Page, ur5: kinfk.Robot, sig: signal.Signals) -> None:
    port = free_port()
    proc, url = start_view(port)
    try:
        assert urlparse(url).hostname == "127.0.0.1" and urlparse(url).port == port, url
        server = psutil.Process(proc.pid)
        sockets = listening(server)
        assert port in {p for _, p in sockets}, sockets
        assert {ip for ip, _ in sockets} <= LOOPBACK, f"--host defaults to 127.0.0.1, yet it listens on {sockets}"
        page.goto(url)
        wait_drawn(page, ur5.model)
        wait_for_pose(page, ur5.fk(np.zeros(ur5.dof)))
        children = server.children(recursive=True)  # none today: the bridge runs in-process
        proc.send_signal(sig)
        code = proc.wait(timeout=PROCESS_TIMEOUT_S)
    finally:
        if proc.poll() is None:
            proc.kill()
        _, err = proc.communicate(timeout=PROCESS_TIMEOUT_S)
    assert code == 0, f"exit code {code}; stderr: {err}"
    _, alive = psutil.wait_procs(children, timeout=PROCESS_TIMEOUT_S)
    assert not alive, f"child processes survived: {alive}"


# --- trajectories --------------------------------------------------------------------------------
FPS, FRAMES, SEEK_FRAMES = 10.0, 20, (5, 15)


def _animated(page: Page, robot: kinfk.Robot, viewer: Viewer) -> np.ndarray:
    qs = random_q(robot, np.random.default_rng(SEED + 2), FRAMES)
    viewer.animate(qs, fps=FPS)
    page.goto(viewer.url)
    wait_drawn(page, robot.model)
    page.wait_for_function("(last) => document.getElementById('kinfk-frame-slider').max === String(last)", arg=FRAMES - 1)
    return qs


def _scrub_and_compare(page: Page, robot: kinfk.Robot, qs: np.ndarray) -> None:
    """Move the page's frame slider (as a user's drag does) to two frames; compare with FK."""
    Ts = robot.fk(qs)
    seen = []
    for frame in SEEK_FRAMES:
        page.get_by_role("slider", name="trajectory frame", exact=True).fill(str(frame))
        assert_poses_equal(page, {link: Ts[link][frame] for link in robot.link_names})
        seen.append(scene_poses(page, list(robot.link_names)))
    assert max(float(np.abs(seen[0][link] - seen[1][link]).max()) for link in robot.link_names) > 0.1


def test_trajectory_slider_shows_the_library_frames(page: Page, ur5: kinfk.Robot) -> None:
    with Viewer(ur5) as viewer:
        qs = _animated(page, ur5, viewer)
        assert_poses_equal(page, {link: Ts[0] for link, Ts in ur5.fk(qs).items()})  # it opens at frame 0
        _scrub_and_compare(page, ur5, qs)


# --- a robot with meshes -------------------------------------------------------------------------
@pytest.fixture(scope="module")
def panda_shown(chromium: Browser, panda: kinfk.Robot) -> Iterator[tuple[Viewer, Page]]:
    """The Panda with its meshes in one page, shared by the tests below (loading it takes seconds).

    Viewer() to fully drawn: seconds (docs/performance.md).
    """
    context = chromium.new_context(viewport=VIEWPORT)
    context.set_default_timeout(WAIT_MS)
    tab = context.new_page()
    q = random_q(panda, np.random.default_rng(SEED + 3))
    with Viewer(panda) as viewer:
        viewer.update(q)
        show(tab, viewer, panda.fk(q))
        yield viewer, tab
    context.close()


def test_panda_draws_one_mesh_per_visual(panda_shown: tuple[Viewer, Page], panda: kinfk.Robot) -> None:
    viewer, tab = panda_shown
    assert viewer.warnings == []
    assert mesh_count(tab) == (sum(len(link.visuals) for link in panda.model.links), 0)


def test_fifty_updates_end_at_the_last_pose(panda_shown: tuple[Viewer, Page], panda: kinfk.Robot) -> None:
    viewer, tab = panda_shown
    qs = random_q(panda, np.random.default_rng(SEED + 4), 50)
    for q in qs:
        viewer.update(q)
    expected = panda.fk(qs[-1])
    wait_for_pose(tab, expected)
    assert_poses_equal(tab, expected)
