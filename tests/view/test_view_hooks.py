"""The page's first view, what ``--watch`` drives (Viewer.set_robot, show_findings, show_error) and
the notebook views, in a real headless Chromium (loopback and file:// only, one browser per module).

Framing is measured, not looked at: a screenshot with the robot and one with it hidden differ
exactly where the robot is drawn; that extent must span most of the view's height and stay inside it.
"""

from __future__ import annotations

import doctest
from collections.abc import Iterator
from urllib.parse import urlparse

import numpy as np
import pytest
from browser import (
    VIEWPORT,
    WAIT_MS,
    kinfk_poses,
    kinfk_q,
    move_sliders,
    next_frames,
    random_q,
    robot_extent,
    wait_drawn,
    wait_kinfk,
)
from playwright.sync_api import Browser, Frame, Page

import kinfk
from kinfk.urdf.packages import PackageSearch
from kinfk.view import Viewer
from kinfk.view import viewer as viewer_module
from kinfk.view.scene import link_parts

from conftest import PAGE_TOL, REPO, ROBOTS, SEED, erd_share

GRIPPER = ROBOTS / "gripper.urdf"
PANDA = "example-robot-data/robots/panda_description/urdf/panda.urdf"
MIN_HEIGHT = 0.65  # of the view's height the robot must span in the first view
WIDE = {"width": 1024, "height": 640}  # a laptop's browser window; 640 x 480 leaves a portrait view beside the panel
ELEVATION_DEG = 27.0


@pytest.fixture
def wide_page(chromium: Browser) -> Iterator[Page]:
    context = chromium.new_context(viewport=WIDE)
    context.set_default_timeout(WAIT_MS)
    yield context.new_page()
    context.close()


def assert_is_fk(page: Page | Frame, robot: kinfk.Robot) -> None:
    expected = robot.fk(kinfk_q(page))
    actual = kinfk_poses(page)
    assert set(actual) == set(robot.link_names)
    assert max(float(np.abs(actual[link] - expected[link]).max()) for link in robot.link_names) <= PAGE_TOL


# --- the first view ------------------------------------------------------------------------------
@pytest.mark.parametrize("path", [PANDA, "quadruped.urdf", "gripper.urdf"], ids=["panda", "quadruped", "gripper"])
def test_first_view_frames_the_robot_from_above_with_the_grid_under_it(wide_page: Page, path: str) -> None:
    page = wide_page
    robot = kinfk.load(erd_share() / path if path == PANDA else ROBOTS / path)
    q = random_q(robot, np.random.default_rng(SEED)) * 0.3  # bent a little, not folded up
    with Viewer(robot) as viewer:
        viewer.update(q)
        page.goto(viewer.url)
        wait_kinfk(page, robot.model)
        next_frames(page, 3)
        view = page.locator("#meshcat-pane canvas").bounding_box()
        assert view is not None
        rows, cols = robot_extent(page)
        camera = page.evaluate(
            "() => [viewer.camera.position.toArray(), viewer.controls.target.toArray(), viewer.scene_tree.find(['Grid']).object.position.z]"
        )
    top, bottom, left, right = view["y"], view["y"] + view["height"] - 1, view["x"], view["x"] + view["width"] - 1
    assert top < rows[0] and rows[1] < bottom and left < cols[0] and cols[1] < right, (rows, cols, view)
    assert (rows[1] - rows[0] + 1) / view["height"] >= MIN_HEIGHT, (rows, view)
    (x, y, z), target, grid_z = np.array(camera[0]), np.array(camera[1]), camera[2]
    d = np.array([x, y, z]) - target  # three.js axes: y is up
    assert np.degrees(np.arctan2(d[1], np.hypot(d[0], d[2]))) == pytest.approx(ELEVATION_DEG, abs=1e-6)
    poses = robot.fk(q)
    lowest = min(
        float((part.corners_link @ poses[link.name][:3, :3].T + poses[link.name][:3, 3])[:, 2].min())
        for link in robot.model.links
        for part in link_parts(robot.model, link, False, PackageSearch(), [])
    )
    lowest = min(lowest, min(float(T[2, 3]) for T in poses.values()))
    assert grid_z == pytest.approx(min(0.0, lowest), abs=1e-9)


# --- what --watch calls --------------------------------------------------------------------------
def edited_gripper() -> kinfk.Robot:
    """The gripper after an edit: its wrist renamed (a new joint), the palm 2 cm higher, the thumb link renamed."""
    text = GRIPPER.read_text()
    text = text.replace('name="wrist"', 'name="wrist_yaw"').replace('"thumb"', '"thumb_b"')
    text = text.replace('<origin xyz="0 0 0.04" rpy="0 0 0"/>', '<origin xyz="0 0 0.06" rpy="0 0 0"/>')
    return kinfk.load_string(text, str(GRIPPER))


