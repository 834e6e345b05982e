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
    for frame in (7, 3):
        page.get_by_role("slider", name="trajectory frame", exact=True).fill(str(frame))
        assert_page_at(page, robot, qs[frame])
        np.testing.assert_allclose(command_q(page, robot), qs[frame], rtol=0, atol=1e-9)
    page.get_by_role("button", name="Play").click()  # from frame 3 to the end, once
    page.wait_for_function("(last) => kinfk.q().every((v, i) => v === last[i])", arg=qs[-1].tolist())
    page.wait_for_function("() => document.getElementById('kinfk-play').textContent === 'Play'")
    assert page.get_by_role("slider", name="trajectory frame", exact=True).input_value() == str(len(qs) - 1)
    assert_page_at(page, robot, qs[-1])


# --- --frames scale with the robot; the link selector starts at the end effector -----------------
# A small arm of boxes (an Interbotix px100 is about this size): a 0.1 m base cube, three 0.1 m
# segments up z, and a camera on the base listed first (the first leaf, not the end effector).
SMALL_ARM = """<robot name="small_arm">
  <link name="base"><visual><origin xyz="0 0 0.05"/><geometry><box size="0.1 0.1 0.1"/></geometry></visual></link>
  <link name="camera"/>
  <joint name="camera_mount" type="fixed"><parent link="base"/><child link="camera"/><origin xyz="0.05 0 0.1"/></joint>
  SEGMENTS
</robot>"""
SEGMENT = """<link name="{child}"><visual><origin xyz="0 0 0.05"/><geometry><box size="0.02 0.02 0.1"/></geometry></visual></link>
  <joint name="{child}_joint" type="revolute"><parent link="{parent}"/><child link="{child}"/>
    <origin xyz="0 0 {z}"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>"""
SMALL_ARM_EXTENT = 0.4  # by hand, at q = 0: z from 0 (the base's bottom) to 0.1 + 3 * 0.1 (the last box's top)


def small_arm() -> str:
    segments, parent, z = [], "base", 0.1
    for child in ("shoulder", "elbow", "wrist"):
        segments.append(SEGMENT.format(child=child, parent=parent, z=z))
        parent, z = child, 0.1
    return SMALL_ARM.replace("SEGMENTS", "\n  ".join(segments))


_JS_MARKERS = """(root) => {
    const sizes = {};
    for (const [link, node] of Object.entries(viewer.scene_tree.find(root).children)) {
        for (const part of ["frame", "axis"]) {
            const drawn = node.children[part] && node.children[part].children["<object>"];
            if (!drawn) continue;
            drawn.object.geometry.computeBoundingBox();
            const box = drawn.object.geometry.boundingBox;
            sizes[`${link}/${part}`] = Math.max(box.max.x - box.min.x, box.max.y - box.min.y, box.max.z - box.min.z);
        }
    }
    return sizes;
}"""


def marker_sizes(page: Page, robot_file: Path, tmp_path: Path) -> dict[str, float]:
    """Largest side (metres) of each frame triad and axis rod ``kinfk view FILE --frames`` draws."""
    out = tmp_path / f"{robot_file.stem}.html"
    assert main(["view", str(robot_file), "--frames", "--html", str(out)]) == 0
    page.goto(out.as_uri())
    robot = kinfk.load(robot_file)
    wait_kinfk(page, robot.model)
    sizes: dict[str, float] = page.evaluate(_JS_MARKERS, ["meshcat", "kinfk"])
    assert {key.rsplit("/", 1)[0] for key in sizes} == set(robot.link_names), sizes
    return sizes


def test_frames_scale_with_a_small_arm(page: Page, tmp_path: Path) -> None:
    sizes = marker_sizes(page, write(tmp_path / "small_arm.urdf", small_arm()), tmp_path)
    axes = {key: size for key, size in sizes.items() if key.endswith("/axis")}
    assert len(axes) == 3
    assert max(sizes.values()) <= 0.2 * SMALL_ARM_EXTENT, sizes  # a rod no longer than a fifth of the arm
    assert min(axes.values()) >= 0.1 * SMALL_ARM_EXTENT, axes  # and still there to see


