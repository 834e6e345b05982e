"""Dragging a link in kinfk view (kinfk/view/drag.js, drag.py): the joints follow by robot.ik, in a
real headless Chromium.

A drag is real pointer events (playwright's mouse: CDP Input.dispatchMouseEvent) on the handle
where the page draws it, or for a pose the test picks, the page's hook that the pointer's handler
calls (``kinfk.drag.to``). The dropped pose is then checked against yourdfpy's forward kinematics
at the joint values the page's sliders hold (yourdfpy folds a mimic joint's leader as URDF says),
and every joint, mimic followers too, against its URDF limits. Servers bind 127.0.0.1 and are
closed by the module; static pages load from file://.
"""

from __future__ import annotations

import asyncio
import concurrent.futures
import contextlib
import io
import json
import shlex
import signal
import threading
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import umsgpack
import yourdfpy
from browser import WAIT_MS, kinfk_poses, kinfk_q, random_q, wait_kinfk
from playwright.sync_api import Frame, Page
from tornado.httpclient import HTTPRequest
from tornado.websocket import websocket_connect

import kinfk
from kinfk.cli import main
from kinfk.model import RobotModel
from kinfk.view import Viewer, drag

from conftest import ROBOTS, SEED, serve_view

UR5, GRIPPER = ROBOTS / "ur5.urdf", ROBOTS / "gripper.urdf"
POSE_TOL = 1e-5  # the issue's: the link at the dropped pose within 1e-5 (m; rad)
TEXT_TOL = 1e-9  # the kinfk ik line's numbers (9 decimals) against what the page sent Python
CLI_TOL = 1e-7  # kinfk ik run from the line's seed (its values to 1e-9) against the page's q
PIXEL_TOL = 1.0  # where the dropped handle is on screen against where the pointer let go


# --- oracle ---------------------------------------------------------------------------------------
def yourdfpy_pose(path: Path, q: np.ndarray, link: str) -> np.ndarray:
    """``T_root_link`` by yourdfpy at ``q`` (its actuated joints are kinfk's joint_names here)."""
    urdf = yourdfpy.URDF.load(str(path), build_scene_graph=True, load_meshes=False, build_collision_scene_graph=False)
    urdf.update_cfg(np.asarray(q, dtype=float))
    return np.array(urdf.get_transform(frame_to=link, frame_from=urdf.base_link))


def rotation_angle(R: np.ndarray) -> float:
    return float(np.arccos(np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0)))


def rpy_matrix(xyz: list[float], rpy: list[float]) -> np.ndarray:
    """R_z(yaw) R_y(pitch) R_x(roll) written here from the three rotations (URDF's convention)."""
    (cr, sr), (cp, sp), (cy, sy) = ((np.cos(a), np.sin(a)) for a in rpy)
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = Rz @ Ry @ Rx, xyz
    return T


def assert_within_limits(path: Path, q: np.ndarray) -> None:
    """Every joint of the file, mimic followers included (multiplier * leader + offset), inside its
    <limit> as yourdfpy reads it."""
    urdf = yourdfpy.URDF.load(str(path), build_scene_graph=False, load_meshes=False, build_collision_scene_graph=False)
    value = dict(zip(urdf.actuated_joint_names, q, strict=True))
    for _ in urdf.joint_map:  # a mimic of a mimic takes two passes
        for name, joint in urdf.joint_map.items():
            if joint.mimic is not None and joint.mimic.joint in value:
                value[name] = joint.mimic.multiplier * value[joint.mimic.joint] + joint.mimic.offset
    for name, v in value.items():
        limit = urdf.joint_map[name].limit
        assert limit.lower <= v <= limit.upper, f"{name} at {v} outside [{limit.lower}, {limit.upper}]"


# --- the page -------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def viewers() -> Iterator[dict[Path, Viewer]]:
    made: dict[Path, Viewer] = {}
    yield made
    for viewer in made.values():
        viewer.close()


def served(viewers: dict[Path, Viewer], path: Path) -> Viewer:
    if path not in viewers:
        robot = kinfk.load(path)
        viewers[path] = Viewer(robot)
        viewers[path].update(random_q(robot, np.random.default_rng(SEED)) if path == UR5 else [0.4, 0.01])
    return viewers[path]


