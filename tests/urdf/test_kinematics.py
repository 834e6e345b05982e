"""kinfk.load's first read (kinfk.urdf.kinematics): a plainly written file's kinematics, the rest
of the file read when asked for. The oracle is the full reader (kinfk.urdf.parse), itself held
against pinocchio and yourdfpy elsewhere: the same joints, tree, mimics and limits bit for bit,
the same findings, the same refusals."""

from __future__ import annotations

import dataclasses
import pathlib
import pickle
import threading
from typing import Any

import numpy as np
import pytest

import kinfk
from kinfk import urdf
from kinfk.urdf.robot_text import RobotText

from conftest import erd_share, erd_urdfs

ERD = erd_share() / "example-robot-data" / "robots"
ERD_FILES = erd_urdfs()

ARM = """<robot name="arm">
  <link name="base"><visual><geometry><box size="1 1 1"/></geometry></visual></link>
  <link name="upper"><inertial><mass value="1"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <link name="fore"/>
  <link name="hand"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.5" rpy="0 0.3 0"/><axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="1.5" effort="10" velocity="2"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper"/><child link="fore"/>
    <origin xyz="0.4 0 0" rpy="0.1 0 -0.2"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="5" velocity="1"/>
  </joint>
  <joint name="wrist" type="revolute">
    <parent link="fore"/><child link="hand"/>
    <origin xyz="0.3 0 0"/><axis xyz="0 1 0"/>
    <mimic joint="elbow" multiplier="-0.5" offset="0.1"/>
    <limit lower="-3" upper="3" effort="5" velocity="1"/>
  </joint>
</robot>
"""


def kinematics(model: kinfk.RobotModel) -> tuple[object, ...]:
    """Everything the first read gives, arrays as bytes (bit for bit)."""
    joints = tuple(
        (
            j.name,
            j.type,
            j.parent,
            j.child,
            j.origin.tobytes(),
            j.axis.tobytes(),
            j.limit,
            j.mimic,
            j.line,
            j.motion,
            j.principal_axis,
        )
        for j in model.joints
    )
    links = tuple((link.name, link.line) for link in model.links)
    return (model.name, model.file, model.root, links, joints, model.joint_names, dict(model.mimic_of))


