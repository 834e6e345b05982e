"""What urdfdom ignores in a joint's kinematics is an error where the pose is printed (issue 25, item 1).

An unknown attribute or child of a joint's ``<origin>``, ``<axis>``, ``<parent>``, ``<child>`` or
``<mimic>``, an unknown child of a ``<joint>``, a second one of those and a joint's ``quat_xyzw`` in
a URDF 1.0 file change a pose kinfk computes: urdfdom (so pinocchio) ignores them, and kinfk reads
the file as they do, so the poses asserted here are pinocchio's of the same file. Each is an error of
its own rule that does not block loading; ``check`` exits 1 and every subcommand that prints poses
names it on one stderr line. The same slips elsewhere (a visual's origin, a limit, ``<joint>``'s own
attributes) stay warnings.
"""

from __future__ import annotations

import pathlib

import numpy as np
import pytest

import kinfk
from kinfk.cli import main

from conftest import ORACLE_TOL, pinocchio_poses, write

ARM = """<?xml version="1.0"?>
<robot name="arm">
  <link name="base"/>
  <link name="upper"><visual><origin xyz="0 0 0.2"/><geometry><box size="0.1 0.1 0.4"/></geometry></visual></link>
  <link name="fore"/>
  <link name="finger"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="upper"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper"/>
    <child link="fore"/>
    <origin xyz="0.4 0 0" rpy="0 0 0.3"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
  </joint>
  <joint name="finger" type="revolute">
    <parent link="fore"/>
    <child link="finger"/>
    <origin xyz="0.3 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
    <mimic joint="elbow" multiplier="0.5" offset="0.1"/>
  </joint>
</robot>
"""
ELBOW_ORIGIN = '<origin xyz="0.4 0 0" rpy="0 0 0.3"/>'
# case -> (the edit of ARM, the rule)
POSE_CASES = {
    "origin-attribute": ((ELBOW_ORIGIN, '<origin xyz="0.4 0 0" rpy="0 0 0.3" xzy="0 0 0.5"/>'), "joint-attribute-unknown"),
    "origin-misspelt": ((ELBOW_ORIGIN, '<origin xzy="0.4 0 0" rpy="0 0 0.3"/>'), "joint-attribute-unknown"),
    "axis-attribute": (('<axis xyz="0 1 0"/>\n    <limit lower="-2" upper="2" effort="1" velocity="1"/>\n  </joint>\n  <joint name="finger"', '<axis xyz="0 1 0" rpy="0 0 1"/>\n    <limit lower="-2" upper="2" effort="1" velocity="1"/>\n  </joint>\n  <joint name="finger"'), "joint-attribute-unknown"),
    "parent-attribute": (('<parent link="upper"/>', '<parent link="upper" frame="fore"/>'), "joint-attribute-unknown"),
    "mimic-misspelt": (('multiplier="0.5"', 'multipler="0.5"'), "joint-attribute-unknown"),
    "joint-child": ((ELBOW_ORIGIN, '<orign xyz="0.4 0 0" rpy="0 0 0.3"/>'), "joint-element-unknown"),
    "origin-child": ((ELBOW_ORIGIN, '<origin xyz="0.4 0 0" rpy="0 0 0.3"><rpy>0 0 1</rpy></origin>'), "joint-element-unknown"),
    "second-origin": ((ELBOW_ORIGIN, ELBOW_ORIGIN + '\n    <origin xyz="0 0 0.5"/>'), "joint-element-duplicate"),
    "second-axis": (('<axis xyz="0 0 1"/>', '<axis xyz="0 0 1"/>\n    <axis xyz="1 0 0"/>'), "joint-element-duplicate"),
    "second-mimic": (('offset="0.1"/>', 'offset="0.1"/>\n    <mimic joint="shoulder"/>'), "joint-element-duplicate"),
    "quat-in-1.0": ((ELBOW_ORIGIN, '<origin xyz="0.4 0 0" quat_xyzw="0 0 0.7071067811865476 0.7071067811865476"/>'), "joint-quat-ignored"),
}  # fmt: skip
# the same slips where no pose depends on them: warnings, as before
OTHER_CASES = {
    "visual-origin": (('<origin xyz="0 0 0.2"/>', '<origin xyz="0 0 0.2" rpY="0 0 1"/>'), "attribute-unknown"),
    "limit-attribute": (('<limit lower="-2" upper="2" effort="1" velocity="1"/>\n  </joint>\n  <joint name="elbow"', '<limit lower="-2" upper="2" effort="1" velocity="1" stiffness="3"/>\n  </joint>\n  <joint name="elbow"'), "attribute-unknown"),
    "second-limit": (('<limit lower="-2" upper="2" effort="1" velocity="1"/>\n    <mimic', '<limit lower="-2" upper="2" effort="1" velocity="1"/>\n    <limit lower="-1" upper="1" effort="1" velocity="1"/>\n    <mimic'), "element-duplicate"),
    "joint-own-attribute": (('<joint name="elbow" type="revolute">', '<joint name="elbow" type="revolute" dont_collapse="true">'), "attribute-unknown"),
    "visual-quat-in-1.0": (('<origin xyz="0 0 0.2"/>', '<origin xyz="0 0 0.2" quat_xyzw="0 0 0 1"/>'), "urdf-version-feature"),
}  # fmt: skip
Q = np.array([[0.0, 0.0], [0.7, -1.1], [-1.3, 0.4]])  # shoulder, elbow