def open_live(page: Page | Frame, viewer: Viewer) -> None:
    if isinstance(page, Page):
        page.goto(viewer.url)
    wait_live(page, viewer.robot.model)


def wait_live(page: Page | Frame, model: RobotModel) -> None:
    """Until the page is drawn, its websocket open and the handle shown."""
    wait_kinfk(page, model)
    page.wait_for_function("viewer.connection && viewer.connection.readyState === WebSocket.OPEN", timeout=WAIT_MS)
    page.wait_for_function("kinfk.drag.shown()", timeout=WAIT_MS)


def iframe(page: Page) -> Frame:
    element = page.wait_for_selector("iframe")
    frame = element.content_frame() if element is not None else None
    assert frame is not None
    return frame


def wait_dropped(page: Page | Frame) -> dict[str, Any]:
    page.wait_for_function("!kinfk.drag.busy() && kinfk.drag.done() !== null", timeout=WAIT_MS)
    done: dict[str, Any] = page.evaluate("kinfk.drag.done()")
    return done


def command_words(page: Page | Frame) -> list[str]:
    return shlex.split(page.locator("#kinfk-command").input_value())


def assert_dropped(page: Page | Frame, path: Path, link: str) -> tuple[np.ndarray, np.ndarray]:
    """The drag is over: the sliders' q puts ``link`` at the dropped pose (yourdfpy) within the
    limits, the page draws it there, and the Command box asks kinfk ik for that pose from the seed
    Python used. Returns (target, q)."""
    done = wait_dropped(page)
    assert done["link"] == link and "error" not in done and done["success"] is True, done
    target, q = np.array(done["target"]).reshape(4, 4), kinfk_q(page)
    np.testing.assert_array_equal(q, done["q"])  # the sliders hold the answer
    T = yourdfpy_pose(path, q, link)
    assert np.abs(T[:3, 3] - target[:3, 3]).max() <= POSE_TOL
    assert rotation_angle(T[:3, :3].T @ target[:3, :3]) <= POSE_TOL
    assert_within_limits(path, q)
    assert np.abs(kinfk_poses(page)[link] - T).max() <= POSE_TOL  # drawn there (the page's own chain)
    words = command_words(page)
    at = {word: k for k, word in enumerate(words)}
    assert words[:2] == ["kinfk", "ik"] and Path(words[2]).resolve() == path.resolve(), words
    assert words[at["--link"] + 1] == link
    xyz = [float(v) for v in words[at["--xyz"] + 1 : at["--xyz"] + 4]]
    rpy = [float(v) for v in words[at["--rpy"] + 1 : at["--rpy"] + 4]]
    assert np.abs(rpy_matrix(xyz, rpy) - target).max() <= TEXT_TOL  # the line asks for the pose solved
    seed = [w.split("=", 1)[1] for k, w in enumerate(words) if words[k - 1] == "-q"]
    given = [np.radians(float(s.removesuffix("deg"))) if s.endswith("deg") else float(s) for s in seed]
    np.testing.assert_allclose(given, done["seed"], rtol=0, atol=TEXT_TOL)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):  # the line, run: kinfk ik finds the same q for the same pose
        assert main([*words[1:], "--json"]) == 0
    printed = json.loads(out.getvalue())
    np.testing.assert_array_equal(printed["target"], target)
    np.testing.assert_allclose(list(printed["joints"].values()), q, rtol=0, atol=CLI_TOL)
    return target, q


def pointer_drag(page: Page, link: str, pixels: float, modifier: str | None = None) -> tuple[float, float]:
    """Press on the handle's centre, move ``pixels`` towards the robot's base on screen (a pose
    within reach: away from it, a stretched arm soon has none) in steps, let go; where it let go."""
    poses = kinfk_poses(page)
    x, y = page.evaluate("(p) => kinfk.drag.screen(p)", poses[link][:3, 3].tolist())
    bx, by = page.evaluate("(p) => kinfk.drag.screen(p)", poses[next(iter(poses))][:3, 3].tolist())
    norm = float(np.hypot(bx - x, by - y))
    end = (x + pixels * (bx - x) / norm, y + pixels * (by - y) / norm)
    hit = "(p) => [document.elementFromPoint(...p)].map((e) => e && e.tagName)[0]"
    assert page.evaluate(hit, [x, y]) == page.evaluate(hit, list(end)) == "CANVAS"  # the view, not the panel
    if modifier:
        page.keyboard.down(modifier)
    page.mouse.move(x, y)
    page.mouse.down()
    page.mouse.move(*end, steps=8)
    page.mouse.up()
    if modifier:
        page.keyboard.up(modifier)
    return end


