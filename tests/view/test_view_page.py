"""kinfk's joint panel in a real headless Chromium: sliders re-pose the robot as Robot.fk does, in
the live page and in a static --html page, Viewer.update moves robot and sliders, Reset, and the
readout prints what ``kinfk pose`` prints.

One browser for the module; viewers are made once per robot (the Panda's meshes take about a
second to read) and closed at the end. Pages load from the viewer's loopback server or from file://.
"""

from __future__ import annotations

import fnmatch
import http.client
import math
import re
import shlex
from collections.abc import Iterator
from pathlib import Path
from urllib.parse import urlparse

import numpy as np
import pytest
from browser import (
    VIEWPORT,
    kinfk_poses,
    kinfk_q,
    move_sliders,
    random_q,
    slider_units,
    wait_kinfk,
)
from playwright.sync_api import Browser, Page

import kinfk
from kinfk import transforms
from kinfk.cli import main
from kinfk.cli.messages import fmt
from kinfk.view import Viewer
from kinfk.view import page as page_module

from conftest import PAGE_TOL, PRINT_TOL, REPO, ROBOTS, SEED, erd_share

Q_TOL = 1e-12  # a slider's value (degrees, millimetres, as the page reads it back) against the one set
ROBOTS_SHOWN = {
    "gripper": ROBOTS / "gripper.urdf",  # mimic joints, a mimic of a mimic, prismatic fingers
    "linear_axis": ROBOTS / "linear_axis.urdf",  # prismatic axes and a joint about -z
    "floating_base": ROBOTS / "floating_base.urdf",  # a floating joint and an axis along no principal one
    "panda": "panda",  # meshes; example-robot-data
}
T_BASE = transforms.from_xyz_rpy([0.3, -0.2, 0.5], [0.2, -0.1, 0.7])  # floating_base's body, set from Python


# --- fixtures ------------------------------------------------------------------------------------
def load(name: str) -> kinfk.Robot:
    path = ROBOTS_SHOWN[name]
    return kinfk.load(erd_share() / "example-robot-data/robots/panda_description/urdf/panda.urdf" if path == "panda" else path)


def floating(robot: kinfk.Robot) -> dict[str, np.ndarray] | None:
    return {"base_joint": T_BASE} if robot.floating_joints else None


@pytest.fixture(scope="module")
def viewers() -> Iterator[dict[str, tuple[kinfk.Robot, Viewer, np.ndarray]]]:
    """name -> (robot, its Viewer posed at a random start configuration, that configuration), made on first use."""
    made: dict[str, tuple[kinfk.Robot, Viewer, np.ndarray]] = {}
    yield made
    for _, viewer, _ in made.values():
        viewer.close()


def shown(viewers: dict[str, tuple[kinfk.Robot, Viewer, np.ndarray]], name: str) -> tuple[kinfk.Robot, Viewer, np.ndarray]:
    if name not in viewers:
        robot = load(name)
        viewer = Viewer(robot)
        start = random_q(robot, np.random.default_rng(SEED))
        viewer.update(start, floating=floating(robot))
        viewers[name] = (robot, viewer, start)
    return viewers[name]


# --- helpers -------------------------------------------------------------------------------------
def assert_page_is_fk(page: Page, robot: kinfk.Robot) -> float:
    """The page's matrix of every link equals Robot.fk at the page's configuration; returns the
    largest difference."""
    q = kinfk_q(page)
    expected = robot.fk(q, floating=floating(robot))
    actual = kinfk_poses(page)
    assert set(actual) == set(robot.link_names)
    errors = {link: float(np.abs(actual[link] - expected[link]).max()) for link in robot.link_names}
    assert max(errors.values()) <= PAGE_TOL, f"page vs Robot.fk, max abs difference per link: {errors}"
    return max(errors.values())


def slide_to(page: Page, robot: kinfk.Robot, q: np.ndarray) -> None:
    """Move every slider to ``q``: the first joint as a user would (playwright fills the range input),
    the others by setting their value and sending the input event; then check what the page read."""
    units = {name: slider_units(robot.joint(name).type, value) for name, value in zip(robot.joint_names, q, strict=True)}
    first = robot.joint_names[0]
    page.get_by_role("slider", name=first, exact=True).fill(repr(units[first]))
    move_sliders(page, {name: value for name, value in units.items() if name != first})
    got = kinfk_q(page)
    assert np.abs(got - q).max() <= Q_TOL, (got, q)


def slider_values(page: Page) -> list[float]:
    return page.evaluate("() => Array.from(document.querySelectorAll('#kinfk-joints input')).map((s) => s.valueAsNumber)")


