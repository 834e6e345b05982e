"""The command line, through ``main([...])`` and through a real subprocess."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

import kinfk
from kinfk.cli import main

from conftest import REPO, ROBOTS, ZERO_AXIS_URDF, one_line, run_cli

UR5 = str(ROBOTS / "ur5.urdf")
PLANAR = str(ROBOTS / "planar_2r.urdf")


def test_pose_json_matches_library_to_the_last_digit(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["pose", UR5, "-q", "shoulder_lift_joint=-90deg", "-q", "elbow_joint=0.25", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    robot = kinfk.load(UR5)
    q = {name: 0.0 for name in robot.joint_names} | {"shoulder_lift_joint": math.radians(-90), "elbow_joint": 0.25}
    assert out["joints"] == q
    assert out["robot"] == "ur5" and out["root"] == robot.root
    assert list(out["poses"]) == ["tool0"]  # the only tip of the tree
    assert np.array_equal(np.array(out["poses"]["tool0"]["matrix"]), robot.fk(q)["tool0"])
    assert out["poses"]["tool0"]["xyz"] == robot.fk(q)["tool0"][:3, 3].tolist()


def test_pose_text_planar_closed_form(capsys: pytest.CaptureFixture[str]) -> None:
    # l1 = 1.0, l2 = 0.5: at shoulder = 90 deg, elbow = 0 the tool is at (0, 1.5, 0).
    assert main(["pose", PLANAR, "-q", "shoulder=90", "--deg", "-q", "elbow=0"]) == 0
    captured = capsys.readouterr()
    assert "tool" in captured.out
    xyz = [float(v) for v in captured.out.split("xyz")[1].split("\n")[0].split()]
    assert xyz == pytest.approx([0.0, 1.5, 0.0], abs=1e-6)
    assert captured.err == ""  # every joint was given


def test_unset_joints_are_said_once(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["pose", PLANAR, "-q", "shoulder=0.1"]) == 0
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "elbow" in err and "shoulder" not in err


def test_all_and_link(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["pose", PLANAR, "--all", "--json"]) == 0
    assert list(json.loads(capsys.readouterr().out)["poses"]) == list(kinfk.load(PLANAR).link_names)
    assert main(["pose", PLANAR, "--link", "link1", "--link", "link2", "--json"]) == 0
    assert list(json.loads(capsys.readouterr().out)["poses"]) == ["link1", "link2"]


@pytest.mark.parametrize(
    ("args", "code", "needle"),
    [
        (["pose", PLANAR, "-q", "elbw=1"], 2, "did you mean 'elbow'"),
        (["pose", PLANAR, "-q", "elbow=abc"], 2, "not a number"),
        (["pose", PLANAR, "-q", "elbow"], 2, "expected NAME=VALUE"),
        (["pose", PLANAR, "-q", "tool_joint=1"], 2, "not an independent joint: it is fixed"),
        (["pose", str(ROBOTS / "gripper.urdf"), "-q", "thumb_joint=1"], 2, "mimics 'left_finger_joint'; set 'left_finger_joint'"),
        (
            ["pose", str(ROBOTS / "floating_base.urdf"), "-q", "base_joint=1"],
            2,
            "floating joint (6 coordinates); set it with --floating base_joint=x,y,z,roll,pitch,yaw",
        ),
        (["pose", PLANAR, "--link", "tol"], 2, "did you mean 'tool'"),
        (["pose", "no/such/file.urdf"], 2, "no such file"),
    ],
)
def test_usage_errors_exit_2_with_one_line(capsys: pytest.CaptureFixture[str], args: list[str], code: int, needle: str) -> None:
    assert main(args) == code
    err = capsys.readouterr().err
    assert needle in err and err.count("\n") == 1 and "Traceback" not in err


def test_bad_robot_exits_1_naming_file_line_element(tmp_path) -> None:  # type: ignore[no-untyped-def]
    bad = tmp_path / "bad.urdf"
    bad.write_text('<robot name="r">\n<link name="a"/>\n<link name="b"/>\n<joint name="j" type="revolute">\n'
                   '<parent link="a"/><child link="b"/><axis xyz="0 0 0"/><limit lower="0" upper="1" effort="1" velocity="1"/>\n'
                   "</joint>\n</robot>\n")  # fmt: skip
    result = run_cli("pose", str(bad))
    assert result.returncode == 1
    assert result.stderr.strip() == f"kinfk: {bad}:5: joint 'j': axis [0 0 0] has zero length; expected a non-zero 3-vector"
    assert result.stdout == ""


def test_subprocess_pose_and_help() -> None:
    result = run_cli("pose", PLANAR, "-q", "shoulder=0", "-q", "elbow=90deg", "--json")
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)["poses"]["tool"]["xyz"] == pytest.approx([1.0, 0.5, 0.0], abs=1e-15)
    help_text = run_cli("pose", "--help")
    assert help_text.returncode == 0 and "example" in help_text.stdout
    assert run_cli().returncode == 2  # no subcommand is bad usage


def test_pose_does_not_import_the_viewer_stack() -> None:
    code = f"import sys; from kinfk.cli import main; main(['pose', {PLANAR!r}, '--json']); print(sorted(m for m in ('trimesh', 'meshcat', 'yourdfpy') if m in sys.modules))"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO, timeout=60)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip().splitlines()[-1] == "[]"


# Every subcommand that reads one robot: a bad file is exit 1 naming file, line and element; a
# missing one is exit 2; both one line on stderr and nothing on stdout.
ONE_ROBOT_COMMANDS = {
    "pose": ["-q", "j=0.1"],
    "chain": ["--to", "b"],
    "tree": [],
    "info": [],
    "info-json": ["--json"],
}


@pytest.mark.parametrize("name", list(ONE_ROBOT_COMMANDS))
def test_bad_robot_exits_1_and_missing_file_exits_2(name: str, tmp_path, capsys: pytest.CaptureFixture[str]) -> None:  # type: ignore[no-untyped-def]
    command, extra = name.split("-")[0], ONE_ROBOT_COMMANDS[name]
    bad = tmp_path / "zero_axis.urdf"
    bad.write_text(ZERO_AXIS_URDF)
    assert main([command, str(bad), *extra]) == 1
    captured = capsys.readouterr()
    assert one_line(captured.err) and f"{bad}:5: joint 'j'" in captured.err and captured.out == ""
    missing = tmp_path / "missing.urdf"
    assert main([command, str(missing), *extra]) == 2
    captured = capsys.readouterr()
    assert captured.err.startswith(f"kinfk: {missing}: no such file") and one_line(captured.err) and captured.out == ""


@pytest.mark.parametrize("name", ["pose", "chain", "tree", "info"])
def test_bad_robot_and_missing_file_through_a_subprocess(name: str, tmp_path) -> None:  # type: ignore[no-untyped-def]
    extra = {"pose": ["--json"], "chain": ["--to", "b"]}.get(name, [])
    bad = tmp_path / "zero_axis.urdf"
    bad.write_text(ZERO_AXIS_URDF)
    for path, code in ((bad, 1), (tmp_path / "missing.urdf", 2)):
        result = run_cli(name, str(path), *extra)
        assert result.returncode == code
        assert one_line(result.stderr) and result.stdout == ""
