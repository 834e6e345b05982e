"""``kinfk view FILE --watch``: edits on disk redraw the page, findings and load errors show in it.

The robot is a copy of robots/planar_2r.urdf in a temporary folder, served by a real ``kinfk view``
process and read by a real headless Chromium (tests/browser.py), all on loopback. Expected poses
are the library's FK of the edited file, never numbers read back from the page.
"""

from __future__ import annotations

import queue
import re
import subprocess
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from browser import WAIT_MS, scene_poses, wait_drawn, wait_for_pose
from playwright.sync_api import Browser, Page

import kinfk
from kinfk.cli import main

from conftest import ROBOTS, one_line, serve_view

PLANAR = ROBOTS / "planar_2r.urdf"
ELBOW_ORIGIN = '<origin xyz="1.0 0 0" rpy="0 0 0"/>'  # the elbow joint's, in planar_2r.urdf
ELBOW_DEG = 40  # where the test moves the elbow's slider (revolute sliders are in degrees)
TIMEOUT_S = 20.0  # generous: a wait that runs out is a failure, never a pass


@pytest.fixture
def page(chromium: Browser) -> Iterator[Page]:
    context = chromium.new_context()
    context.set_default_timeout(WAIT_MS)
    yield context.new_page()
    context.close()


class Stderr:
    """The lines a process writes to stderr, read on a thread as they come."""

    def __init__(self, proc: subprocess.Popen[str]) -> None:
        self._lines: queue.Queue[str] = queue.Queue()
        self.seen: list[str] = []
        assert proc.stderr is not None
        stream = proc.stderr
        self._reader = threading.Thread(target=lambda: [self._lines.put(line) for line in stream], daemon=True)
        self._reader.start()

    def rest(self) -> list[str]:
        """Every line seen, once the process has ended (its stderr closed)."""
        self._reader.join(timeout=TIMEOUT_S)
        while not self._lines.empty():
            self.seen.append(self._lines.get())
        return self.seen

    def wait_for(self, pattern: str) -> str:
        """The next line matching ``pattern``; fails after TIMEOUT_S with what was seen."""
        deadline = time.monotonic() + TIMEOUT_S
        while (left := deadline - time.monotonic()) > 0:
            try:
                line = self._lines.get(timeout=left)
            except queue.Empty:
                break
            self.seen.append(line)
            if re.search(pattern, line):
                return line
        pytest.fail(f"no stderr line matching {pattern!r} in {TIMEOUT_S} s; seen: {self.seen}")


def edited(original: str, old: str, new: str) -> str:
    assert original.count(old) == 1, old
    return original.replace(old, new)


def save(path: Path, text: str) -> None:
    """Write ``text`` as an editor saving in place does, truncating first."""
    with path.open("w") as handle:
        handle.write(text)


def move_slider(page: Page, joint: str, value: float) -> None:
    """Move the joint's slider as a user does (its value, then an input event)."""
    page.locator(f'input[aria-label="{joint}"]').evaluate(
        "(slider, value) => { slider.value = String(value); slider.dispatchEvent(new Event('input', {bubbles: true})); }", value
    )


def page_says(page: Page, text: str) -> None:
    page.wait_for_function("(text) => document.body.innerText.includes(text)", arg=text, timeout=WAIT_MS)


# --- usage ---------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("options", "said"),
    [
        (["--html", "out.html"], "--watch redraws a served page"),
        (["--trajectory", str(ROBOTS / "ur5_configs.csv")], "--watch and --trajectory cannot be combined"),
    ],
    ids=["html", "trajectory"],
)
def test_watch_with_a_one_off_output_is_a_usage_error(options: list[str], said: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["view", str(PLANAR), "--watch", *options]) == 2
    err = capsys.readouterr().err
    assert one_line(err) and said in err, err


# --- editing the file ----------------------------------------------------------------------------


def test_edits_redraw_the_page_and_a_broken_save_keeps_the_last_good_robot(tmp_path: Path, page: Page) -> None:
    urdf = tmp_path / "r.urdf"
    original = PLANAR.read_text()
    urdf.write_text(original)
    proc, url = serve_view(urdf, "--watch", "--port", "0")
    try:
        stderr = Stderr(proc)
        page.goto(url)
        robot = kinfk.load(urdf)
        wait_drawn(page, robot.model)
        wait_for_pose(page, robot.fk(np.zeros(robot.dof)))
        move_slider(page, "elbow", ELBOW_DEG)
        q = {"shoulder": 0.0, "elbow": np.radians(ELBOW_DEG)}
        wait_for_pose(page, robot.fk(q))

        longer = edited(original, ELBOW_ORIGIN, '<origin xyz="1.25 0 0.1" rpy="0 0 0"/>')
        save(urdf, longer)
        stderr.wait_for(r"reloaded .*r\.urdf \(0 findings\)")
        robot = kinfk.load(urdf)
        wait_for_pose(page, robot.fk(q))  # the new robot, the slider where the user left it
        assert page.locator('input[aria-label="elbow"]').input_value() == str(ELBOW_DEG)

        save(urdf, edited(longer, '<robot name="planar_2r">', '<robot name="planar_2r"><link'))
        error = stderr.wait_for(r"not well-formed XML").removeprefix("kinfk: ").strip()
        page_says(page, error)
        kept = scene_poses(page, list(robot.link_names))
        expected = robot.fk(q)
        assert max(float(np.abs(kept[link] - expected[link]).max()) for link in robot.link_names) < 1e-6

        save(urdf, edited(original, '<mass value="2.0"/>', '<mass value="-2.0"/>'))  # back, with an error that does not block
        stderr.wait_for(r"reloaded .*r\.urdf \(1 finding\)")
        robot = kinfk.load(urdf)
        wait_for_pose(page, robot.fk(q))
        page_says(page, f"{urdf}:22: error mass-negative link 'base': mass -2.0 is negative")
        assert page.evaluate("(text) => !document.body.innerText.includes(text)", error), "the error is still shown"
    finally:
        proc.terminate()
        code = proc.wait(timeout=TIMEOUT_S)
    assert code == 0
    reloads = [line for line in stderr.rest() if "reloaded" in line or "not well-formed" in line]
    assert len(reloads) == 3, f"three saves, three reloads; stderr: {stderr.seen}"


XACRO_NS = 'xmlns:xacro="http://www.ros.org/wiki/xacro"'
TRIANGLE_STL = (
    "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n"
)


def test_an_included_file_or_a_mesh_that_changes_reloads(tmp_path: Path) -> None:
    (tmp_path / "meshes").mkdir()
    mesh = tmp_path / "meshes" / "part.stl"
    mesh.write_text(TRIANGLE_STL)
    part = tmp_path / "part.xacro"
    part.write_text(
        f'<robot {XACRO_NS}><link name="part"><visual><geometry><mesh filename="meshes/part.stl"/></geometry></visual></link></robot>'
    )
    top = tmp_path / "r.urdf.xacro"
    top.write_text(f'<robot name="r" {XACRO_NS}><xacro:include filename="part.xacro"/></robot>')
    proc, _ = serve_view(top, "--watch", "--port", "0")
    try:
        stderr = Stderr(proc)
        save(part, part.read_text().replace('"part"', '"part2"'))
        stderr.wait_for(r"reloaded .*r\.urdf\.xacro \(0 findings\)")
        save(mesh, "")  # an empty mesh: a finding, and the rest still draws
        stderr.wait_for(r"reloaded .*r\.urdf\.xacro \(1 finding\)")
    finally:
        proc.terminate()
        code = proc.wait(timeout=TIMEOUT_S)
    assert code == 0
