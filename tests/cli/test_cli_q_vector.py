"""``-q VALUES``: the whole configuration as one vector in joint_names order (issue 25 item 4), for
every subcommand that takes -q, through ``main([...])`` and a real process.

Poses are checked against pinocchio (conftest's ``pinocchio_poses``) and a hand-derived gantry pose,
never against kinfk's own numbers alone."""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np
import pytest

import kinfk
from kinfk.cli import main
from kinfk.cli.main import _parser
from kinfk.cli.options.joint_values import configuration

from conftest import ORACLE_TOL, ROBOTS, one_line, pinocchio_poses, run_cli

UR5 = str(ROBOTS / "ur5.urdf")
LINEAR = str(ROBOTS / "linear_axis.urdf")
UR5_JOINTS = ("shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint", "wrist_3_joint")
UR5_ORDER = "in joint order " + ", ".join(UR5_JOINTS)
Q = (0.0, 0.5, -1.2, 0.0, 0.0, 0.0)  # the vector
VECTOR = "0,0.5,-1.2,0,0,0"
NAMED = [w for name, v in zip(UR5_JOINTS, Q, strict=True) for w in ("-q", f"{name}={v!r}")]
# every subcommand that takes -q (add_q_options), with what else it needs to run
Q_COMMANDS = {
    "pose": ["--link", "tool0"],
    "chain": ["--to", "tool0"],
    "jacobian": ["--link", "tool0"],
    "view": ["--html", "page.html"],
    "export": ["-o", "posed.obj"],
    "ik": ["--link", "tool0", "--xyz", "0.4", "0.2", "0.3", "--position-only"],
}


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def tool0(capsys: pytest.CaptureFixture[str], *q: str) -> tuple[dict[str, float], np.ndarray]:
    """The joints and T_base_tool0 that ``kinfk pose ur5 ... --json`` prints."""
    code, out, err = run(capsys, "pose", UR5, *q, "--link", "tool0", "--json")
    assert code == 0, err
    document = json.loads(out)
    return document["joints"], np.array(document["poses"]["tool0"]["matrix"])


def pinocchio_tool0(q: tuple[float, ...]) -> np.ndarray:
    (poses,) = pinocchio_poses(Path(UR5), UR5_JOINTS, ("tool0",), np.array([q]))
    return np.asarray(poses["tool0"])


