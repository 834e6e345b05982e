"""The viewer's page tells the truth (issue 25 item 3): a ``--trajectory`` page opens at frame 0 with
sliders and panel there, ``--frames`` scale with the robot, the link selector starts at the end
effector, the panel fits a narrow window, and ``--html`` binds no port.

Pages run in a real headless Chromium (tests/browser.py); poses read from the page's three.js scene
are compared with Robot.fk.
"""

from __future__ import annotations

import errno
import shlex
import socket
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from browser import kinfk_poses, kinfk_q, scene_poses, wait_kinfk
from playwright.sync_api import Page

import kinfk
from kinfk.cli import main
from kinfk.view import Viewer

from conftest import PAGE_TOL, REPO, ROBOTS, write

UR5 = ROBOTS / "ur5.urdf"
MESHCAT_PORT = 7000  # the port meshcat's bridge tries first


def assert_page_at(page: Page, robot: kinfk.Robot, q: np.ndarray) -> None:
    """Drawn pose (three.js scene), the page's sliders and the chain the page evaluates all at ``q``."""
    expected = robot.fk(q)
    drawn = scene_poses(page, list(robot.link_names))
    errors = {link: float(np.abs(drawn[link] - expected[link]).max()) for link in robot.link_names}
    assert max(errors.values()) <= 1e-6, f"drawn pose vs Robot.fk(q): {errors}"  # three.js holds float32
    held = kinfk_poses(page)
    assert max(float(np.abs(held[link] - expected[link]).max()) for link in robot.link_names) <= PAGE_TOL
    np.testing.assert_allclose(kinfk_q(page), q, rtol=0, atol=1e-12)


# --- --html binds nothing ------------------------------------------------------------------------
@pytest.fixture
def busy_port() -> Iterator[None]:
    """Port 7000 on 127.0.0.1 held by a listening socket (or already held by someone else)."""
    holder = socket.socket()
    try:
        holder.bind(("127.0.0.1", MESHCAT_PORT))
        holder.listen(1)
    except OSError as err:
        if err.errno != errno.EADDRINUSE:
            raise
    try:
        yield
    finally:
        holder.close()


def test_html_binds_no_port_and_the_page_is_complete(busy_port: None, page: Page, tmp_path: Path) -> None:
    out = tmp_path / "ur5.html"
    done = subprocess.run(
        [sys.executable, "-m", "kinfk", "view", str(UR5), "-q", "elbow_joint=1", "--html", str(out)],
        capture_output=True, text=True, cwd=REPO, timeout=120,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert "Port" not in done.stdout + done.stderr, done.stderr
    robot = kinfk.load(UR5)
    page.goto(out.as_uri())
    wait_kinfk(page, robot.model)
    q = np.zeros(robot.dof)
    q[robot.joint_names.index("elbow_joint")] = 1.0
    assert_page_at(page, robot, q)


def test_a_viewer_that_serves_nothing_has_no_url() -> None:
    robot = kinfk.load(UR5)
    with Viewer(robot, serve=False) as viewer:
        viewer.update(np.zeros(robot.dof))
        assert "kinfk-script" in viewer.static_html()
        with pytest.raises(kinfk.ConfigurationError, match="serves no page"):
            _ = viewer.url


# --- a trajectory opens at its first frame -------------------------------------------------------
FPS = 10.0


def command_q(page: Page, robot: kinfk.Robot) -> np.ndarray:
    """The configuration the Command box's ``-q NAME=VALUE`` words give (radians, metres)."""
    from kinfk.cli.options.joint_values import parse_joint_values

    words = shlex.split(page.get_by_label("kinfk pose command line").input_value())
    items = [word.removeprefix("-q=") for k, word in enumerate(words) if word.startswith("-q=") or words[k - 1] == "-q"]
    given = parse_joint_values(robot, items, all_degrees=False)
    return np.array([given[name] for name in robot.joint_names])


def test_a_trajectory_page_opens_at_frame_0_and_its_frame_slider_moves_everything(page: Page, tmp_path: Path) -> None:
    robot = kinfk.load(UR5)
    qs = np.linspace(np.zeros(robot.dof), np.linspace(0.5, 1.5, robot.dof), 12)  # frames far apart: the last is not the first
    trajectory = write(
        tmp_path / "qs.csv", "\n".join([",".join(robot.joint_names), *(",".join(repr(float(v)) for v in q) for q in qs)])
    )
    out = tmp_path / "trajectory.html"
    assert main(["view", str(UR5), "--trajectory", str(trajectory), "--fps", str(FPS), "--html", str(out)]) == 0
    page.goto(out.as_uri())
    wait_kinfk(page, robot.model)
    page.wait_for_timeout(1000 * len(qs) / FPS + 500)  # past the end of the old page's one play-through
    assert_page_at(page, robot, qs[0])
    np.testing.assert_allclose(command_q(page, robot), qs[0], rtol=0, atol=1e-9)
    for frame in (7, len(qs) - 1):
        page.get_by_role("slider", name="trajectory frame", exact=True).fill(str(frame))
        assert_page_at(page, robot, qs[frame])
        np.testing.assert_allclose(command_q(page, robot), qs[frame], rtol=0, atol=1e-9)
