"""Files urdfdom 6 and pinocchio build that kinfk once refused, found by the mutation corpus
(tests/oracles/test_mutation_corpus.py): each loads as urdfdom reads it, with a non-blocking error.

- A ``<mimic>`` of a fixed, floating or planar joint: urdfdom never reads ``<mimic>``, so the
  follower is an ordinary joint (pinocchio without mimic; with mimic it refuses the file); kinfk
  reads it as an independent joint, and a joint that mimics it follows it.
- A ``<mimic>`` on a floating or planar joint: urdfdom and pinocchio, mimic on or off, ignore it.
- ``<joint name="">``: urdfdom names the joint '' and pinocchio builds it; kinfk loads it as the
  joint '' (a missing name attribute still refuses the file, as urdfdom refuses it).

The oracle for the poses is pinocchio: ``buildModelFromXML`` on the same text, each follower's
value written out (multiplier x leader + offset, derived by hand).
"""

from __future__ import annotations

import numpy as np
import pytest

import kinfk

from conftest import ORACLE_TOL, ROBOTS, SEED, pinocchio_q

LIMIT = '<limit lower="-2" upper="2" effort="1" velocity="1"/>'
# 'f' mimics the joint 'lead' (its type is filled in), 'g' mimics f: f is read as independent, g
# follows it (g = 2 f + 0.25).
LEADER = """<robot name="leader">
  <link name="a"/><link name="b"/><link name="c"/><link name="d"/>
  <joint name="lead" type="{type}">
    <parent link="a"/><child link="b"/><origin xyz="0.1 0 0.2" rpy="0 0.3 0"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="f" type="revolute">
    <parent link="b"/><child link="c"/><origin xyz="0.3 0 0" rpy="0.2 0 0"/><axis xyz="0 1 0"/>{limit}
    <mimic joint="lead" multiplier="3" offset="1"/>
  </joint>
  <joint name="g" type="prismatic">
    <parent link="c"/><child link="d"/><origin xyz="0 0.2 0"/><axis xyz="0.6 0 0.8"/>{limit}
    <mimic joint="f" multiplier="2" offset="0.25"/>
  </joint>
</robot>
"""
# A floating or planar joint 'free' with a <mimic> of the revolute 'j'.
FOLLOWER = """<robot name="follower">
  <link name="a"/><link name="b"/><link name="c"/>
  <joint name="j" type="revolute">
    <parent link="a"/><child link="b"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>{limit}
  </joint>
  <joint name="free" type="{type}">
    <parent link="b"/><child link="c"/><origin xyz="0.2 0 0"/><axis xyz="0 0 1"/>
    <mimic joint="j"/>
  </joint>
</robot>
"""


def _pinocchio(text: str, values: dict[str, float], links: tuple[str, ...], mimic: bool = False) -> dict[str, np.ndarray]:
    pin = pytest.importorskip("pinocchio")
    model = pin.buildModelFromXML(text, mimic=True) if mimic else pin.buildModelFromXML(text)
    data = model.createData()
    pin.framesForwardKinematics(model, data, pinocchio_q(pin, model, values))
    return {link: data.oMf[model.getFrameId(link, pin.BODY)].homogeneous.copy() for link in links}


@pytest.mark.parametrize("leader_type", ["fixed", "floating", "planar"])
def test_a_mimic_of_a_joint_that_does_not_move_is_an_independent_joint_its_followers_follow(leader_type: str) -> None:
    text = LEADER.format(type=leader_type, limit=LIMIT)
    robot = kinfk.load_string(text, file="leader.urdf")
    (finding,) = [f for f in robot.findings if f.severity == "error"]
    assert (finding.code, finding.blocking, finding.location.element) == ("mimic-leader-type", False, "joint 'f'")
    assert f"the {leader_type} joint 'lead'" in finding.message and "independent" in finding.message
    assert robot.joint_names == ("f",)
    for f in np.random.default_rng(SEED).uniform(-2, 2, 5):
        poses = robot.fk(np.array([f]))  # a floating or planar leader stays at its neutral pose
        expected = _pinocchio(text, {"f": f, "g": 2 * f + 0.25}, ("c", "d"))
        for link in ("c", "d"):
            np.testing.assert_allclose(poses[link], expected[link], rtol=0, atol=ORACLE_TOL)


