"""Robots by name: ``kinfk robots``, ``kinfk.find_robot`` and a robot name wherever a FILE is taken.

Installed descriptions come from example-robot-data (a test dependency); the expected paths are
found here with conftest's own glob of its share folder, not through kinfk.
"""

from __future__ import annotations

import json
import math
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import kinfk
from kinfk.cli import main

from conftest import REPO, ROBOTS, SEED, erd_share, erd_urdfs

ERD = "example-robot-data"
PANDA = erd_share() / ERD / "robots" / "panda_description" / "urdf" / "panda.urdf"
PANDA_NAMES = ("panda", f"{ERD}/panda")
PANDA_LINK = "panda_hand"
TYPO = "pandaa"
AMBIGUOUS = "anymal"  # anymal_b_simple_description and anymal_c_simple_description both ship anymal.urdf
XACRO_DIR = REPO / "tests" / "xacro"
ARM_PACKAGE = "kinfk_arm_description"
ARM = XACRO_DIR / ARM_PACKAGE / "urdf" / "arm.urdf.xacro"
ARM_NAME = f"{ARM_PACKAGE}/arm"
ARM_FRAGMENT = XACRO_DIR / ARM_PACKAGE / "urdf" / "materials.xacro"  # included by the arm, no robot of its own
ROW = re.compile(r"^(\S+) {2,}(\S.*)$")  # NAME  PATH
PACKAGE_ENV = ("ROS_PACKAGE_PATH", "AMENT_PREFIX_PATH")


def run_cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "kinfk", *args], capture_output=True, text=True, cwd=REPO, timeout=120)


def one_line(err: str) -> bool:
    return err.count("\n") == 1 and err.endswith("\n") and err.startswith("kinfk: ") and "Traceback" not in err


def rows(out: str) -> list[tuple[str, Path]]:
    """(name, path) per line of ``kinfk robots``; every line must be a row."""
    parsed = []
    for line in out.splitlines():
        match = ROW.match(line)
        assert match, f"not a 'NAME  PATH' line: {line!r}"
        parsed.append((match.group(1), Path(match.group(2))))
    return parsed


def listed(capsys: pytest.CaptureFixture[str]) -> list[tuple[str, Path]]:
    assert main(["robots"]) == 0
    captured = capsys.readouterr()
    assert captured.err == ""
    return rows(captured.out)


def same_file(a: Path, b: Path) -> bool:
    return a.resolve() == b.resolve()


@pytest.fixture
def no_package_paths(monkeypatch: pytest.MonkeyPatch) -> None:
    for name in PACKAGE_ENV:
        monkeypatch.delenv(name, raising=False)


@pytest.fixture
def arm_on_ros_package_path(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("AMENT_PREFIX_PATH", raising=False)
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(XACRO_DIR))


# --- kinfk robots -------------------------------------------------------------------------------------
def test_robots_lists_the_installed_panda(no_package_paths: None, capsys: pytest.CaptureFixture[str]) -> None:
    assert PANDA.is_file()  # example-robot-data's layout, independent of kinfk
    found = listed(capsys)
    assert all(path.exists() for _, path in found), [str(p) for _, p in found if not p.exists()]
    panda = [(name, path) for name, path in found if same_file(path, PANDA)]
    assert len(panda) == 1 and panda[0][0] in PANDA_NAMES
    assert panda[0][1].name == "panda.urdf"


def test_robots_lists_every_installed_urdf(no_package_paths: None, capsys: pytest.CaptureFixture[str]) -> None:
    paths = {path.resolve() for _, path in listed(capsys)}
    assert {path.resolve() for path in erd_urdfs()} <= paths


def test_robots_names_are_unique_and_lead_back_to_their_file(no_package_paths: None, capsys: pytest.CaptureFixture[str]) -> None:
    found = listed(capsys)
    names = [name for name, _ in found]
    assert len(set(names)) == len(names), sorted({n for n in names if names.count(n) > 1})
    for name, path in found:
        assert same_file(kinfk.find_robot(name), path), name


def test_robots_through_a_subprocess_lists_the_same(no_package_paths: None, capsys: pytest.CaptureFixture[str]) -> None:
    result = run_cli("robots")
    assert result.returncode == 0 and result.stderr == ""
    assert rows(result.stdout) == listed(capsys)


