"""``.xacro`` robot files: expanded with the xacro package, ``$(find)`` through kinfk's package resolver.

The oracle is the same robot written out by hand as plain URDF (tests/xacro/arm_*_by_hand.urdf,
derived from the xacro's properties in their header comments), never xacro output saved by kinfk.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import kinfk
from kinfk.cli import main

from conftest import ORACLE_TOL, REPO, SEED

XACRO_DIR = REPO / "tests" / "xacro"
PACKAGE = "kinfk_arm_description"
PACKAGE_DIR = XACRO_DIR / PACKAGE
ARM = PACKAGE_DIR / "urdf" / "arm.urdf.xacro"
BY_HAND = XACRO_DIR / "arm_expanded_by_hand.urdf"  # default arguments
LEFT_BY_HAND = XACRO_DIR / "arm_left_by_hand.urdf"  # prefix:=left_
BROKEN = XACRO_DIR / "broken.urdf.xacro"  # uses ${nope}, never defined
UNDEFINED_PROPERTY = "nope"
MISSING_INCLUDE = XACRO_DIR / "missing_include.urdf.xacro"
MISSING_FILE = "no_such_materials.xacro"  # what MISSING_INCLUDE includes
LEFT = {"prefix": "left_"}
NO_TOOL = {"tool": "false"}
TOOL_LINK = "tool0"
N_CONFIGS = 25
BLUE_BY_HAND = (0.1, 0.3, 0.8, 1.0)  # kinfk_blue in materials.xacro
BLUE_ELSEWHERE = (0.9, 0.1, 0.1, 1.0)  # kinfk_blue in a second copy of the package
PACKAGE_ENV = ("ROS_PACKAGE_PATH", "AMENT_PREFIX_PATH")


def run_cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "kinfk", *args], capture_output=True, text=True, cwd=REPO, timeout=120)


def one_line(err: str) -> bool:
    return err.count("\n") == 1 and err.endswith("\n") and err.startswith("kinfk: ") and "Traceback" not in err


def configurations(robot: kinfk.Robot, n: int = N_CONFIGS, seed: int = SEED) -> np.ndarray:
    """(n, dof) seeded configurations within the limits (every joint of the arm is limited)."""
    lower, upper = robot.limits
    return np.random.default_rng(seed).uniform(lower, upper, size=(n, robot.dof))


def assert_same_robot(robot: kinfk.Robot, by_hand: kinfk.Robot) -> None:
    assert robot.name == by_hand.name
    assert robot.joint_names == by_hand.joint_names
    assert robot.link_names == by_hand.link_names
    assert robot.root == by_hand.root
    for mine, theirs in zip(robot.limits, by_hand.limits, strict=True):
        np.testing.assert_allclose(mine, theirs, rtol=0, atol=ORACLE_TOL)
    # the included materials.xacro (compared per material: pytest.approx takes no nested dicts)
    assert robot.model.materials.keys() == by_hand.model.materials.keys()
    for name, material in by_hand.model.materials.items():
        assert robot.model.materials[name].rgba == pytest.approx(material.rgba, abs=ORACLE_TOL), name
    q = configurations(by_hand)
    poses, expected = robot.fk(q), by_hand.fk(q)
    for link in by_hand.link_names:
        np.testing.assert_allclose(poses[link], expected[link], rtol=0, atol=ORACLE_TOL, err_msg=link)


@pytest.fixture
def no_package_paths(monkeypatch: pytest.MonkeyPatch) -> None:
    """Only the folder above the file (or an explicit mapping) can then find the package."""
    for name in PACKAGE_ENV:
        monkeypatch.delenv(name, raising=False)


@pytest.fixture
def lone_copy(tmp_path: Path) -> Path:
    """arm.urdf.xacro copied where no folder above it is the package: only $(find ...) can reach materials.xacro."""
    copy = tmp_path / "elsewhere" / ARM.name
    copy.parent.mkdir()
    shutil.copyfile(ARM, copy)
    assert f"$(find {PACKAGE})/urdf/materials.xacro" in copy.read_text()
    return copy


# --- the xacro equals the robot written by hand -----------------------------------------------------
def test_packages_mapping(no_package_paths: None) -> None:
    robot = kinfk.load(ARM, packages={PACKAGE: str(PACKAGE_DIR)})
    assert_same_robot(robot, kinfk.load(BY_HAND))


def test_package_folder_above_the_file(no_package_paths: None) -> None:
    assert_same_robot(kinfk.load(ARM), kinfk.load(BY_HAND))
    assert_same_robot(kinfk.load(str(ARM)), kinfk.load(BY_HAND))  # str and Path alike


def test_prefix_argument(no_package_paths: None) -> None:
    robot = kinfk.load(ARM, xacro_args=LEFT)
    assert_same_robot(robot, kinfk.load(LEFT_BY_HAND))
    assert all(name.startswith(LEFT["prefix"]) for name in (*robot.link_names, *(j.name for j in robot.joints)))


def test_if_block_follows_its_argument(no_package_paths: None) -> None:
    by_hand = kinfk.load(BY_HAND)
    robot = kinfk.load(ARM, xacro_args=NO_TOOL)
    assert robot.link_names == tuple(name for name in by_hand.link_names if name != TOOL_LINK)
    assert robot.joint_names == by_hand.joint_names  # the tool joint is fixed
    q = configurations(by_hand)
    for link in robot.link_names:
        np.testing.assert_allclose(robot.fk(q)[link], by_hand.fk(q)[link], rtol=0, atol=ORACLE_TOL, err_msg=link)


def test_packages_mapping_comes_before_the_folder_above(tmp_path: Path, no_package_paths: None) -> None:
    other = tmp_path / PACKAGE
    shutil.copytree(PACKAGE_DIR, other)
    materials = other / "urdf" / "materials.xacro"
    by_hand_blue = " ".join(f"{v:g}" for v in BLUE_BY_HAND[:3])
    assert by_hand_blue in materials.read_text()
    materials.write_text(materials.read_text().replace(by_hand_blue, " ".join(f"{v:g}" for v in BLUE_ELSEWHERE[:3])))
    assert kinfk.load(ARM, packages={PACKAGE: str(other)}).model.materials["kinfk_blue"].rgba == pytest.approx(BLUE_ELSEWHERE)
    assert kinfk.load(ARM).model.materials["kinfk_blue"].rgba == pytest.approx(BLUE_BY_HAND)


# --- $(find pkg) when the package is not above the file ----------------------------------------------
def test_find_through_ros_package_path(lone_copy: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("AMENT_PREFIX_PATH", raising=False)
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(XACRO_DIR))
    assert_same_robot(kinfk.load(lone_copy), kinfk.load(BY_HAND))
    assert_same_robot(kinfk.load(lone_copy, xacro_args=LEFT), kinfk.load(LEFT_BY_HAND))


def test_find_through_ament_prefix_path(lone_copy: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    prefix = tmp_path / "install"
    shutil.copytree(PACKAGE_DIR, prefix / "share" / PACKAGE)
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(prefix))
    assert_same_robot(kinfk.load(lone_copy), kinfk.load(BY_HAND))


def test_find_through_the_packages_mapping(lone_copy: Path, no_package_paths: None) -> None:
    assert_same_robot(kinfk.load(lone_copy, packages={PACKAGE: str(PACKAGE_DIR)}), kinfk.load(BY_HAND))


def test_find_of_a_package_that_is_nowhere(lone_copy: Path, no_package_paths: None) -> None:
    with pytest.raises(kinfk.URDFSyntaxError) as info:
        kinfk.load(lone_copy)
    (finding,) = info.value.findings
    assert finding.code == "xacro-error"
    message = str(info.value)
    assert "\n" not in message and lone_copy.name in message and PACKAGE in message


def test_package_uris_of_a_xacro_resolve_from_its_folder(
    lone_copy: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    # tool0's mesh is package://kinfk_arm_description/meshes/tool.stl: found above ARM, and through
    # ROS_PACKAGE_PATH for the copy; a mesh-missing warning would be a finding.
    monkeypatch.delenv("AMENT_PREFIX_PATH", raising=False)
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(XACRO_DIR))
    for path in (ARM, lone_copy):
        assert main(["check", "--json", "--strict", str(path)]) == 0
        assert json.loads(capsys.readouterr().out) == [], path


# --- expansion errors: one line naming the file ------------------------------------------------------
def test_undefined_property() -> None:
    with pytest.raises(kinfk.URDFSyntaxError) as info:
        kinfk.load(BROKEN)
    assert isinstance(info.value, kinfk.InvalidRobotError)
    (finding,) = info.value.findings
    assert finding.code == "xacro-error" and finding.severity == "error"
    message = str(info.value)
    assert "\n" not in message
    assert BROKEN.name in message and UNDEFINED_PROPERTY in message


def test_missing_include() -> None:
    with pytest.raises(kinfk.URDFSyntaxError) as info:
        kinfk.load(MISSING_INCLUDE)
    (finding,) = info.value.findings
    assert finding.code == "xacro-error"
    message = str(info.value)
    assert "\n" not in message
    assert MISSING_INCLUDE.name in message and MISSING_FILE in message


@pytest.mark.parametrize("command", ["pose", "tree", "info"])
@pytest.mark.parametrize("path", [BROKEN, MISSING_INCLUDE], ids=["undefined-property", "missing-include"])
def test_cli_expansion_error_is_exit_1_and_one_line(command: str, path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main([command, str(path)]) == 1
    captured = capsys.readouterr()
    assert one_line(captured.err) and path.name in captured.err and captured.out == ""


def test_cli_expansion_error_through_a_subprocess() -> None:
    result = run_cli("pose", str(BROKEN))
    assert result.returncode == 1
    assert one_line(result.stderr) and UNDEFINED_PROPERTY in result.stderr  # none of xacro's own stderr noise
    assert result.stdout == ""


def test_check_reports_the_expansion_error(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", "--json", str(BROKEN)]) == 1
    (record,) = json.loads(capsys.readouterr().out)
    assert record["code"] == "xacro-error" and record["severity"] == "error"
    assert BROKEN.name in record["file"] and UNDEFINED_PROPERTY in record["message"]


# --- the command line ---------------------------------------------------------------------------------
def q_args(robot: kinfk.Robot, q: np.ndarray) -> list[str]:
    """-q options for every joint; repr() keeps every bit of the float."""
    return [arg for name, v in zip(robot.joint_names, q, strict=True) for arg in ("-q", f"{name}={float(v)!r}")]


def test_pose_with_xacro_arg_equals_the_library(capsys: pytest.CaptureFixture[str]) -> None:
    expected_robot = kinfk.load(ARM, xacro_args=LEFT)
    by_hand = kinfk.load(LEFT_BY_HAND)
    q = configurations(by_hand, n=1)[0]
    assert main(["pose", str(ARM), "--xacro-arg", "prefix:=left_", "--all", "--json", *q_args(by_hand, q)]) == 0
    captured = capsys.readouterr()
    assert captured.err == ""
    out = json.loads(captured.out)
    assert out["joints"] == dict(zip(by_hand.joint_names, q.tolist(), strict=True))
    assert list(out["poses"]) == list(by_hand.link_names)
    for link, record in out["poses"].items():
        matrix = np.array(record["matrix"])
        assert np.array_equal(matrix, expected_robot.fk(q)[link]), link  # printed at full precision
        np.testing.assert_allclose(matrix, by_hand.fk(q)[link], rtol=0, atol=ORACLE_TOL, err_msg=link)


def test_pose_with_xacro_arg_through_a_subprocess() -> None:
    link = LEFT["prefix"] + TOOL_LINK
    result = run_cli("pose", str(ARM), "--xacro-arg", "prefix:=left_", "--link", link, "--json")
    assert result.returncode == 0, result.stderr
    matrix = np.array(json.loads(result.stdout)["poses"][link]["matrix"])
    np.testing.assert_allclose(matrix, kinfk.load(LEFT_BY_HAND).fk(np.zeros(3))[link], rtol=0, atol=ORACLE_TOL)


def test_check_xacro_has_no_findings(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", str(ARM)]) == 0
    assert "0 errors" in capsys.readouterr().out
    assert main(["check", "--json", "--strict", str(ARM), "--xacro-arg", "prefix:=left_"]) == 0
    assert json.loads(capsys.readouterr().out) == []


@pytest.mark.parametrize(
    "args",
    [
        ["tree"],
        ["info"],
        ["chain", "--to", "left_tool0"],
        ["pose", "--link", "left_tool0"],
    ],
    ids=lambda args: args[0],
)
def test_every_subcommand_takes_xacro_args(args: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    command, *rest = args
    assert main([command, str(ARM), "--xacro-arg", "prefix:=left_", *rest]) == 0
    assert "left_tool0" in capsys.readouterr().out


def test_view_html_of_a_xacro(tmp_path: Path) -> None:
    page = tmp_path / "arm.html"
    assert main(["view", str(ARM), "--xacro-arg", "prefix:=left_", "--html", str(page)]) == 0
    assert page.stat().st_size > 0


@pytest.mark.parametrize("bad", ["prefix=left_", "prefix", ":=left_"])
def test_xacro_arg_without_name_and_separator_is_usage(bad: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["pose", str(ARM), "--xacro-arg", bad]) == 2
    captured = capsys.readouterr()
    assert one_line(captured.err) and ":=" in captured.err and captured.out == ""


def test_xacro_arg_the_file_does_not_declare_is_refused(capsys: pytest.CaptureFixture[str]) -> None:
    # 'prefx' is a typo: expanding without it would silently give the unprefixed robot.
    with pytest.raises(kinfk.KinfkError, match="prefx"):
        kinfk.load(ARM, xacro_args={"prefx": "left_"})
    assert main(["pose", str(ARM), "--xacro-arg", "prefx:=left_"]) == 2
    captured = capsys.readouterr()
    assert one_line(captured.err) and "'prefix'" in captured.err and captured.out == ""


def test_a_xacro_file_not_in_utf8_names_the_byte(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "latin1.urdf.xacro"
    path.write_bytes(
        '<robot name="bras_é" xmlns:xacro="http://www.ros.org/wiki/xacro"><link name="a"/></robot>'.encode("latin-1")
    )
    assert main(["check", str(path)]) == 1
    out = capsys.readouterr().out
    assert (
        "the text is not UTF-8: byte 0xe9 at offset 18 (invalid continuation byte)" in out
    )  # was: "xacro cannot expand it: utf-8"