def canonical(value: Any) -> Any:
    """``value`` with every array as its bytes, so that two models compare field by field."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return (type(value).__name__, tuple(canonical(getattr(value, f.name)) for f in dataclasses.fields(value)))
    if isinstance(value, np.ndarray):
        return (value.dtype.str, value.shape, value.tobytes())
    if isinstance(value, dict):
        return tuple((k, canonical(v)) for k, v in value.items())
    if isinstance(value, (tuple, list)):
        return tuple(canonical(v) for v in value)
    return value


def plain(text: str) -> kinfk.RobotModel | None:
    read = urdf.read_plain(RobotText(text.encode(), "arm.urdf"))
    return None if read is None else read[0]


@pytest.mark.parametrize("path", ERD_FILES, ids=lambda p: p.name)
def test_plain_read_is_the_full_readers_kinematics(path: pathlib.Path) -> None:
    data = path.read_bytes()
    read = urdf.read_plain(RobotText(data, str(path)))
    try:
        full = urdf.parse(data, str(path))
    except kinfk.InvalidRobotError:  # ur3.urdf: no links (a file of xacro includes)
        assert read is None
        return
    if read is not None:
        assert kinematics(read[0]) == kinematics(full)
        assert read[0].findings == () and canonical(read[1].read()) == canonical(full)


def test_panda_and_talos_are_read_plainly() -> None:
    for rel in ("panda_description/urdf/panda.urdf", "talos_data/robots/talos_reduced.urdf"):
        assert urdf.read_plain(RobotText((ERD / rel).read_bytes(), rel)) is not None, rel


def test_a_loaded_robot_gives_every_finding_of_the_full_reader() -> None:
    # Findings the first read does not look at: a zero inertia, an unknown attribute of a visual,
    # numbers separated by a TAB (the raw-text scan the first read leaves out).
    text = ARM.replace('<box size="1 1 1"/>', '<box size="1 1 1" colour="red"/>').replace('xyz="0.4 0 0"', 'xyz="0.4\t0 0"')
    assert plain(text) is not None
    robot = kinfk.load_string(text, "arm.urdf")
    full = urdf.parse(text.encode(), "arm.urdf")
    assert [f.code for f in robot.findings] == ["attribute-unknown", "inertia-not-positive-definite", "number-separator"]
    assert robot.findings == full.findings
    assert canonical(robot.model) == canonical(full)
    assert robot.link("base").visuals[0].geometry.size == (1.0, 1.0, 1.0)
    np.testing.assert_array_equal(robot.joint("elbow").origin, full.joints[1].origin)


def test_the_first_read_poses_as_the_full_model() -> None:
    lazy = kinfk.load_string(ARM)
    eager = kinfk.Robot(urdf.parse(ARM.encode()))
    q = np.array([[0.3, -0.7], [1.2, 0.4]])
    assert lazy.joint_names == eager.joint_names == ("shoulder", "elbow")
    np.testing.assert_array_equal(lazy.fk(q).array, eager.fk(q).array)
    np.testing.assert_array_equal(lazy.limits[0], eager.limits[0])
    # wrist = -0.5 elbow + 0.1, by hand, about y: its rotation is R_y(-0.5 * 0.4 + 0.1) relative to fore
    T_fore_hand = np.linalg.inv(lazy.fk(q[1])["fore"]) @ lazy.fk(q[1])["hand"]
    angle = -0.5 * 0.4 + 0.1
    np.testing.assert_allclose(
        T_fore_hand[:3, :3], [[np.cos(angle), 0, np.sin(angle)], [0, 1, 0], [-np.sin(angle), 0, np.cos(angle)]], atol=1e-15
    )


# Each is read by the full reader: a finding, another reading, or a refusal only it can give.
NOT_PLAIN = {
    "two spaces": ('xyz="0 0 0.5"', 'xyz="0  0 0.5"'),
    "empty xyz": ('xyz="0 0 0.5"', 'xyz=""'),
    "empty rpy": ('rpy="0 0.3 0"', 'rpy=""'),
    "rpy of two numbers": ('rpy="0 0.3 0"', 'rpy="0 0.3"'),
    "xyz of four numbers": ('xyz="0 0 0.5"', 'xyz="0 0 0.5 1"'),
    "xyz of four, rpy of two": ('xyz="0 0 0.5" rpy="0 0.3 0"', 'xyz="0 0 0.5 0" rpy="0.3 0"'),
    "limit of two numbers": ('effort="10"', 'effort="10 1"'),
    "infinite rpy": ('rpy="0 0.3 0"', 'rpy="0 inf 0"'),
    # a plain number over the full reader's length limit: refused there (an origin) or not read (a bound)
    "long bound": ('upper="1.5"', 'upper="0.' + "0" * 2000 + '1"'),
    "long origin": ('xyz="0 0 0.5"', 'xyz="0 0 0.' + "0" * 2000 + '5"'),
    "long mimic offset": ('offset="0.1"', 'offset="0.' + "0" * 2000 + '1"'),
    "long axis": ('<axis xyz="0 0 1"/>', '<axis xyz="0 0 1.' + "0" * 2000 + '"/>'),
    "xacro expression": ('xyz="0 0 0.5"', 'xyz="0 0 ${0.5}"'),
    "quaternion": ('rpy="0 0.3 0"', 'quat_xyzw="0 0 0 1"'),
    "axis not unit": ('<axis xyz="0 0 1"/>', '<axis xyz="0 0 2"/>'),
    "axis zero": ('<axis xyz="0 0 1"/>', '<axis xyz="0 0 0"/>'),
    "axis without xyz": ('<axis xyz="0 0 1"/>', "<axis/>"),
    "no limit": ('<limit lower="-1.5" upper="1.5" effort="10" velocity="2"/>', ""),
    "no lower": ('lower="-1.5" upper="1.5"', 'upper="1.5"'),
    "inverted limit": ('lower="-1.5" upper="1.5"', 'lower="1.5" upper="-1.5"'),
    "no effort": ('effort="10" velocity="2"', 'velocity="2"'),
    "acceleration": ('effort="10" velocity="2"', 'effort="10" velocity="2" acceleration="1"'),
    "infinite": ('upper="1.5"', 'upper="inf"'),
    "hex-like": ('upper="1.5"', 'upper="0x1"'),
    "empty joint name": ('name="elbow"', 'name=""'),
    "unknown type": ('type="revolute">\n    <parent link="upper"/>', 'type="hinge">\n    <parent link="upper"/>'),
    "link without name": ('<link name="fore"/>', "<link/>"),
    "undefined link": ('<child link="hand"/>', '<child link="palm"/>'),
    "mimic without joint": ('<mimic joint="elbow" multiplier="-0.5" offset="0.1"/>', '<mimic multiplier="-0.5"/>'),
    "version": ('<robot name="arm">', '<robot name="arm" version="1.3">'),
    "no robot name": ('<robot name="arm">', "<robot>"),
    "duplicate link": ('<link name="hand"/>', '<link name="hand"/><link name="hand"/>'),
}


@pytest.mark.parametrize("case", sorted(NOT_PLAIN))
def test_anything_not_plain_is_the_full_readers(case: str) -> None:
    old, new = NOT_PLAIN[case]
    assert old in ARM
    text = ARM.replace(old, new, 1)
    assert plain(text) is None
    try:
        full = urdf.parse(text.encode(), "arm.urdf")
    except kinfk.InvalidRobotError as err:
        with pytest.raises(kinfk.InvalidRobotError) as refused:
            kinfk.load_string(text, "arm.urdf")
        assert refused.value.findings == err.findings
        return
    robot = kinfk.load_string(text, "arm.urdf")
    assert canonical(robot.model) == canonical(full) and robot.findings == full.findings and robot.findings


def test_strict_reads_in_full_now() -> None:
    text = ARM.replace(
        'effort="5" velocity="1"/>\n  </joint>\n  <joint name="wrist"',
        'effort="-5" velocity="1"/>\n  </joint>\n  <joint name="wrist"',
    )
    assert plain(text) is not None  # a negative effort: an error that leaves the poses defined
    assert any(f.severity == "error" for f in kinfk.load_string(text).findings)
    with pytest.raises(kinfk.InvalidRobotError, match="negative"):
        kinfk.load_string(text, strict=True)


def test_a_file_loaded_plainly_pickles_and_changes_settings_unread() -> None:
    robot = kinfk.load_string(ARM, "arm.urdf", kernel="numpy")
    copy = pickle.loads(pickle.dumps(robot))
    other = robot.with_settings(threads=1)
    compiled = robot.with_settings(kernel="compiled") if "compiled" in kinfk.solver.choice.KERNELS else robot
    full = urdf.parse(ARM.encode(), "arm.urdf")
    for r in (copy, other, compiled, robot):
        assert r.findings == full.findings and canonical(r.model) == canonical(full)
        np.testing.assert_array_equal(r.fk([0.2, 0.1]).array, kinfk.Robot(full).fk([0.2, 0.1]).array)
    assert other.model is robot.model  # a copy made before the full read shares it: the file is read once


def test_threads_read_the_rest_once_alike() -> None:
    robot = kinfk.load_string(ARM, "arm.urdf")
    seen: list[object] = []
    threads = [threading.Thread(target=lambda: seen.append(robot.findings)) for _ in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(seen) == 8 and all(s == urdf.parse(ARM.encode(), "arm.urdf").findings for s in seen)


def test_an_unknown_link_is_named_without_reading_the_rest() -> None:
    robot = kinfk.load_string(ARM)
    with pytest.raises(kinfk.UnknownNameError, match="hand"):
        robot.fk([0.0, 0.0], links=["hnd"])
    assert robot._model is None  # the file's other parts are still unread


def test_poses_jacobians_and_ik_leave_the_rest_unread() -> None:
    robot = kinfk.load_string(ARM)
    robot.pose("hand", [0.1, 0.2])
    robot.fk([[0.1, 0.2]], links=["fore"])
    robot.jacobian("hand", [0.1, 0.2])
    robot.transform("fore", "hand", [0.1, 0.2])
    result = robot.ik("fore", robot.pose("fore", [0.3, -0.4]))
    assert result.success and robot._model is None
    assert [f.code for f in robot.findings] == ["inertia-not-positive-definite"] and robot._model is not None