def edited(tmp_path: pathlib.Path, edit: tuple[str, str]) -> pathlib.Path:
    old, new = edit
    assert ARM.count(old) == 1, old  # the edit lands where it is meant to
    return write(tmp_path / "arm.urdf", ARM.replace(old, new))


@pytest.mark.parametrize("case", POSE_CASES)
def test_a_slip_that_changes_a_pose_is_an_error_that_does_not_block(case: str, tmp_path: pathlib.Path) -> None:
    edit, code = POSE_CASES[case]
    path = edited(tmp_path, edit)
    found = [f for f in kinfk.check_file(path) if f.code == code]
    assert len(found) == 1 and found[0].severity == "error" and not found[0].blocking, kinfk.check_file(path)
    added = next(row.strip() for row in edit[1].splitlines() if row.strip() not in ARM)  # the line of the slip
    line = next(n for n, row in enumerate(path.read_text().splitlines(), start=1) if added in row)
    assert found[0].location.line == line
    robot = kinfk.load(path)  # loads: the finding is on the robot
    assert [f.code for f in robot.findings if f.severity == "error"] == [code]
    links = ("upper", "fore", "finger")
    for q, expected in zip(Q, pinocchio_poses(path, robot.joint_names, links, Q), strict=True):
        poses = robot.fk(q)
        for link in links:  # read as urdfdom reads it: the slip is ignored, the first of two is used
            np.testing.assert_allclose(poses[link], expected[link], atol=ORACLE_TOL, err_msg=f"{case} {link}")
    assert main(["check", str(path)]) == 1


@pytest.mark.parametrize("case", OTHER_CASES)
def test_the_same_slip_where_no_pose_depends_on_it_stays_a_warning(case: str, tmp_path: pathlib.Path) -> None:
    edit, code = OTHER_CASES[case]
    path = edited(tmp_path, edit)
    assert [(f.code, f.severity) for f in kinfk.check_file(path)] == [(code, "warning")]
    assert main(["check", str(path)]) == 0


@pytest.mark.parametrize(
    "command",
    [["pose"], ["tree"], ["chain", "--to", "finger"], ["jacobian", "--link", "finger"], ["info"], ["view", "--html", "OUT"]],
    ids=lambda c: c[0],
)
def test_every_subcommand_that_poses_names_the_slip_on_one_line(
    command: list[str], tmp_path: pathlib.Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = edited(tmp_path, POSE_CASES["origin-misspelt"][0])
    args = [str(tmp_path / "page.html") if a == "OUT" else a for a in command]
    assert main([args[0], str(path), *args[1:]]) == 0
    err = capsys.readouterr().err
    (said,) = [row for row in err.splitlines() if "joint-attribute-unknown" in row]
    line = next(n for n, row in enumerate(path.read_text().splitlines(), start=1) if "xzy" in row)
    assert said.startswith(f"kinfk: {path}:{line}: error joint-attribute-unknown joint 'elbow': <origin> has an attribute 'xzy'")
    assert "did you mean 'xyz'?" in said and said.endswith(
        f"(the file's one error; it changes a pose, but blocks none; kinfk check {path} lists them)"
    )
    assert "Traceback" not in err


def test_the_slip_that_changes_a_pose_is_named_before_other_errors(
    tmp_path: pathlib.Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A file with an earlier error that changes no pose (a negative mass) names the pose first."""
    text = ARM.replace('<link name="base"/>', '<link name="base"><inertial><mass value="-1"/></inertial></link>')
    path = write(tmp_path / "arm.urdf", text.replace(ELBOW_ORIGIN, '<origin xyz="0.4 0 0" rpy="0 0 0.3" xzy="1 0 0"/>'))
    assert main(["pose", str(path)]) == 0
    (said,) = [row for row in capsys.readouterr().err.splitlines() if "lists them" in row]
    errors = [f for f in kinfk.check_file(path) if f.severity == "error"]
    assert errors[0].code == "mass-negative" and len(errors) > 1  # the first by line changes no pose
    assert " error joint-attribute-unknown " in said and f"(the first of {len(errors)} errors; it changes a pose" in said