def test_the_q_commands_are_those_the_vector_is_tested_on() -> None:
    """Every subcommand whose parser has -q (add_q_options) is in Q_COMMANDS, and no other."""
    parser = _parser([])
    (sub,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    with_q = {name for name, p in sub.choices.items() if "-q" in p._option_string_actions}
    assert with_q == set(Q_COMMANDS)


@pytest.mark.parametrize(
    "vector", [VECTOR, "0 0.5 -1.2 0 0 0", "0, 0.5, -1.2, 0, 0, 0", " 0\t0.5  -1.2 0 0 0 ", "0,0.5,-1.2,0,0,0.0e0"]
)
def test_a_vector_poses_the_ur5_as_named_values_and_pinocchio_do(capsys: pytest.CaptureFixture[str], vector: str) -> None:
    joints, T = tool0(capsys, "-q", vector)
    named_joints, T_named = tool0(capsys, *NAMED)
    assert joints == named_joints == dict(zip(UR5_JOINTS, Q, strict=True))
    assert np.array_equal(T, T_named)
    np.testing.assert_allclose(T, pinocchio_tool0(Q), atol=ORACLE_TOL)


@pytest.mark.parametrize("vector", ["0,90deg,-1.2,0,0,0", "0 90deg -1.2 0 0 0", "0 90 deg -1.2 0 0 0", "0, 90 deg, -1.2,0,0,0"])
def test_a_vector_value_may_carry_deg(capsys: pytest.CaptureFixture[str], vector: str) -> None:
    joints, T = tool0(capsys, "-q", vector)
    q = (0.0, math.pi / 2, -1.2, 0.0, 0.0, 0.0)
    assert list(joints.values()) == list(q)
    np.testing.assert_allclose(T, pinocchio_tool0(q), atol=ORACLE_TOL)


def test_deg_makes_every_vector_angle_degrees_as_for_named_values(capsys: pytest.CaptureFixture[str]) -> None:
    degrees = (10.0, 90.0, -60.0, 0.0, 45.0, 180.0)
    joints, T = tool0(capsys, "-q", ",".join(map(repr, degrees)), "--deg")
    named, T_named = tool0(capsys, *[w for n, v in zip(UR5_JOINTS, degrees, strict=True) for w in ("-q", f"{n}={v}")], "--deg")
    assert joints == named == {n: math.radians(v) for n, v in zip(UR5_JOINTS, degrees, strict=True)}
    assert np.array_equal(T, T_named)
    np.testing.assert_allclose(T, pinocchio_tool0(tuple(map(math.radians, degrees))), atol=ORACLE_TOL)


def test_a_vector_starting_with_a_negative_value_is_a_value_not_an_option(capsys: pytest.CaptureFixture[str]) -> None:
    """argparse 3.11 took ``-1.2,0,...`` for an unknown option ("-q: expected one argument")."""
    joints, T = tool0(capsys, "-q", "-1.2,0.5,0,0,0,0")
    q = (-1.2, 0.5, 0.0, 0.0, 0.0, 0.0)
    assert list(joints.values()) == list(q)
    np.testing.assert_allclose(T, pinocchio_tool0(q), atol=ORACLE_TOL)
    code, out, err = run(capsys, "jacobian", UR5, "-q", "-90deg,0,0,0,0,0", "--link", "tool0", "--point", "0", "0", "-2e-3")
    assert code == 0 and "0 0 -0.002" in out, err


@pytest.mark.parametrize(
    "spelling", [["-q", "0.4,0.2,30", "--deg"], ["-q", "0.4,0.2,30deg"], ["-q", "0.4 0.2 0.5235987755982988"]]
)
def test_the_gantry_tool_is_where_the_hand_says(capsys: pytest.CaptureFixture[str], spelling: list[str]) -> None:
    """linear_axis: x_axis (prismatic +x, origin z 0.05), z_axis (prismatic +z, origin z 0.1), head_yaw
    (revolute about -z, origin z 0.6), tool 0.1 along the head's x and 0.03 up. At x 0.4, z 0.2 and
    yaw 30 degrees (--deg leaves the metres metres): the tool sits at x 0.4 + 0.1 cos 30deg,
    y -0.1 sin 30deg, z 0.05 + 0.1 + 0.2 + 0.6 + 0.03 = 0.98, turned -30 degrees about z."""
    code, out, err = run(capsys, "pose", LINEAR, *spelling, "--link", "tool", "--json")
    assert code == 0, err
    T = np.array(json.loads(out)["poses"]["tool"]["matrix"])
    c, s = math.cos(math.radians(30)), math.sin(math.radians(30))
    expected = np.array([[c, s, 0, 0.4 + 0.1 * c], [-s, c, 0, -0.1 * s], [0, 0, 1, 0.98], [0, 0, 0, 1]])
    np.testing.assert_allclose(T, expected, atol=ORACLE_TOL)


@pytest.mark.parametrize("command", sorted(Q_COMMANDS))
def test_every_q_command_takes_the_vector(command: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Parsed by each subcommand's own parser, the vector is the configuration NAME=VALUE items give."""
    monkeypatch.chdir(tmp_path)
    robot = kinfk.load(UR5)
    q = {}
    for argv in (["-q", VECTOR], NAMED):
        words = [command, UR5, *argv, *Q_COMMANDS[command]]
        args, extra = _parser(words).parse_known_args(words)
        assert extra == []
        q[len(argv)] = configuration(robot, args)
    assert q[2] == q[12] == dict(zip(UR5_JOINTS, Q, strict=True))


@pytest.mark.parametrize("command", ["pose", "chain", "jacobian", "export"])
def test_every_q_command_prints_and_writes_the_same_for_the_vector(
    command: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.chdir(tmp_path)
    outputs = []
    for argv in (["-q", VECTOR], NAMED):
        code, out, err = run(capsys, command, UR5, *argv, *Q_COMMANDS[command])
        assert code == 0 and "sit at 0" not in err, err
        written = (tmp_path / "posed.obj").read_bytes() if command == "export" else b""
        outputs.append((out, written))
    assert outputs[0] == outputs[1] and outputs[0] != ("", b"")


@pytest.mark.parametrize(
    ("argv", "says"),
    [
        (["-q", "0,0.5"], f"kinfk: -q 0,0.5: expected 6 values {UR5_ORDER}; got 2\n"),
        (["-q", "0 0.5 -1.2 0 0 0 0"], f"kinfk: -q 0 0.5 -1.2 0 0 0 0: expected 6 values {UR5_ORDER}; got 7\n"),
        (["-q", "0,0.5,-1.2,0,0,"], "kinfk: -q 0,0.5,-1.2,0,0,: value 6 (wrist_3_joint) '' is not a number"),
        (["-q", "0,abc,-1.2,0,0,0"], "kinfk: -q 0,abc,-1.2,0,0,0: value 2 (shoulder_lift_joint) 'abc' is not a number"),
        (["-q", "0,1_0,-1.2,0,0,0"], "value 2 (shoulder_lift_joint) '1_0' is not a number"),  # float() reads 10
        (["-q", "0,\u0660.5,-1.2,0,0,0"], "value 2 (shoulder_lift_joint) '\u0660.5' is not a number"),  # Arabic-Indic 0
        (["-q", "0\u00a00.5 -1.2 0 0 0"], "; got 5"),  # a no-break space separates nothing
        (["-q", "0,0,0,0,0,nan"], "kinfk: -q 0,0,0,0,0,nan: value 6 (wrist_3_joint) must be finite\n"),
        (
            ["-q", VECTOR, "-q", "elbow_joint=1"],
            f"-q {VECTOR}: every joint's values in one -q cannot be combined with -q elbow_joint=1",
        ),
        (["-q", "elbow_joint=1", "-q", VECTOR], "cannot be combined with -q elbow_joint=1"),
        (["-q", VECTOR, "-q", VECTOR], "every joint's values are given in two -q options"),
        (["-q", "elbow_joint"], f"-q elbow_joint: expected NAME=VALUE (e.g. -q elbow_joint=0.5), or 6 values {UR5_ORDER}\n"),
    ],
)
def test_a_bad_vector_is_one_line(capsys: pytest.CaptureFixture[str], argv: list[str], says: str) -> None:
    code, out, err = run(capsys, "pose", UR5, *argv)
    assert (code, out) == (2, "") and one_line(err), err
    assert says in err, err


def test_deg_on_a_prismatic_vector_value_is_refused(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run(capsys, "pose", LINEAR, "-q", "0.4deg,0.2,30")
    assert (code, out, err) == (2, "", "kinfk: -q 0.4deg,0.2,30: 'x_axis' is prismatic; give metres, not degrees\n")


def test_a_vector_through_a_real_process() -> None:
    result = run_cli("pose", "robots/ur5.urdf", "-q", VECTOR, "--link", "tool0", "--json")
    assert result.returncode == 0 and result.stderr == "", result.stderr
    np.testing.assert_allclose(json.loads(result.stdout)["poses"]["tool0"]["matrix"], pinocchio_tool0(Q), atol=ORACLE_TOL)
    result = run_cli("pose", "robots/ur5.urdf", "-q", "0,0.5")
    assert (result.returncode, result.stdout) == (2, "") and one_line(result.stderr)
    assert f"expected 6 values {UR5_ORDER}" in result.stderr