def test_dragging_the_handle_moves_the_link_to_the_dropped_pose(page: Page, viewers: dict[Path, Viewer]) -> None:
    viewer = served(viewers, UR5)
    open_live(page, viewer)
    assert page.locator("#kinfk-link").input_value() == "tool0"
    before = kinfk_poses(page)["tool0"]
    camera_before = page.evaluate("viewer.camera.position.toArray()")
    end = pointer_drag(page, "tool0", 45)
    target, q = assert_dropped(page, UR5, "tool0")
    assert page.evaluate("kinfk.drag.sent()") >= 2  # moves on the way, then the drop
    assert np.abs(target[:3, 3] - before[:3, 3]).max() > 0.02  # it moved visibly, ...
    assert np.abs(target[:3, :3] - before[:3, :3]).max() <= 1e-8  # ... turning not at all
    shown = page.evaluate("(p) => kinfk.drag.screen(p)", target[:3, 3].tolist())
    assert np.hypot(shown[0] - end[0], shown[1] - end[1]) <= PIXEL_TOL  # under the pointer it let go at
    assert page.evaluate("viewer.camera.position.toArray()") == camera_before  # the camera stayed
    assert page.locator("#kinfk-drag").inner_text().startswith("Reached in")
    values = page.evaluate("() => Array.from(document.querySelectorAll('#kinfk-joints input')).map((s) => s.valueAsNumber)")
    np.testing.assert_allclose(values, np.degrees(q), rtol=0, atol=1e-9)  # the sliders moved
    xyz_shown = [float(v) for v in page.locator("#kinfk-pose").inner_text().splitlines()[1].split()[1:]]
    np.testing.assert_allclose(xyz_shown, target[:3, 3], rtol=0, atol=POSE_TOL + 5e-7)  # the pose panel followed


def test_shift_dragging_turns_the_link_about_its_origin(page: Page, viewers: dict[Path, Viewer]) -> None:
    viewer = served(viewers, UR5)
    open_live(page, viewer)
    before = kinfk_poses(page)["tool0"]
    pointer_drag(page, "tool0", 35, modifier="Shift")
    target, _ = assert_dropped(page, UR5, "tool0")
    assert np.abs(target[:3, 3] - before[:3, 3]).max() <= 1e-9  # the origin stays (to the 9 decimals sent)
    assert rotation_angle(before[:3, :3].T @ target[:3, :3]) > 0.1


def test_moves_while_python_answers_are_dropped_but_the_drop_is_solved(page: Page) -> None:
    robot = kinfk.load(UR5)
    with Viewer(robot) as viewer:
        viewer.update(random_q(robot, np.random.default_rng(SEED + 1)))
        asked: list[dict[str, Any]] = []
        dropped = threading.Event()

        def late(request: dict[str, Any]) -> dict[str, Any]:  # Python's first answer only once the pointer has let go
            asked.append(request)
            assert dropped.wait(WAIT_MS / 1000)
            return viewer._answer_ik(request)

        assert viewer._server is not None
        viewer._server.answer("ik", late)
        open_live(page, viewer)
        pointer_drag(page, "tool0", 40)  # 8 moves and the drop
        dropped.set()
        target, _ = assert_dropped(page, UR5, "tool0")
        assert len(asked) == 2, len(asked)  # the first move, then the one waiting when it was answered: the drop
        assert asked[-1]["target"] == target.reshape(-1).tolist()