def test_pinocchio_with_mimic_refuses_a_mimic_of_a_fixed_joint() -> None:
    """The error stays an error: the tool that reads mimics refuses the file."""
    pin = pytest.importorskip("pinocchio")
    with pytest.raises(ValueError, match="mimic"):
        pin.buildModelFromXML(LEADER.format(type="fixed", limit=LIMIT), mimic=True)


@pytest.mark.parametrize("joint_type", ["floating", "planar"])
def test_a_mimic_on_a_floating_or_planar_joint_is_ignored(joint_type: str) -> None:
    text = FOLLOWER.format(type=joint_type, limit=LIMIT)
    robot = kinfk.load_string(text, file="follower.urdf")
    (finding,) = [f for f in robot.findings if f.severity == "error"]
    assert (finding.code, finding.blocking, finding.location.element) == ("mimic-joint-type", False, "joint 'free'")
    assert "ignored" in finding.message
    assert robot.joint_names == ("j",)
    poses = robot.fk(np.array([0.7]))  # the floating or planar joint at its neutral pose, as pinocchio's
    for mimic in (False, True):  # pinocchio builds it with mimic on too, ignoring the <mimic>
        expected = _pinocchio(text, {"j": 0.7}, ("b", "c"), mimic=mimic)
        for link in ("b", "c"):
            np.testing.assert_allclose(poses[link], expected[link], rtol=0, atol=ORACLE_TOL)


UR5_PATH = ROBOTS / "ur5.urdf"
UR5 = UR5_PATH.read_text()


@pytest.mark.parametrize("joint", ["elbow_joint", "tool0_joint"])
def test_a_joint_named_empty_loads_as_the_joint_named_empty(joint: str) -> None:
    assert f'name="{joint}"' in UR5
    text = UR5.replace(f'name="{joint}"', 'name=""', 1)
    robot = kinfk.load_string(text, file="ur5.urdf")
    (finding,) = [f for f in robot.findings if f.severity == "error"]
    assert (finding.code, finding.blocking, finding.message) == ("attribute-missing", False, "joint has an empty name")
    names = kinfk.load(UR5_PATH).joint_names
    expected_names = tuple("" if n == joint else n for n in names)
    assert robot.joint_names == expected_names
    q = np.random.default_rng(SEED).uniform(-3, 3, len(names))
    poses = robot.fk(q)
    expected = _pinocchio(text, dict(zip(expected_names, q, strict=True)), tuple(poses))
    for link, T in poses.items():
        np.testing.assert_allclose(T, expected[link], rtol=0, atol=ORACLE_TOL)
    assert robot.fk(dict(zip(expected_names, q, strict=True)))["tool0"].tolist() == poses["tool0"].tolist()


def test_a_joint_without_a_name_or_two_named_empty_are_refused_as_urdfdom_refuses_them() -> None:
    pin = pytest.importorskip("pinocchio")
    nameless = UR5.replace('name="elbow_joint"', "", 1)
    twice = UR5.replace('name="elbow_joint"', 'name=""', 1).replace('name="wrist_1_joint"', 'name=""', 1)
    for text, code in ((nameless, "attribute-missing"), (twice, "joint-duplicate")):
        with pytest.raises(ValueError, match="does not contain a valid URDF model"):
            pin.buildModelFromXML(text)
        with pytest.raises(kinfk.InvalidRobotError) as err:
            kinfk.load_string(text, file="ur5.urdf")
        assert code in {f.code for f in err.value.findings if f.blocking}