# --- sliders -------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", list(ROBOTS_SHOWN))
def test_sliders_repose_the_live_page_as_robot_fk(
    page: Page, requests: list[str], viewers: dict[str, tuple[kinfk.Robot, Viewer, np.ndarray]], name: str
) -> None:
    robot, viewer, start = shown(viewers, name)
    page.goto(viewer.url)
    wait_kinfk(page, robot.model)
    assert np.abs(kinfk_q(page) - start).max() == 0.0  # the configuration Python sent, bit for bit
    assert_page_is_fk(page, robot)
    rng = np.random.default_rng(SEED + 1)
    for _ in range(3):
        slide_to(page, robot, random_q(robot, rng))
        assert_page_is_fk(page, robot)
    assert {urlparse(url).netloc for url in requests} == {urlparse(viewer.url).netloc}


@pytest.mark.parametrize("name", list(ROBOTS_SHOWN))
def test_sliders_repose_a_static_page_as_robot_fk(
    page: Page, requests: list[str], viewers: dict[str, tuple[kinfk.Robot, Viewer, np.ndarray]], name: str, tmp_path: Path
) -> None:
    robot, viewer, start = shown(viewers, name)
    out = tmp_path / f"{name}.html"
    out.write_text(viewer.static_html())
    page.goto(out.as_uri())
    wait_kinfk(page, robot.model)
    assert np.abs(kinfk_q(page) - start).max() == 0.0
    rng = np.random.default_rng(SEED + 2)
    for _ in range(3):
        slide_to(page, robot, random_q(robot, rng))
        assert_page_is_fk(page, robot)
    assert all(url.startswith(("file:", "data:", "blob:")) for url in requests), requests


def test_a_mimic_follower_moves_with_its_leader(page: Page, viewers: dict[str, tuple[kinfk.Robot, Viewer, np.ndarray]]) -> None:
    robot, viewer, _ = shown(viewers, "gripper")
    page.goto(viewer.url)
    wait_kinfk(page, robot.model)
    before = kinfk_poses(page)
    move_sliders(page, {"left_finger_joint": 31.0})  # millimetres
    after = kinfk_poses(page)
    for follower in ("right_finger", "thumb"):  # right = -left, thumb = 0.5 * right + 0.01
        assert np.abs(after[follower] - before[follower]).max() > 1e-3, follower
    assert_page_is_fk(page, robot)


SPIN = """<robot name="turntable"><link name="base"/><link name="rotor"/><link name="slider"/>
  <joint name="spin" type="continuous"><parent link="base"/><child link="rotor"/><axis xyz="0 0 1"/></joint>
  <joint name="lift" type="prismatic"><parent link="rotor"/><child link="slider"/><axis xyz="0 0 1"/>
    <limit lower="-0.2" upper="0.3" effort="1" velocity="1"/></joint>
</robot>"""


def assert_slider_ranges(page: Page, robot: kinfk.Robot) -> None:
    """Each slider spans its joint's limits (-pi..pi where unbounded) in degrees or millimetres, with a visible label."""
    for name, lower, upper in zip(robot.joint_names, *robot.limits, strict=True):
        slider = page.get_by_role("slider", name=name, exact=True)
        joint_type = robot.joint(name).type
        low, high = (float(slider.get_attribute(bound) or "nan") for bound in ("min", "max"))
        bounds = (lower if np.isfinite(lower) else -math.pi, upper if np.isfinite(upper) else math.pi)
        assert (low, high) == pytest.approx(tuple(slider_units(joint_type, v) for v in bounds), rel=1e-12), name
        assert page.get_by_text(name, exact=True).count() == 1, f"no visible label {name}"
    shown_text = page.locator("#kinfk-joints .kinfk-value").all_inner_texts()
    assert any(text.endswith(" mm") for text in shown_text) and any(text.endswith("°") for text in shown_text), shown_text


def test_sliders_span_the_limits_in_degrees_and_millimetres(
    page: Page, viewers: dict[str, tuple[kinfk.Robot, Viewer, np.ndarray]]
) -> None:
    robot, viewer, _ = shown(viewers, "linear_axis")
    page.goto(viewer.url)
    wait_kinfk(page, robot.model)
    assert_slider_ranges(page, robot)