def test_only_the_page_that_dragged_moves(page: Page, viewers: dict[Path, Viewer]) -> None:
    viewer = served(viewers, UR5)
    other = page.context.new_page()
    open_live(other, viewer)
    open_live(page, viewer)
    T = kinfk_poses(page)["tool0"]
    T[:3, 3] += [0.0, 0.02, -0.02]
    page.evaluate("(T) => kinfk.drag.to(T)", T.reshape(-1).tolist())
    assert_dropped(page, UR5, "tool0")
    later = page.context.new_page()  # opened after the drag: the configuration Python sent
    open_live(later, viewer)
    for tab in (other, later):
        np.testing.assert_array_equal(kinfk_q(tab), [viewer._q[name] for name in viewer.robot.joint_names])
        assert tab.evaluate("kinfk.drag.done()") is None
    assert not np.array_equal(kinfk_q(page), kinfk_q(other))


def test_kinfk_view_drags_and_after_a_reload_drags_the_new_robot(page: Page, tmp_path: Path) -> None:
    urdf = tmp_path / "ur5.urdf"
    urdf.write_text(UR5.read_text())
    proc, url = serve_view(urdf, "--watch", "--port", "0", "-q", "elbow_joint=60deg")
    try:
        robot = kinfk.load(urdf)
        page.goto(url)
        wait_live(page, robot.model)
        for generation, offset in ((1, [0.02, 0.0, -0.01]), (2, [0.0, -0.02, 0.01])):
            page.wait_for_function(f"kinfk.generation() === {generation}")
            T = kinfk_poses(page)["tool0"]
            T[:3, 3] += offset
            page.evaluate("(T) => kinfk.drag.to(T)", T.reshape(-1).tolist())
            assert_dropped(page, urdf, "tool0")
            urdf.write_text(UR5.read_text() + "<!-- saved again -->\n")  # --watch redraws: generation 2
    finally:
        proc.send_signal(signal.SIGINT)
        proc.communicate(timeout=10)


def test_a_link_moved_by_a_mimic_joint_reaches_a_pose_the_test_picks(page: Page, viewers: dict[Path, Viewer]) -> None:
    viewer = served(viewers, GRIPPER)
    open_live(page, viewer)
    page.locator("#kinfk-link").select_option("right_finger")  # right_finger_joint mimics the left one (x -1)
    page.wait_for_function("kinfk.drag.shown()")
    wanted = np.array([-1.1, 0.03])  # another wrist angle and finger opening, within the limits
    target = yourdfpy_pose(GRIPPER, wanted, "right_finger")
    page.evaluate("(T) => kinfk.drag.to(T)", target.reshape(-1).tolist())
    dropped, q = assert_dropped(page, GRIPPER, "right_finger")
    assert np.abs(dropped - target).max() <= TEXT_TOL  # the hook's pose, rounded to 9 decimals
    np.testing.assert_allclose(q, wanted, rtol=0, atol=1e-4)  # the one configuration with that pose


def test_an_unreachable_drop_shows_the_closest_configuration_within_the_limits(page: Page, viewers: dict[Path, Viewer]) -> None:
    viewer = served(viewers, GRIPPER)
    open_live(page, viewer)
    page.locator("#kinfk-link").select_option("left_finger")
    target = yourdfpy_pose(GRIPPER, np.array([0.2, 0.02]), "left_finger")
    target[2, 3] += 0.05  # no joint lifts the finger
    page.evaluate("(T) => kinfk.drag.to(T)", target.reshape(-1).tolist())
    done = wait_dropped(page)
    assert done["success"] is False and done["position_error"] > 0.04, done
    assert_within_limits(GRIPPER, kinfk_q(page))
    assert page.locator("#kinfk-drag").inner_text().startswith("Not reached")


def test_the_root_link_has_no_handle(page: Page, viewers: dict[Path, Viewer]) -> None:
    viewer = served(viewers, UR5)
    open_live(page, viewer)
    page.locator("#kinfk-link").select_option("base_link")
    assert not page.evaluate("kinfk.drag.shown()")
    assert page.locator("#kinfk-drag").inner_text() == "No joint moves base_link: nothing to drag."