def test_robots_json_matches_the_text(no_package_paths: None, capsys: pytest.CaptureFixture[str]) -> None:
    text = listed(capsys)
    assert main(["robots", "--json"]) == 0
    records = json.loads(capsys.readouterr().out)
    assert [(r["name"], Path(r["path"])) for r in records] == text


# --- a name in place of a FILE ------------------------------------------------------------------------
def test_find_robot(no_package_paths: None) -> None:
    for name in PANDA_NAMES:
        found = kinfk.find_robot(name)
        assert isinstance(found, Path) and same_file(found, PANDA), name


def test_pose_by_name_equals_the_library_on_the_file(no_package_paths: None, capsys: pytest.CaptureFixture[str]) -> None:
    robot = kinfk.load(PANDA)
    lower, upper = robot.limits
    q = np.random.default_rng(SEED).uniform(np.maximum(lower, -math.pi), np.minimum(upper, math.pi))
    q_args = [arg for name, v in zip(robot.joint_names, q, strict=True) for arg in ("-q", f"{name}={float(v)!r}")]
    for name in PANDA_NAMES:
        assert main(["pose", name, "--link", PANDA_LINK, "--json", *q_args]) == 0
        out = json.loads(capsys.readouterr().out)
        assert out["joints"] == dict(zip(robot.joint_names, q.tolist(), strict=True))
        assert np.array_equal(np.array(out["poses"][PANDA_LINK]["matrix"]), robot.fk(q)[PANDA_LINK]), name


