"""Shared test constants and locations. Tolerances and seeds are defined here once."""

from __future__ import annotations

import importlib.metadata
import pathlib
import queue
import re
import subprocess
import sys
import threading
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest

import kinfk
from kinfk.solver import choice

REPO = pathlib.Path(__file__).resolve().parents[1]
ROBOTS = REPO / "robots"
# Tolerances and the seed, defined once for every test.
# ORACLE_TOL: max abs difference of any entry (metres, radians, rotation entries: all O(1)) between
# kinfk and a float64 value from outside it: yourdfpy, pinocchio, a closed form or hand-written
# decimals (0.225 against xacro's 0.75*0.3), or a printed number at full precision.
ORACLE_TOL = 1e-12
PRINT_TOL = 1e-6  # text output has 6 decimals: each printed number is off by at most 5e-7
PAGE_TOL = 1e-9  # the viewer's page evaluates the chain in float64 JavaScript: max |page - Robot.fk| per entry
# Looser, for float32 storage (glTF node matrices and vertices, exported meshes, three.js
# animation keyframes): a float32 of a metre-sized robot is about 1e-7 m off.
FLOAT32_TOL = 1e-6
SEED = 20261213  # every seeded draw: numpy default_rng, random.Random and hypothesis' @seed (plus k for a k-th draw)
# Debian's check_urdf (liburdfdom-tools: urdfdom 3); the test extra's pinocchio puts urdfdom 6's
# check_urdf first on an activated venv's PATH, so the tests that compare with urdfdom 3 name it.
CHECK_URDF_3 = "/usr/bin/check_urdf"


# A robot file with one error (a zero axis on a revolute joint), for exit-code tests.
ZERO_AXIS_URDF = """<robot name="r">
<link name="a"/>
<link name="b"/>
<joint name="j" type="revolute">
<parent link="a"/><child link="b"/><axis xyz="0 0 0"/><limit lower="0" upper="1" effort="1" velocity="1"/>
</joint>
</robot>
"""


# A child's peak resident memory, read inside it: ru_maxrss (os.wait4, getrusage) starts from the
# parent's resident set at the fork (Linux keeps the high-water mark of the memory the child
# dropped at exec), so from a 600 MB pytest process every child "peaks" at 600 MB. VmHWM in
# /proc/self/status is the high-water mark of the program's own memory, after exec.
PEAK_LAUNCHER = """
import atexit, resource, runpy, sys
report, cap = sys.argv[1], int(sys.argv[2])
if cap:
    resource.setrlimit(resource.RLIMIT_AS, (cap, cap))
def write_peak():
    with open("/proc/self/status") as status:
        kb = next(line for line in status if line.startswith("VmHWM:")).split()[1]
    with open(report, "w") as out:
        out.write(kb)
atexit.register(write_peak)
sys.argv = ["kinfk", *sys.argv[3:]]
runpy.run_module("kinfk", run_name="__main__", alter_sys=True)
"""


def kinfk_with_peak(args: list[str], report: pathlib.Path, cap_bytes: int = 0) -> list[str]:
    """The command line of ``python -m kinfk ARGS`` (address space capped at ``cap_bytes``, 0: not
    capped) that writes its peak resident memory in kB to ``report`` as it exits (:func:`peak_mb`)."""
    return [sys.executable, "-c", PEAK_LAUNCHER, str(report), str(cap_bytes), *args]


def peak_mb(report: pathlib.Path) -> float:
    """What :func:`kinfk_with_peak` wrote, in MB; infinite when the process died before writing it."""
    try:
        return int(report.read_text()) / 1024
    except (OSError, ValueError):
        return float("inf")


def vm_hwm_bytes() -> int:
    """This process's peak resident memory since its exec (not since its fork: see PEAK_LAUNCHER)."""
    with open("/proc/self/status") as status:
        return int(next(line for line in status if line.startswith("VmHWM:")).split()[1]) * 1024


@pytest.fixture
def no_ros_paths(monkeypatch: pytest.MonkeyPatch) -> None:
    """No ROS_PACKAGE_PATH or AMENT_PREFIX_PATH: a package search sees only what a test made."""
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    monkeypatch.delenv("AMENT_PREFIX_PATH", raising=False)