def test_jupyters_live_view_drags_too(page: Page, viewers: dict[Path, Viewer]) -> None:
    viewer = served(viewers, UR5)
    page.set_content(viewer._repr_html_())  # what a notebook cell shows: the live page in an iframe
    frame = iframe(page)
    open_live(frame, viewer)
    T = kinfk_poses(frame)["tool0"]
    T[:3, 3] += [0.02, -0.03, 0.01]
    frame.evaluate("(T) => kinfk.drag.to(T)", T.reshape(-1).tolist())
    assert_dropped(frame, UR5, "tool0")


@pytest.mark.parametrize("how", ["--html", "show(static=True)"])
def test_a_static_page_has_no_handle_and_says_so(page: Page, viewers: dict[Path, Viewer], tmp_path: Path, how: str) -> None:
    robot = kinfk.load(UR5)
    if how == "--html":
        out = tmp_path / "ur5.html"
        assert main(["view", str(UR5), "--html", str(out)]) == 0
        page.goto(out.as_uri())
        where: Page | Frame = page
    else:
        page.set_content(served(viewers, UR5).show(static=True).data)
        where = iframe(page)
    wait_kinfk(where, robot.model)
    assert not where.evaluate("kinfk.drag.shown()")
    note = where.locator("#kinfk-drag").inner_text()
    assert note.startswith("Dragging tool0 needs the live page") and "snapshot" in note, note


def test_the_ik_lines_numbers_read_back_as_sent(page: Page, tmp_path: Path) -> None:
    """number(): 9 decimals, no exponent (argparse takes -1e-07 for an option), no -0; seedText():
    the shortest -q text kinfk reads back within 1e-9 and inside the box, else radians exactly."""
    robot = kinfk.load(GRIPPER)
    with Viewer(robot, serve=False) as viewer:
        viewer.update([0.0, 0.0])
        (tmp_path / "page.html").write_text(viewer.static_html())
    page.goto((tmp_path / "page.html").as_uri())
    wait_kinfk(page, robot.model)
    numbers = page.evaluate("(vs) => vs.map(kinfkDrag.number)", [-1e-7, -0.0, 1.5, 2.0, 1e-10, -2.0000000004, 123.4567890126])
    assert numbers == ["-0.0000001", "0", "1.5", "2", "0", "-2", "123.456789013"]
    revolute, prismatic = {"type": "revolute"}, {"type": "prismatic"}
    cases = [
        (revolute, 0.4, -0.5, 0.5, "22.9183118deg"),
        (revolute, 0.5, -0.5, 0.5, "0.5"),  # 28.6478898deg reads 0.50000000075: outside
        (revolute, -0.5, -0.5, None, "-0.5"),  # -28.6478898deg reads -0.50000000075: outside
        (revolute, -0.5, None, 0.5, "-28.6478898deg"),
        (revolute, 1.0, None, None, "57.2957795deg"),
        (prismatic, 0.04, 0.0, 0.04, "0.04"),
        (prismatic, 1e-12, 0.0, 0.04, "0"),
    ]
    for joint, value, lower, upper, text in cases:
        assert page.evaluate("(a) => kinfkDrag.seedText(...a)", [joint, value, lower, upper]) == text, (value, lower, upper)
        read = np.radians(float(text.removesuffix("deg"))) if text.endswith("deg") else float(text)
        assert abs(read - value) <= TEXT_TOL and (lower is None or read >= lower) and (upper is None or read <= upper)


