"""``--floating`` and ``--planar`` (kinfk/cli/options/free_joints.py): free joints set from the command line.

Expected poses are hand-derived (floating_base.urdf's arm_joint origin is (0.2, 0, 0.1) on a body
whose floating joint has an identity origin; the planar robot below is written here), not kinfk's.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import kinfk
from kinfk import transforms
from kinfk.cli import main

from conftest import ORACLE_TOL, ROBOTS, SEED, one_line, run_cli

FLOATING = str(ROBOTS / "floating_base.urdf")
PLANAR_2R = str(ROBOTS / "planar_2r.urdf")
BASE_90 = "base_joint=0,0,1,0,0,90deg"  # body 1 m up, turned 90 degrees about z
ARM_AT_BASE_90 = [0.0, 0.2, 1.1]  # arm_joint's origin (0.2, 0, 0.1) turned to (0, 0.2, 0.1), plus (0, 0, 1)

PLANAR_URDF = """<robot name="slider">
<link name="ground"/><link name="puck"/><link name="tip"/>
<joint name="plane" type="planar"><parent link="ground"/><child link="puck"/><axis xyz="0 0 1"/></joint>
<joint name="tip_joint" type="fixed"><parent link="puck"/><child link="tip"/><origin xyz="0.5 0 0"/></joint>
</robot>
"""


@pytest.fixture
def slider(tmp_path: Path) -> str:
    path = tmp_path / "slider.urdf"
    path.write_text(PLANAR_URDF)
    return str(path)


def pose_json(capsys: pytest.CaptureFixture[str], *args: str) -> dict:
    assert main(["pose", *args, "--json"]) == 0, capsys.readouterr().err
    return json.loads(capsys.readouterr().out)


def test_floating_sets_the_body_pose(capsys: pytest.CaptureFixture[str]) -> None:
    out = pose_json(capsys, FLOATING, "--floating", BASE_90, "--link", "arm")
    T = np.array(out["poses"]["arm"]["matrix"])
    assert T[:3, 3] == pytest.approx(ARM_AT_BASE_90, abs=ORACLE_TOL)
    assert T[:3, :3] == pytest.approx(np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1]]), abs=ORACLE_TOL)
    assert out["floating"]["base_joint"] == pytest.approx(transforms.from_xyz_rpy([0, 0, 1], [0, 0, math.pi / 2]))


def test_floating_in_radians_degrees_and_with_deg_agree(capsys: pytest.CaptureFixture[str]) -> None:
    rpy = (0.3, -0.2, 1.1)
    radians = pose_json(capsys, FLOATING, "--floating", "base_joint=0.1,0.2,0.3," + ",".join(map(repr, rpy)))
    degrees = ",".join(f"{math.degrees(v)!r}deg" for v in rpy)
    suffixed = pose_json(capsys, FLOATING, "--floating", f"base_joint=0.1,0.2,0.3,{degrees}")
    flag = pose_json(capsys, FLOATING, "--deg", "--floating", "base_joint=0.1,0.2,0.3," + degrees.replace("deg", ""))
    robot = kinfk.load(FLOATING)
    T = transforms.from_xyz_rpy([0.1, 0.2, 0.3], rpy)
    expected = robot.pose("camera", np.zeros(robot.dof), floating={"base_joint": T})
    for out in (radians, suffixed, flag):
        assert np.array(out["poses"]["camera"]["matrix"]) == pytest.approx(expected, abs=ORACLE_TOL)


def test_identity_note_only_for_free_joints_not_given(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["pose", FLOATING, "-q", "arm_joint=0", "-q", "camera_tilt=0"]) == 0
    err = capsys.readouterr().err
    assert "floating joints not given sit at identity: base_joint" in err and "--floating" in err
    assert main(["pose", FLOATING, "-q", "arm_joint=0", "-q", "camera_tilt=0", "--floating", BASE_90]) == 0
    assert capsys.readouterr().err == ""


def test_planar_sets_offsets_and_turn(slider: str, capsys: pytest.CaptureFixture[str]) -> None:
    # u = 0.1 along x, v = 0.2 along y, then 90 degrees about z: the tip 0.5 m along the turned x
    out = pose_json(capsys, slider, "--planar", "plane=0.1,0.2,90deg", "--link", "tip")
    assert out["poses"]["tip"]["xyz"] == pytest.approx([0.1, 0.7, 0.0], abs=ORACLE_TOL)
    assert out["planar"] == {"plane": pytest.approx([0.1, 0.2, math.pi / 2], abs=ORACLE_TOL)}
    assert "identity" not in capsys.readouterr().err


def test_q_on_a_planar_joint_names_the_planar_option(slider: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["pose", slider, "-q", "plane=1"]) == 2
    err = capsys.readouterr().err
    assert one_line(err) and "'plane' is a planar joint (3 coordinates); set it with --planar plane=u,v,angle" in err


@pytest.mark.parametrize(
    ("option", "needle"),
    [
        (["--floating", "bas_joint=0,0,0,0,0,0"], "unknown floating joint 'bas_joint'; did you mean 'base_joint'?"),
        (
            ["--floating", "arm_joint=0,0,0,0,0,0"],
            "joint 'arm_joint' is revolute, not floating; it is set with -q arm_joint=VALUE",
        ),
        (["--planar", "base_joint=0,0,0"], "joint 'base_joint' is floating, not planar; it is set with --floating base_joint="),
        (["--planar", "plane=0,0,0"], "the robot has no planar joints"),
        (["--floating", "base_joint=0,0,1"], "3 values; expected 6: x,y,z,roll,pitch,yaw"),
        (["--floating", "base_joint=0,0,1deg,0,0,0"], "z is a length; give metres, not degrees"),
        (["--floating", "base_joint=0,0,nan,0,0,0"], "z 'nan' is not a finite number"),
        (["--floating", "base_joint=0,0,1_0,0,0,0"], "z '1_0' is not a finite number"),
        (["--floating", "0,0,0,0,0,0"], "expected NAME=x,y,z,roll,pitch,yaw"),
        (["--floating", BASE_90, "--floating", BASE_90], "joint 'base_joint' is given twice"),
    ],
)
def test_bad_free_joint_values_exit_2_in_one_line(capsys: pytest.CaptureFixture[str], option: list[str], needle: str) -> None:
    assert main(["pose", FLOATING, *option]) == 2
    err = capsys.readouterr().err
    assert one_line(err) and needle in err, err


def test_a_robot_without_free_joints_says_so(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["pose", PLANAR_2R, "--floating", "base=0,0,0,0,0,0"]) == 2
    assert "robot 'planar_2r': unknown floating joint 'base'; the robot has no floating joints" in capsys.readouterr().err


def test_batch_rows_all_get_the_floating_pose(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    robot = kinfk.load(FLOATING)
    qs = np.random.default_rng(SEED).uniform(-1, 1, (5, robot.dof))
    configs = tmp_path / "qs.npy"
    np.save(configs, qs)
    out = tmp_path / "poses.npy"
    assert main(["pose", FLOATING, "--configs", str(configs), "--floating", BASE_90, "--link", "camera", "-o", str(out)]) == 0
    T = transforms.from_xyz_rpy([0, 0, 1], [0, 0, math.pi / 2])
    expected = [robot.pose("camera", q, floating={"base_joint": T}) for q in qs]
    assert np.load(out)[:, 0] == pytest.approx(np.array(expected), abs=ORACLE_TOL)


def test_chain_shows_the_given_motion_and_partial_products(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["chain", FLOATING, "--to", "arm", "--floating", BASE_90]) == 0
    out = capsys.readouterr().out
    assert "M_1: the floating joint's own motion, given with --floating: xyz  0.000000  0.000000  1.000000" in out
    last = next(line for line in out.splitlines() if line.strip().startswith("^W T_2"))
    assert [float(v) for v in last.split("xyz")[1].split("rpy")[0].split()] == pytest.approx(ARM_AT_BASE_90, abs=1e-6)
    assert main(["chain", FLOATING, "--to", "arm"]) == 0
    assert "identity here; set it with --floating base_joint=x,y,z,roll,pitch,yaw" in capsys.readouterr().out


def test_view_hands_the_free_joints_to_the_viewer(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from kinfk.view.viewer import Viewer

    seen: dict[str, object] = {}
    original = Viewer.update

    def update(self: Viewer, q: object, **free: object) -> None:
        seen.update(free)
        original(self, q, **free)  # type: ignore[arg-type]

    monkeypatch.setattr(Viewer, "update", update)
    assert main(["view", FLOATING, "--floating", BASE_90, "--html", str(tmp_path / "page.html")]) == 0
    floating = seen["floating"]
    assert isinstance(floating, dict)
    assert floating["base_joint"] == pytest.approx(transforms.from_xyz_rpy([0, 0, 1], [0, 0, math.pi / 2]))


def test_floating_through_a_subprocess() -> None:
    result = run_cli("pose", FLOATING, "--floating", BASE_90, "--link", "arm", "--json")
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)["poses"]["arm"]["xyz"] == pytest.approx(ARM_AT_BASE_90, abs=ORACLE_TOL)
    assert "--floating NAME=x,y,z,roll,pitch,yaw" in run_cli("pose", "--help").stdout