def test_pose_by_name_at_zero(no_package_paths: None, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["pose", "panda", "--link", PANDA_LINK, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    robot = kinfk.load(PANDA)
    assert np.array_equal(np.array(out["poses"][PANDA_LINK]["matrix"]), robot.fk(np.zeros(robot.dof))[PANDA_LINK])


def test_info_by_full_name(no_package_paths: None, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["info", f"{ERD}/panda"]) == 0
    out = capsys.readouterr().out
    assert str(PANDA) in out and kinfk.load(PANDA).root in out


def test_info_by_name_through_a_subprocess(no_package_paths: None) -> None:
    result = run_cli("info", f"{ERD}/panda")
    assert result.returncode == 0, result.stderr
    assert str(PANDA) in result.stdout


def test_an_existing_path_wins_over_a_robot_name(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    shutil.copyfile(ROBOTS / "planar_2r.urdf", tmp_path / "panda")
    monkeypatch.chdir(tmp_path)
    assert main(["info", "panda"]) == 0
    assert "planar_2r" in capsys.readouterr().out


# --- names that do not pick one robot -----------------------------------------------------------------
def test_unknown_name_suggests_close_ones(no_package_paths: None, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["pose", TYPO]) == 2
    captured = capsys.readouterr()
    assert one_line(captured.err) and TYPO in captured.err and "'panda'" in captured.err and captured.out == ""
    with pytest.raises(kinfk.UnknownNameError, match="'panda'"):
        kinfk.find_robot(TYPO)


def test_unknown_name_through_a_subprocess(no_package_paths: None) -> None:
    result = run_cli("pose", TYPO, "--json")
    assert result.returncode == 2
    assert one_line(result.stderr) and "'panda'" in result.stderr and result.stdout == ""


def test_ambiguous_name_lists_the_full_names(no_package_paths: None, capsys: pytest.CaptureFixture[str]) -> None:
    files = [path for path in erd_urdfs() if path.name == f"{AMBIGUOUS}.urdf"]
    assert len(files) == 2  # example-robot-data's layout, independent of kinfk
    full_names = {name: path for name, path in listed(capsys) if any(same_file(path, f) for f in files)}
    assert len(full_names) == len(files) and AMBIGUOUS not in full_names
    assert main(["pose", AMBIGUOUS]) == 2
    captured = capsys.readouterr()
    assert one_line(captured.err) and captured.out == ""
    for name, path in full_names.items():
        assert name in captured.err
        assert same_file(kinfk.find_robot(name), path), name
    with pytest.raises(kinfk.KinfkError) as info:
        kinfk.find_robot(AMBIGUOUS)
    assert all(name in str(info.value) for name in full_names)


# --- ROS_PACKAGE_PATH and AMENT_PREFIX_PATH -----------------------------------------------------------
def test_robots_on_ros_package_path(arm_on_ros_package_path: None, capsys: pytest.CaptureFixture[str]) -> None:
    found = listed(capsys)
    assert [name for name, path in found if same_file(path, ARM)] == [ARM_NAME]
    assert same_file(kinfk.find_robot(ARM_NAME), ARM)


def test_include_fragments_are_not_robots(arm_on_ros_package_path: None, capsys: pytest.CaptureFixture[str]) -> None:
    # materials.xacro is only ever included: <robot> without a name, no link of its own
    assert not [name for name, path in listed(capsys) if same_file(path, ARM_FRAGMENT)]


def test_tree_and_pose_by_name_on_ros_package_path(arm_on_ros_package_path: None, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["tree", ARM_NAME]) == 0
    out = capsys.readouterr().out
    assert all(link in out for link in kinfk.load(ARM).link_names)
    assert main(["pose", ARM_NAME, "--xacro-arg", "prefix:=left_", "--link", "left_tool0", "--json"]) == 0
    matrix = np.array(json.loads(capsys.readouterr().out)["poses"]["left_tool0"]["matrix"])
    assert np.array_equal(matrix, kinfk.load(ARM, xacro_args={"prefix": "left_"}).fk(np.zeros(3))["left_tool0"])


def test_tree_by_name_through_a_subprocess(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("AMENT_PREFIX_PATH", raising=False)
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(XACRO_DIR))  # inherited by the child
    result = run_cli("tree", ARM_NAME)
    assert result.returncode == 0, result.stderr
    assert "tool0" in result.stdout


def test_robots_on_ament_prefix_path(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    prefix = tmp_path / "install"
    copy = prefix / "share" / ARM_PACKAGE
    shutil.copytree(XACRO_DIR / ARM_PACKAGE, copy)
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(prefix))
    arm_copy = copy / ARM.relative_to(XACRO_DIR / ARM_PACKAGE)
    assert [name for name, path in listed(capsys) if same_file(path, arm_copy)] == [ARM_NAME]
    assert main(["tree", ARM_NAME]) == 0


def test_without_package_paths_the_arm_is_not_listed(no_package_paths: None, capsys: pytest.CaptureFixture[str]) -> None:
    assert not [name for name, path in listed(capsys) if ARM_PACKAGE in name or same_file(path, ARM)]
    assert main(["tree", ARM_NAME]) == 2
    assert one_line(capsys.readouterr().err)


# --- messages: a filter that matches nothing, and no descriptions at all ------------------------------
def test_robots_filter_matching_nothing_is_an_unknown_name(no_package_paths: None, capsys: pytest.CaptureFixture[str]) -> None:
    for args in (["robots", "pnda"], ["robots", "pnda", "--json"]):
        assert main(args) == 2
        captured = capsys.readouterr()
        assert one_line(captured.err) and captured.out == ""
        assert "unknown robot 'pnda'; did you mean 'panda'" in captured.err and f"(looked in {erd_share()}" in captured.err


def test_robots_filter_matching_nothing_through_a_subprocess(no_package_paths: None) -> None:
    result = run_cli("robots", "pnda")
    assert result.returncode == 2 and one_line(result.stderr) and "'panda'" in result.stderr and result.stdout == ""


@pytest.fixture
def nothing_installed(no_package_paths: None, monkeypatch: pytest.MonkeyPatch) -> None:
    """As with only the base install: no share folder of an installed description package."""
    from kinfk.urdf import packages

    monkeypatch.setattr(packages, "installed_shares", lambda: [])


def test_with_nothing_installed_a_name_says_how_to_get_some(nothing_installed: None, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["pose", "panda"]) == 2
    err = capsys.readouterr().err
    assert one_line(err) and "has no robot" not in err
    assert "unknown robot (or file) 'panda'; no robot descriptions are installed (nothing to look in" in err
    assert "pip install example-robot-data" in err and "ROS_PACKAGE_PATH and AMENT_PREFIX_PATH are not set" in err
    assert main(["robots", "pnda"]) == 2
    assert "no robot descriptions are installed" in capsys.readouterr().err


def test_with_nothing_installed_robots_says_so_on_stderr(nothing_installed: None, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["robots"]) == 0
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err.count("\n") == 1
    assert "no robot descriptions are installed" in captured.err and "pip install example-robot-data" in captured.err
    assert main(["robots", "--json"]) == 0
    assert json.loads(capsys.readouterr().out) == []
