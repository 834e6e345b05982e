"""Shared test constants and locations. Tolerances and seeds are defined here once."""

from __future__ import annotations

import importlib.metadata
import pathlib
import queue
import re
import subprocess
import sys
import threading

import numpy as np
import pytest

REPO = pathlib.Path(__file__).resolve().parents[1]
ROBOTS = REPO / "robots"
ORACLE_TOL = 1e-12  # max abs difference of any matrix entry against yourdfpy / pinocchio
SEED = 20261213


# A robot file with one error (a zero axis on a revolute joint), for exit-code tests.
ZERO_AXIS_URDF = """<robot name="r">
<link name="a"/>
<link name="b"/>
<joint name="j" type="revolute">
<parent link="a"/><child link="b"/><axis xyz="0 0 0"/><limit lower="0" upper="1" effort="1" velocity="1"/>
</joint>
</robot>
"""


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
