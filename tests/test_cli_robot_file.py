"""The robot FILE argument (kinfk/cli/robot_file.py): xacro arguments in xacro's own positional
form (``FILE NAME:=VALUE``), through ``main([...])`` and a real subprocess.

The oracle is tests/xacro's arm written out by hand (arm_left_by_hand.urdf: ``prefix:=left_``).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import kinfk
from kinfk.cli import main

from conftest import REPO, ROBOTS, one_line, run_cli

ARM = str(REPO / "tests" / "xacro" / "kinfk_arm_description" / "urdf" / "arm.urdf.xacro")
LEFT_BY_HAND = REPO / "tests" / "xacro" / "arm_left_by_hand.urdf"
HAND_TOL = 1e-12  # hand-written decimals vs xacro's arithmetic
UR5 = str(ROBOTS / "ur5.urdf")


@pytest.mark.parametrize(
    "args",
    [
        ["pose", ARM, "prefix:=left_", "--link", "left_tool0"],  # right after FILE, as xacro takes them
        ["pose", ARM, "--link", "left_tool0", "prefix:=left_"],  # after an option
        ["pose", "--link", "left_tool0", ARM, "prefix:=left_", "tool:=true"],  # two, FILE last of the options
        ["tree", ARM, "prefix:=left_"],
        ["info", ARM, "prefix:=left_"],
        ["chain", ARM, "prefix:=left_", "--to", "left_tool0"],
    ],
    ids=["pose", "pose-after-option", "pose-two", "tree", "info", "chain"],
)
def test_positional_xacro_args_equal_xacro_arg(args: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    assert main(args) == 0, capsys.readouterr().err
    positional = capsys.readouterr()
    option_form = [a for a in args if ":=" not in a] + [f"--xacro-arg={a}" for a in args if ":=" in a]
    assert main(option_form) == 0
    assert positional == capsys.readouterr()
    assert "left_tool0" in positional.out


def test_positional_xacro_arg_poses_equal_the_hand_written_urdf(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["pose", ARM, "prefix:=left_", "--all", "--json"]) == 0
    by_hand = kinfk.load(LEFT_BY_HAND)
    for link, record in json.loads(capsys.readouterr().out)["poses"].items():
        np.testing.assert_allclose(record["matrix"], by_hand.fk(np.zeros(by_hand.dof))[link], rtol=0, atol=HAND_TOL)


def test_check_takes_positional_xacro_args_among_its_files(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", "--json", "--strict", ARM, "prefix:=left_", UR5]) == 0
    assert json.loads(capsys.readouterr().out) == []
    assert main(["check", ARM, "--strict", "prefx:=left_"]) == 2  # after an option too; a typo is refused
    assert "prefx" in capsys.readouterr().err


def test_an_argument_the_file_does_not_declare_is_refused(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["pose", ARM, "prefx:=left_"]) == 2
    err = capsys.readouterr().err
    assert one_line(err) and "did you mean 'prefix'?" in err


def test_xacro_args_to_a_urdf_file_are_said_to_be_unused(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["tree", UR5, "prefix:=left_"]) == 0
    assert "robots/ur5.urdf is read as URDF, not expanded with xacro: its xacro arguments are not used (prefix)" in (
        capsys.readouterr().err
    )


@pytest.mark.parametrize("item", ["left_", "./a:=b", "1x:=2"])
def test_other_extra_positionals_stay_unrecognised(item: str, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as stop:
        main(["tree", ARM, item])
    assert stop.value.code == 2
    assert f"unrecognized arguments: {item}" in capsys.readouterr().err


def test_positional_xacro_args_through_a_subprocess() -> None:
    result = run_cli("pose", ARM, "prefix:=left_", "--link", "left_tool0", "--json")
    assert result.returncode == 0, result.stderr
    matrix = np.array(json.loads(result.stdout)["poses"]["left_tool0"]["matrix"])
    np.testing.assert_allclose(matrix, kinfk.load(LEFT_BY_HAND).fk(np.zeros(3))["left_tool0"], rtol=0, atol=HAND_TOL)
    assert "NAME:=VALUE arguments after it set <xacro:arg> values" in " ".join(run_cli("tree", "--help").stdout.split())