# --- Python's side, without a browser -------------------------------------------------------------
def test_the_server_answers_the_asking_socket_only_and_drops_what_is_no_request() -> None:
    """Two websocket clients of a served Viewer; one sends garbage, a request of an unknown kind, a
    request too long, then an IK request: it alone gets the answer, and its connection stays open."""
    robot = kinfk.load(UR5)
    target = yourdfpy_pose(UR5, np.full(6, 0.3), "tool0")
    ik = json.dumps(
        {
            "kinfk": "ik",
            "request": {"id": 7, "generation": 1, "link": "tool0", "target": target.reshape(-1).tolist(), "q": [0.25] * 6},
        }
    )
    junk = ['{"kinfk": ', "[1, 2]", '{"kinfk": "nope", "request": 1}', '{"kinfk": "ik", "request": "' + "x" * 70_000 + '"}']

    async def talk(url: str) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
        host = url.split("/")[2]
        asker, other = [await websocket_connect(HTTPRequest(url, headers={"Host": host})) for _ in range(2)]
        for text in [*junk, ik]:
            await asker.write_message(text)
        heard: list[list[dict[str, Any]]] = [[], []]
        for k, client in enumerate((asker, other)):
            while True:  # the scene replayed on connecting, then (the asker) the answer
                try:
                    data = await asyncio.wait_for(client.read_message(), timeout=1.0 if k else WAIT_MS / 1000)
                except TimeoutError:
                    break
                assert isinstance(data, bytes), "the server closed the connection"
                command = umsgpack.unpackb(data)
                if command.get("path", "").startswith("/kinfk-page/ik"):
                    heard[k].append(command["value"])
                    break
        asker.close()
        other.close()
        return heard[0], heard[1]

    with Viewer(robot, port=0) as viewer:
        viewer.update(np.zeros(6))
        url = viewer.url.replace("http://", "ws://").removesuffix("static/")
        with concurrent.futures.ThreadPoolExecutor(1) as thread:  # its own event loop: playwright's runs in this thread
            asked, overheard = thread.submit(asyncio.run, talk(url)).result(timeout=2 * WAIT_MS / 1000)
    assert [(a["id"], a["success"]) for a in asked] == [(7, True)] and overheard == []


def test_the_answer_reaches_the_target_from_a_seed_outside_the_limits() -> None:
    robot = kinfk.load(GRIPPER)
    target = yourdfpy_pose(GRIPPER, np.array([0.5, 0.01]), "right_finger")
    request = {"id": 3, "generation": 1, "link": "right_finger", "target": target.reshape(-1).tolist(), "q": [0.4, -0.01]}
    reply = drag.answer(robot, 1, request)
    assert reply["id"] == 3 and reply["success"] is True, reply
    assert reply["seed"] == [0.4, 0.0]  # the finger clipped onto its limit
    assert np.abs(yourdfpy_pose(GRIPPER, np.array(reply["q"]), "right_finger") - target).max() <= POSE_TOL
    assert (reply["lower"], reply["upper"]) == ([-3.14159265358979, 0.0], [3.14159265358979, 0.04])


def test_the_answer_holds_a_floating_base_where_python_set_it() -> None:
    path = ROBOTS / "floating_base.urdf"
    robot = kinfk.load(path)
    T_world_body = rpy_matrix([0.3, -0.2, 0.5], [0.2, -0.1, 0.7])
    urdf = yourdfpy.URDF.load(str(path), build_scene_graph=True, load_meshes=False, build_collision_scene_graph=False)
    urdf.update_cfg({"arm_joint": 0.6, "camera_tilt": -0.4})
    target = T_world_body @ urdf.get_transform(frame_to="camera", frame_from="body")
    with Viewer(robot, serve=False) as viewer:
        viewer.update([0.1, 0.2], floating={"base_joint": T_world_body})
        reply = viewer._answer_ik(
            {"id": 1, "generation": 1, "link": "camera", "target": target.reshape(-1).tolist(), "q": [0.1, 0.2]}
        )
    assert reply["success"] is True and abs(reply["q"][1] + 0.4) <= POSE_TOL, reply  # camera_tilt; arm_joint moves no camera


# A follower whose limits narrow its leader's: lead in [-1, 1] by its own limits, in [-0.5, 0.5]
# for follow = 2 lead to stay in [-1, 1]. The page's slider spans [-1, 1].
NARROWED = """<robot name="narrowed">
  <link name="a"/><link name="b"/><link name="c"/>
  <joint name="lead" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="follow" type="revolute"><parent link="b"/><child link="c"/><origin xyz="0.1 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/><mimic joint="lead" multiplier="2"/></joint>
</robot>"""