def test_a_continuous_joint_spans_a_turn(page: Page) -> None:
    robot = kinfk.load_string(SPIN)
    with Viewer(robot) as viewer:
        viewer.update(np.array([2.5, 0.1]))
        page.goto(viewer.url)
        wait_kinfk(page, robot.model)
        assert_slider_ranges(page, robot)
        assert page.locator("#kinfk-joints .kinfk-value").all_inner_texts() == ["143.2°", "100.0 mm"]


# --- Python moves the page -----------------------------------------------------------------------
def wait_q(page: Page, q: np.ndarray) -> None:
    page.wait_for_function("(q) => kinfk.q().every((v, i) => v === q[i])", arg=[float(v) for v in q])


def test_update_moves_the_page_and_its_sliders_and_reaches_a_page_opened_later(chromium: Browser, page: Page) -> None:
    robot = load("gripper")
    rng = np.random.default_rng(SEED + 3)
    with Viewer(robot) as viewer:
        viewer.update(random_q(robot, rng))
        page.goto(viewer.url)
        wait_kinfk(page, robot.model)
        q = random_q(robot, rng)
        viewer.update(q)
        wait_q(page, q)
        assert slider_values(page) == pytest.approx(
            [slider_units(robot.joint(n).type, v) for n, v in zip(robot.joint_names, q, strict=True)]
        )
        assert_page_is_fk(page, robot)
        later = chromium.new_context(viewport=VIEWPORT)
        try:
            tab = later.new_page()
            tab.goto(viewer.url)
            wait_kinfk(tab, robot.model)
            wait_q(tab, q)
            assert_page_is_fk(tab, robot)
        finally:
            later.close()


def test_reset_returns_to_the_configuration_the_view_started_with(page: Page) -> None:
    robot = load("linear_axis")
    rng = np.random.default_rng(SEED + 4)
    start, moved = random_q(robot, rng), random_q(robot, rng)
    with Viewer(robot) as viewer:
        viewer.update(start)
        viewer.update(moved)  # Python moving the robot does not change where Reset goes
        page.goto(viewer.url)
        wait_kinfk(page, robot.model)
        wait_q(page, moved)
        slide_to(page, robot, random_q(robot, rng))
        page.get_by_role("button", name="Reset").click()
        wait_q(page, start)
        assert_page_is_fk(page, robot)