def test_frames_keep_their_size_on_a_ur5(page: Page, tmp_path: Path) -> None:
    sizes = marker_sizes(page, UR5, tmp_path)
    for key, size in sizes.items():
        assert size == pytest.approx(0.15 if key.endswith("/axis") else 0.1, rel=0.05), (key, size)


def test_the_link_selector_starts_at_the_end_effector(page: Page, tmp_path: Path) -> None:
    robot = kinfk.load_string(small_arm())
    assert robot.link_names.index("camera") < robot.link_names.index("wrist")  # the first leaf is the camera
    with Viewer(robot) as viewer:
        viewer.update(np.zeros(robot.dof))
        out = write(tmp_path / "arm.html", viewer.static_html())
    page.goto(out.as_uri())
    wait_kinfk(page, robot.model)
    assert page.get_by_label("link", exact=True).input_value() == "wrist"
    assert page.locator("#kinfk-pose").inner_text().startswith("wrist  (in base)")


# --- the panel fits ------------------------------------------------------------------------------
_JS_STICKING_OUT = """() => {
    const panel = document.getElementById("kinfk-panel");
    const right = panel.getBoundingClientRect().left + panel.clientWidth;
    const out = [];
    for (const e of panel.querySelectorAll("*")) {
        const clipped = e.getBoundingClientRect().right > right + 0.5;
        const cut = e.scrollWidth > e.clientWidth + 0.5 && !["auto", "scroll"].includes(getComputedStyle(e).overflowX);
        if (clipped || cut) out.push(`${e.tagName}#${e.id}: right ${e.getBoundingClientRect().right} > ${right}, scrollWidth ${e.scrollWidth}`);
    }
    const pose = document.getElementById("kinfk-pose");
    return { out, poseFits: pose.scrollWidth <= pose.clientWidth, panelRight: panel.getBoundingClientRect().right };
}"""


@pytest.mark.parametrize("width", [640, 400])
def test_the_pose_panel_fits_or_scrolls(page: Page, tmp_path: Path, width: int) -> None:
    robot = kinfk.load(UR5)
    with Viewer(robot) as viewer:
        viewer.update(np.full(robot.dof, 0.3))
        out = write(tmp_path / "ur5.html", viewer.static_html())
    page.set_viewport_size({"width": width, "height": 480})
    page.goto(out.as_uri())
    wait_kinfk(page, robot.model)
    found = page.evaluate(_JS_STICKING_OUT)
    assert found["out"] == [], found["out"]  # nothing wider than the panel; what is wider than its box scrolls
    assert found["panelRight"] < width  # the view keeps part of the window
    if width >= 640:
        assert found["poseFits"], "the pose readout needs a sideways scroll in a 640 px window"


# --- link names with a slash ---------------------------------------------------------------------
SLASHED = """<robot name="slashed">
  <link name="base"/>
  <link name="arm"><visual><geometry><box size="0.1 0.02 0.02"/></geometry></visual></link>
  <link name="arm/tool"><visual><geometry><box size="0.02 0.02 0.02"/></geometry></visual></link>
  <link name="/top"><visual><geometry><sphere radius="0.02"/></geometry></visual></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/><origin xyz="0 0 0.2"/>
    <axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="arm"/><child link="arm/tool"/><origin xyz="0.3 0 0" rpy="0.4 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="j3" type="fixed"><parent link="arm/tool"/><child link="/top"/><origin xyz="0 0 0.1"/></joint>
</robot>"""


def test_a_link_named_inside_another_s_name_is_drawn_where_it_is(page: Page, tmp_path: Path) -> None:
    robot = kinfk.load_string(SLASHED)
    q = np.array([0.7, -0.5])
    with Viewer(robot) as viewer:
        viewer.update(q)
        out = write(tmp_path / "slashed.html", viewer.static_html())
    page.goto(out.as_uri())
    page.wait_for_function("window.kinfk !== undefined && window.kinfk.ready()")
    held, expected = kinfk_poses(page), robot.fk(q)  # the matrices of the nodes the page draws each link in
    errors = {link: float(np.abs(held[link] - expected[link]).max()) for link in robot.link_names}
    assert max(errors.values()) <= 1e-6, errors
