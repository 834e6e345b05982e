"""Xacro workspaces (issue 25, item 2): a relative ``--package NAME=PATH`` or ``--package-dir`` is
relative to the current folder, for ``$(find NAME)`` and ``package://`` alike, and ``kinfk robots``
lists the files ``kinfk check DIR`` checks (a robot named ``arm.xacro``, not a macro-only
``.urdf.xacro``).

The workspace is written here, laid out as the issue's KUKA one is: the package ``arm_support``
lives in a folder of another name (``xacro/desc/arm_folder``), so only the options find it. The
arm: one revolute joint about z, 1 m above the base; at q the tip sits at (0, 0, 1) rotated by q.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import kinfk
from kinfk.check.files import robot_files
from kinfk.cli import main

from conftest import ORACLE_TOL, write

PACKAGE = "arm_support"
FOLDER = "xacro/desc/arm_folder"  # relative to the workspace, the current folder of every test
ROBOT = f"{FOLDER}/urdf/arm.xacro"
MACRO = """<robot xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:macro name="arm" params="prefix">
    <link name="${prefix}base"/>
    <link name="${prefix}tip"><visual><geometry><mesh filename="package://arm_support/meshes/m.stl"/></geometry></visual></link>
    <joint name="${prefix}j" type="revolute"><parent link="${prefix}base"/><child link="${prefix}tip"/>
      <origin xyz="0 0 1"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  </xacro:macro>
</robot>
"""
ARM = """<robot name="arm" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:include filename="$(find arm_support)/urdf/arm_macro.urdf.xacro"/>
  <xacro:arm prefix=""/>
</robot>
"""
PLAIN = '<robot name="plain"><link name="only"/></robot>\n'
STL = b"solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n"


@pytest.fixture
def workspace(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, no_ros_paths: None) -> Path:
    """The workspace, made the current folder: no checkout or package.xml, so the robot's own tree
    is its folder and step 3 of the package search finds nothing."""
    write(tmp_path / FOLDER / "urdf" / "arm_macro.urdf.xacro", MACRO)  # macros only: what the robot includes
    write(tmp_path / ROBOT, ARM)
    write(tmp_path / FOLDER / "urdf" / "plain.urdf", PLAIN)
    write(tmp_path / FOLDER / "meshes" / "m.stl", STL)
    monkeypatch.chdir(tmp_path)
    return tmp_path


def assert_is_the_arm(robot: kinfk.Robot) -> None:
    q = 0.5
    T_base_tip = robot.fk([q])["tip"]
    expected = np.eye(4)
    expected[:2, :2] = [[math.cos(q), -math.sin(q)], [math.sin(q), math.cos(q)]]
    expected[2, 3] = 1.0
    np.testing.assert_allclose(T_base_tip, expected, atol=ORACLE_TOL)


def test_a_relative_package_is_relative_to_the_current_folder(workspace: Path) -> None:
    assert_is_the_arm(kinfk.load(ROBOT, packages={PACKAGE: FOLDER}))
    assert main(["check", ROBOT, "--package", f"{PACKAGE}={FOLDER}"]) == 0


def test_a_relative_package_dir_is_relative_to_the_current_folder(workspace: Path) -> None:
    write(workspace / FOLDER / "package.xml", f"<package><name>{PACKAGE}</name></package>")
    assert_is_the_arm(kinfk.load(ROBOT, package_dirs=["xacro/desc"]))
    assert main(["check", ROBOT, "--package-dir", "xacro/desc"]) == 0


def test_the_options_hold_absolute_folders_made_when_they_are_made(workspace: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The value is built once at the edge: a later change of folder (a viewer reloading) reads the same folders."""
    options = kinfk.ReadOptions.of(packages={PACKAGE: FOLDER, "home": "~/x"}, package_dirs=["xacro"])
    assert options.packages == {PACKAGE: str(workspace / FOLDER), "home": str(Path.home() / "x")}
    assert options.package_dirs == (workspace / "xacro",)
    robot = kinfk.load(ROBOT, packages=options.packages)
    monkeypatch.chdir(workspace / "xacro")
    scene = robot.scene([0.0], options=options)
    assert len(scene.geometry) == 1  # package://arm_support/meshes/m.stl, found from another folder


def test_a_package_that_is_no_folder_is_named_by_its_absolute_folder_and_not_offered_back(
    workspace: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["check", ROBOT, "--package", f"{PACKAGE}=xacro/nope"]) == 1
    out = capsys.readouterr().out
    assert f"--package {PACKAGE}={workspace / 'xacro' / 'nope'} (not a folder)" in out
    assert "did you mean" not in out  # the only name it saw is the one asked for


def test_robots_lists_what_check_dir_checks(workspace: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A robot named ``arm.xacro`` is listed, the macro-only ``arm_macro.urdf.xacro`` is not."""
    expected = {f"{FOLDER}/urdf/arm.xacro", f"{FOLDER}/urdf/plain.urdf"}
    assert set(robot_files("xacro").files) == expected
    assert main(["robots", "--json", "--package-dir", str(workspace / "xacro")]) == 0
    listed = {Path(row["path"]) for row in json.loads(capsys.readouterr().out)}
    assert {str(p.relative_to(workspace)) for p in listed if p.is_relative_to(workspace)} == expected


def test_a_robot_named_name_xacro_is_found_by_name(workspace: Path) -> None:
    path = kinfk.find_robot("arm", package_dirs=[workspace / "xacro"])
    assert path.resolve() == (workspace / ROBOT).resolve()
    assert_is_the_arm(kinfk.load(path, packages={PACKAGE: FOLDER}))