def test_set_robot_redraws_keeps_slider_values_by_name_and_lists_findings(chromium: Browser, page: Page) -> None:
    robot, edited = kinfk.load(GRIPPER), edited_gripper()
    assert "wrist_yaw" in edited.joint_names and "thumb_b" in edited.link_names
    q = np.array([0.4, 0.01])
    findings = [f"{GRIPPER}:155: warning mimic-portability joint 'thumb_joint': mimics a mimic", "a second <line>"]
    with Viewer(robot) as viewer:
        viewer.update(q)
        page.goto(viewer.url)
        wait_kinfk(page, robot.model)
        move_sliders(page, {"wrist": 40.0, "left_finger_joint": 25.0})  # degrees, millimetres
        viewer.set_robot(edited, findings)
        page.wait_for_function("() => kinfk.generation() === 2 && kinfk.ready()")
        wait_drawn(page, edited.model)
        assert page.evaluate("() => viewer.scene_tree.find(['meshcat', 'kinfk']).children['thumb'] === undefined")
        values = dict(zip(edited.joint_names, kinfk_q(page), strict=True))
        assert values == {"wrist_yaw": 0.0, "left_finger_joint": 0.025}  # the page's own slider kept, a new joint at 0
        assert_is_fk(page, edited)
        assert page.locator("#kinfk-findings li").all_inner_texts() == findings
        assert page.locator("#kinfk-findings-box").is_visible()
        later = chromium.new_context(viewport=VIEWPORT)  # a page opened now shows Python's configuration
        try:
            tab = later.new_page()
            tab.goto(viewer.url)
            wait_kinfk(tab, edited.model)
            assert dict(zip(edited.joint_names, kinfk_q(tab), strict=True)) == {"wrist_yaw": 0.0, "left_finger_joint": 0.01}
            assert tab.locator("#kinfk-findings li").all_inner_texts() == findings
        finally:
            later.close()
        viewer.set_robot(robot, [])
        page.wait_for_function("() => kinfk.generation() === 3 && kinfk.ready()")
        assert page.locator("#kinfk-findings-box").is_hidden()
        assert dict(zip(robot.joint_names, kinfk_q(page), strict=True)) == {"wrist": 0.0, "left_finger_joint": 0.025}
        assert_is_fk(page, robot)


def test_show_error_keeps_the_last_robot_and_none_clears_it(page: Page) -> None:
    robot = kinfk.load(GRIPPER)
    message = f"kinfk: {GRIPPER}:130: joint 'left_finger_joint': axis [0 0 0] has zero length\nsecond line"
    with Viewer(robot) as viewer:
        viewer.update(np.array([0.3, 0.02]))
        page.goto(viewer.url)
        wait_kinfk(page, robot.model)
        before = kinfk_poses(page)
        alert = page.get_by_role("alert")
        viewer.show_error(message)
        alert.wait_for(state="visible")
        assert alert.inner_text() == message
        after = kinfk_poses(page)
        assert all(np.array_equal(before[link], after[link]) for link in robot.link_names)
        viewer.show_error(None)
        alert.wait_for(state="hidden")
        viewer.show_error("again")
        alert.wait_for(state="visible")
        viewer.set_robot(robot)  # a robot that loads again clears it
        alert.wait_for(state="hidden")


# --- notebooks -----------------------------------------------------------------------------------
def inline(page: Page, html: str) -> Frame:
    """Put ``html`` (what Jupyter puts in an output cell) in the page; return the iframe's frame."""
    page.set_content(html)
    handle = page.wait_for_selector("iframe")
    assert handle is not None
    frame = handle.content_frame()
    assert frame is not None
    frame.wait_for_function("window.kinfk !== undefined && window.kinfk.ready()", timeout=WAIT_MS)
    return frame


def test_a_notebook_shows_the_live_page_inline(page: Page, requests: list[str]) -> None:
    robot = kinfk.load(GRIPPER)
    with Viewer(robot) as viewer:
        viewer.update(np.array([0.5, 0.02]))
        html = viewer._repr_html_()
        assert f'src="{viewer.url}"' in html and viewer.show().data == html
        frame = inline(page, html)
        q = np.array([-0.2, 0.03])
        viewer.update(q)  # the inline page follows
        frame.wait_for_function("(q) => kinfk.q().every((v, i) => v === q[i])", arg=q.tolist())
        assert_is_fk(frame, robot)
        assert {urlparse(url).netloc for url in requests if url.startswith("http")} == {urlparse(viewer.url).netloc}


def test_a_static_notebook_view_needs_no_server(page: Page, requests: list[str]) -> None:
    robot = kinfk.load(GRIPPER)
    with Viewer(robot) as viewer:
        viewer.update(np.array([0.5, 0.02]))
        html = viewer.show(static=True).data
    assert html.count("<iframe ") == 1 and '<iframe srcdoc="' in html
    frame = inline(page, html)  # the server is closed already
    assert kinfk_q(frame).tolist() == [0.5, 0.02]
    move_sliders(frame, {"wrist": -30.0})
    assert_is_fk(frame, robot)
    assert not [url for url in requests if url.startswith(("http:", "https:", "ws:"))], requests


def test_the_notebook_example_runs(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(REPO)
    test = doctest.DocTestFinder().find(viewer_module.Viewer.show, globs={"kinfk": kinfk, "np": np})[0]
    assert test.examples, "Viewer.show has no example"
    result = doctest.DocTestRunner().run(test, out=lambda text: pytest.fail(text), clear_globs=False)
    assert result.failed == 0
    test.globs["viewer"].close()