# --- the readout ---------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["gripper", "linear_axis"])
def test_readout_and_its_command_line_are_kinfk_pose(
    page: Page, viewers: dict[str, tuple[kinfk.Robot, Viewer, np.ndarray]], name: str, capsys: pytest.CaptureFixture[str]
) -> None:
    robot, viewer, _ = shown(viewers, name)
    page.goto(viewer.url)
    wait_kinfk(page, robot.model)
    slide_to(page, robot, random_q(robot, np.random.default_rng(SEED + 5)))
    for link in (robot.link_names[-1], robot.link_names[len(robot.link_names) // 2]):
        page.get_by_label("link", exact=True).select_option(link)
        readout = page.locator("#kinfk-pose").inner_text()
        words = shlex.split(page.get_by_label("kinfk pose command line").input_value())
        assert words[:5] == ["kinfk", "pose", robot.model.file, "--link", link]
        capsys.readouterr()
        assert main(words[1:]) == 0
        printed = capsys.readouterr().out.rstrip("\n")
        # the command's values are rounded to within 1e-9 of the page's (kinematics.js qText): a
        # 6-decimal number may then end one digit apart
        assert printed.splitlines()[0] == readout.splitlines()[0]
        numbers = [[float(w) for line in text.splitlines()[1:] for w in line.split()[1:]] for text in (printed, readout)]
        np.testing.assert_allclose(numbers[0], numbers[1], rtol=0, atol=PRINT_TOL + 1e-9)
        q_given = dict(word.split("=", 1) for word in words[6::2])
        assert list(q_given) == list(robot.joint_names)


def test_numbers_are_written_as_python_writes_them(
    page: Page, viewers: dict[str, tuple[kinfk.Robot, Viewer, np.ndarray]]
) -> None:
    _, viewer, _ = shown(viewers, "gripper")
    page.goto(viewer.url)
    page.wait_for_function("typeof kinfkMath !== 'undefined'")
    ties = [k / 2**7 for k in range(-300, 300)]  # 7 decimals exactly: round() goes to even, toFixed up
    near = [0.0000005, -0.0000005, 0.0000015, 1e-7, -1e-7, -4.9e-7, 5e-7, -0.0, 0.0, 1.0, -2.5, 123456.1234565, 1e15]
    values = [*ties, *near, *np.random.default_rng(SEED).normal(scale=3.0, size=500).tolist(), math.pi, -math.e]
    written = page.evaluate("(values) => values.map((v) => kinfkMath.fixed6(v))", values)
    assert written == [fmt([v]) for v in values]


def test_robot_names_show_as_text_never_as_html(page: Page) -> None:
    evil = "&lt;img src=x onerror=&quot;window.pwned=1&quot;&gt;"
    urdf = f"""<robot name="{evil}">
      <link name="base"/><link name="{evil}b"/>
      <joint name="{evil}j" type="revolute"><parent link="base"/><child link="{evil}b"/>
        <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
    </robot>"""
    robot = kinfk.load_string(urdf)
    with Viewer(robot) as viewer:
        viewer.update(np.zeros(1))
        viewer.show_findings(["<b onmouseover=window.pwned=2>finding</b>"])
        viewer.show_error("<img src=y onerror=window.pwned=3>")
        page.goto(viewer.url)
        wait_kinfk(page, robot.model)
        page.wait_for_function("() => !document.getElementById('kinfk-error').hidden")
        name = robot.joint_names[0]
        assert page.get_by_role("slider", name=name, exact=True).count() == 1
        assert page.locator("#kinfk-panel img, #kinfk-panel b").count() == 0
        assert page.locator("#kinfk-error").inner_text() == "<img src=y onerror=window.pwned=3>"
        assert page.locator("#kinfk-title").inner_text() == robot.name
        assert page.evaluate("() => window.pwned") is None


# --- what the server serves ----------------------------------------------------------------------
def test_the_live_page_is_meshcats_with_kinfks_panel(viewers: dict[str, tuple[kinfk.Robot, Viewer, np.ndarray]]) -> None:
    _, viewer, _ = shown(viewers, "gripper")
    port = urlparse(viewer.url).port
    assert port is not None
    for path, marker in (
        ("/static/", "kinfk-script"),
        ("/static/index.html", "kinfk-script"),
        ("/static/main.min.js", "MeshCat"),
    ):
        connection = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
        try:
            connection.request("GET", path, headers={"Host": f"127.0.0.1:{port}"})
            response = connection.getresponse()
            body = response.read().decode()
        finally:
            connection.close()
        assert response.status == 200 and marker in body, (path, response.status)
        if path != "/static/main.min.js":
            assert body.index("kinfk-script") < body.index("new MeshCat.Viewer(")
            assert (response.getheader("Cache-Control") or "").startswith("no-store")


# --- what the page is handed ---------------------------------------------------------------------
@pytest.mark.parametrize("name", ["gripper", "linear_axis", "floating_base"])
def test_the_chain_is_the_model_with_mimics_as_the_model_folds_them(name: str) -> None:
    robot = load(name)
    links = page_module.chain(robot, 7, {link: ("meshcat", "kinfk", link) for link in robot.link_names}, {})["links"]
    assert [link["name"] for link in links] == list(robot.link_names) and links[0]["parent"] == -1
    by_child = {link["name"]: link for link in links}
    for joint in robot.joints:
        link = by_child[joint.child]
        assert links[link["parent"]]["name"] == joint.parent and link["joint"] == joint.name
        assert link["C"] == joint.origin.reshape(16).tolist() and link["axis"] == joint.axis.tolist()  # -z stays -z
        if joint.type in ("fixed", "floating", "planar"):
            assert (link["kind"], link["index"]) == ("fixed" if joint.type == "fixed" else "free", -1)
            continue
        mimic = robot.model.mimic_of.get(joint.name, kinfk.Mimic(joint.name))
        assert (link["index"], link["scale"], link["shift"]) == (
            robot.joint_names.index(mimic.joint),
            mimic.multiplier,
            mimic.offset,
        )
    if name == "gripper":  # thumb = 0.5 * right + 0.01 and right = -left, folded by the model
        assert (by_child["thumb"]["scale"], by_child["thumb"]["shift"]) == (-0.5, 0.01)


def test_the_page_assets_are_small_and_shipped() -> None:
    folder = Path(page_module.__file__).parent
    assets = [folder / name for name in (*page_module.SCRIPTS, page_module.STYLE)]
    too_long = [f"{p.name}: {n} lines" for p in assets if (n := len(p.read_text().splitlines())) > 400]
    assert not too_long, too_long
    line = next(line for line in (REPO / "pyproject.toml").read_text().splitlines() if line.startswith('"kinfk.view" = ['))
    patterns = re.findall(r'"([^"]+)"', line.split("=", 1)[1].split("#")[0])
    assert all(any(fnmatch.fnmatch(p.name, pattern) for pattern in patterns) for p in assets), patterns