def write(path: pathlib.Path, data: str | bytes) -> pathlib.Path:
    """``data`` written to ``path``, its folders made."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(data.encode() if isinstance(data, str) else data)
    return path


def run_cli(*args: str) -> subprocess.CompletedProcess[str]:
    """``python -m kinfk ARGS`` as a real process, from the repository root."""
    return subprocess.run([sys.executable, "-m", "kinfk", *args], capture_output=True, text=True, cwd=REPO, timeout=120)


def one_line(err: str) -> bool:
    """Whether stderr is exactly one kinfk message line, no traceback."""
    return err.count("\n") == 1 and err.endswith("\n") and err.startswith("kinfk: ") and "Traceback" not in err


def erd_share() -> pathlib.Path:
    """``cmeel.prefix/share`` of the installed example-robot-data wheel (package:// root)."""
    return pathlib.Path(importlib.metadata.distribution("example-robot-data").locate_file("cmeel.prefix/share"))


def erd_urdfs() -> list[pathlib.Path]:
    """Every URDF example-robot-data ships, sorted."""
    return sorted(erd_share().rglob("*.urdf"))


def erd_id(path: pathlib.Path) -> str:
    return path.relative_to(erd_share() / "example-robot-data" / "robots").as_posix()


@pytest.fixture(scope="session")
def share() -> pathlib.Path:
    return erd_share()


# The kernels this installation has: "compiled" (where it was built) and "numpy" (always).
KERNELS = tuple(choice.KERNELS)


@pytest.fixture(params=KERNELS)
def kernel(request: pytest.FixtureRequest, monkeypatch: pytest.MonkeyPatch) -> str:
    """Each kernel in turn, for the whole test: the default kernel (KINFK_KERNEL, read when a robot
    is built) of every robot it loads, so their programs (the links its poses select too) run on it."""
    monkeypatch.setenv("KINFK_KERNEL", request.param)
    return str(request.param)


def pinocchio_q(pin, model, values: dict[str, float]) -> np.ndarray:  # type: ignore[no-untyped-def]
    """pinocchio's q from joint values: continuous joints take (cos, sin); free joints stay neutral."""
    q = pin.neutral(model)
    for jid in range(1, model.njoints):
        name, joint = model.names[jid], model.joints[jid]
        if name not in values:
            assert joint.nq in (0, 4, 7) or "Mimic" in joint.shortname(), name
            continue
        if joint.nq == 1:
            q[joint.idx_q] = values[name]
        else:
            assert joint.nq == 2, name
            q[joint.idx_q : joint.idx_q + 2] = np.cos(values[name]), np.sin(values[name])
    return q


def pinocchio_poses(path: pathlib.Path, joint_names: tuple[str, ...], links: tuple[str, ...], qs: np.ndarray) -> list[dict]:
    """pinocchio's T_root_link of ``links`` at each row of ``qs`` (values of ``joint_names``), the file
    read by ``buildModelFromUrdf(path, mimic=True)``; skips the test where pinocchio is missing."""
    pin = pytest.importorskip("pinocchio")
    model = pin.buildModelFromUrdf(str(path), mimic=True)
    data = model.createData()
    poses = []
    for q in qs:
        pin.framesForwardKinematics(model, data, pinocchio_q(pin, model, dict(zip(joint_names, q, strict=True))))
        poses.append({link: data.oMf[model.getFrameId(link, pin.BODY)].homogeneous.copy() for link in links})
    return poses


def serve_view(robot: pathlib.Path, *options: str, timeout_s: float = 10.0) -> tuple[subprocess.Popen[str], str]:
    """``python -m kinfk view ROBOT OPTIONS`` as a real process and the URL it prints (fails the
    test without one); the caller stops it."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "kinfk", "view", str(robot), *options],
        cwd=REPO,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    lines: queue.Queue[str] = queue.Queue()
    threading.Thread(target=lambda: lines.put(proc.stdout.readline() if proc.stdout else ""), daemon=True).start()
    try:
        line = lines.get(timeout=30)
    except queue.Empty:
        line = ""
    found = re.search(r"open (http://\S+)", line)
    if found is None:
        proc.kill()
        _, err = proc.communicate(timeout=timeout_s)
        pytest.fail(f"kinfk view printed {line!r} instead of a URL; stderr: {err}")
    return proc, found.group(1)


# --- the real browser (tests/browser.py launches it) ---------------------------------------------
@pytest.fixture(scope="module")
def chromium(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Any]:
    """One headless Chromium per test module, with a fresh profile in a temporary folder."""
    from browser import launch
    from playwright.sync_api import sync_playwright  # only the browser tests need it

    with sync_playwright() as playwright:
        profile = launch(playwright, tmp_path_factory.mktemp("chromium-profile"))
        assert profile.browser is not None
        yield profile.browser
        profile.close()


@pytest.fixture
def requests() -> list[str]:
    """Every URL the test's page asked for (HTTP requests and websockets)."""
    return []


@pytest.fixture
def page(chromium: Any, requests: list[str]) -> Iterator[Any]:
    """A page in its own browser context (no cookies, cache or pooled connections from other
    tests), at the harness's viewport, logging every URL it asks for into ``requests``."""
    from browser import VIEWPORT, WAIT_MS

    context = chromium.new_context(viewport=VIEWPORT)
    context.set_default_timeout(WAIT_MS)
    tab = context.new_page()
    tab.on("request", lambda request: requests.append(request.url))
    tab.on("websocket", lambda websocket: requests.append(websocket.url))
    yield tab
    context.close()


def path_joints(robot: kinfk.Robot, link: str) -> list[kinfk.Joint]:
    """Joints from the root down to ``link``, root first."""
    by_child = {j.child: j for j in robot.joints}
    path = []
    while link in by_child:
        path.append(by_child[link])
        link = by_child[link].parent
    return path[::-1]