def test_a_seed_outside_a_mimic_followers_limits_is_clipped_into_them(tmp_path: Path) -> None:
    path = tmp_path / "narrowed.urdf"
    path.write_text(NARROWED)
    robot = kinfk.load(path)
    target = yourdfpy_pose(path, np.array([-0.3]), "c")
    request = {"id": 1, "generation": 1, "link": "c", "target": target.reshape(-1).tolist(), "q": [0.8]}  # follow at 1.6
    reply = drag.answer(robot, 1, request)
    assert reply["seed"] == [0.5] and (reply["lower"], reply["upper"]) == ([-0.5], [0.5]), reply
    assert reply["success"] is True and abs(reply["q"][0] + 0.3) <= POSE_TOL, reply
    assert_within_limits(path, np.array(reply["q"]))


# A UR5 stretched towards a pose a little out of its reach (a pointer drag's, recorded): the
# closest configuration from the seed is 0.64 mm away; robot.ik's restarts end 3e-10 m nearer in
# one with every wrist joint turned by more than a radian.
STRETCHED_SEED = [
    0.5203253557562426,
    2.528893514812209,
    -0.2726903997584587,
    -1.9098354725146989,
    0.4061933858082934,
    -0.42269553772315405,
]
STRETCHED_TARGET = [
    [0.9837162025984003, 0.11950288323121978, 0.13424415683674437, 0.591476013],
    [0.1483616550368326, -0.11833265273651856, -0.9818279903379565, 0.05439717],
    [-0.10144580848963079, 0.9857567875473969, -0.13413539333122035, -0.617554554],
    [0.0, 0.0, 0.0, 1.0],
]


def test_out_of_reach_the_sliders_stay_near_unless_a_restart_comes_clearly_closer() -> None:
    robot = kinfk.load(UR5)
    ask = {"id": 1, "generation": 1, "link": "tool0", "target": np.reshape(STRETCHED_TARGET, -1).tolist(), "q": STRETCHED_SEED}
    reply = drag.answer(robot, 1, ask)
    assert reply["success"] is False and 5e-4 < reply["position_error"] < 1e-3, reply
    assert np.abs(np.array(reply["q"]) - STRETCHED_SEED).max() < 0.5  # no jump
    restarted = robot.ik("tool0", np.array(STRETCHED_TARGET), q0=STRETCHED_SEED)
    assert np.abs(restarted.q - STRETCHED_SEED).max() > 1.0  # the jump avoided
    # 0.4 m further out than the tool is: from the seed alone 0.26 m short; restarts find 0.09 m
    seed = random_q(robot, np.random.default_rng(SEED))
    target = yourdfpy_pose(UR5, seed, "tool0")
    target[:3, 3] *= (np.linalg.norm(target[:3, 3]) + 0.4) / np.linalg.norm(target[:3, 3])
    reply = drag.answer(robot, 1, {**ask, "target": target.reshape(-1).tolist(), "q": seed.tolist()})
    assert reply["success"] is False and reply["position_error"] < 0.1, reply
    assert np.abs(yourdfpy_pose(UR5, np.array(reply["q"]), "tool0")[:3, 3] - target[:3, 3]).max() < 0.1
    assert_within_limits(UR5, np.array(reply["q"]))


@pytest.mark.parametrize(
    ("change", "error"),
    [
        ({"generation": 0}, "drawn before this one"),
        ({"link": "nose"}, "no link 'nose' in gripper"),
        ({"link": ["palm"]}, "no link"),
        ({"target": [1.0] * 15}, "target: expected 16 numbers"),
        ({"target": [float("nan")] * 16}, "target: expected finite numbers"),
        ({"target": [True] * 16}, "target: expected 16 numbers"),
        ({"target": np.diag([2.0, 1, 1, 1]).reshape(-1).tolist()}, "ik: "),  # not a rotation: robot.ik says why
        ({"q": [0.0]}, "q: expected 2 numbers"),
    ],
)
def test_a_bad_request_is_answered_with_its_reason(change: dict[str, Any], error: str) -> None:
    robot = kinfk.load(GRIPPER)
    request = {"id": 1, "generation": 1, "link": "palm", "target": np.eye(4).reshape(-1).tolist(), "q": [0.0, 0.0], **change}
    reply = drag.answer(robot, 1, request)
    assert set(reply) == {"id", "generation", "error"} and error in reply["error"], reply
    assert "\n" not in reply["error"]
    assert drag.answer(robot, 1, "not an object")["error"] == "the request is not an object"
