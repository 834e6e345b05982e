"""Python habits (issue 25, item 5): ``robot.configuration_from(q, joint_names)`` reorders a ``q``
given in another tool's joint order, a partial mapping refused by ``fk`` names
``robot.configuration(mapping)``, and ``robot.limits`` is what its docstring says.

The oracle is pinocchio on example-robot-data's Baxter, in pinocchio's own joint order and q
layout (it orders the left arm before the right one; kinfk keeps the file's order, right first):
pinocchio's q reordered must give kinfk poses equal to pinocchio's. The limits are hand-written.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import kinfk

from conftest import ORACLE_TOL, ROBOTS, SEED, erd_share

BAXTER = erd_share() / "example-robot-data" / "robots" / "baxter_description" / "urdf" / "baxter.urdf"
PLANAR = ROBOTS / "planar_2r.urdf"  # shoulder, elbow (revolute), tool_joint (fixed)


@pytest.fixture(scope="module")
def baxter() -> kinfk.Robot:
    return kinfk.load(BAXTER)


@pytest.fixture(scope="module")
def planar() -> kinfk.Robot:
    return kinfk.load(PLANAR)


def pinocchio_order(model) -> list[str]:  # type: ignore[no-untyped-def]
    """The names of the 1-DoF joints of a pinocchio model, in the order of its q."""
    joints = [(joint.idx_q, name) for name, joint in zip(model.names[1:], model.joints[1:], strict=True) if joint.nq == 1]
    assert all(joint.nq in (0, 1) for joint in model.joints[1:])  # Baxter: no continuous (cos, sin) nor free joint
    return [name for _, name in sorted(joints)]


def pinocchio_fk(pin, model, q: np.ndarray, links: tuple[str, ...]) -> dict[str, np.ndarray]:  # type: ignore[no-untyped-def]
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    return {link: data.oMf[model.getFrameId(link, pin.BODY)].homogeneous.copy() for link in links}


def test_pinocchio_s_q_reordered_gives_pinocchio_s_poses(baxter: kinfk.Robot) -> None:
    pin = pytest.importorskip("pinocchio")
    model = pin.buildModelFromUrdf(str(BAXTER), mimic=True)
    order = pinocchio_order(model)
    assert order != list(baxter.joint_names) and sorted(order) == sorted(baxter.joint_names)  # same joints, other order
    rng = np.random.default_rng(SEED)
    Q_pin = rng.uniform(model.lowerPositionLimit, model.upperPositionLimit, (5, model.nq))
    Q = baxter.configuration_from(Q_pin, order)
    assert Q.shape == (5, baxter.dof)
    batch = baxter.fk(Q)
    for n, q_pin in enumerate(Q_pin):
        expected = pinocchio_fk(pin, model, q_pin, baxter.link_names)
        single = baxter.fk(baxter.configuration_from(q_pin, order))
        for link in baxter.link_names:
            np.testing.assert_allclose(single[link], expected[link], rtol=0, atol=ORACLE_TOL, err_msg=link)
            np.testing.assert_allclose(batch[link][n], expected[link], rtol=0, atol=ORACLE_TOL, err_msg=link)
    # what the helper is for: the same q passed straight in poses the arms the other way round
    wrong = baxter.fk(Q_pin[0])["left_gripper"]
    assert np.abs(wrong - pinocchio_fk(pin, model, Q_pin[0], ("left_gripper",))["left_gripper"]).max() > 0.1


def test_a_mimic_follower_pinocchio_counts_as_a_joint_is_named(baxter: kinfk.Robot) -> None:
    """Without mimic=True pinocchio makes each finger follower a joint of q; kinfk's q has no column for it."""
    pin = pytest.importorskip("pinocchio")
    order = pinocchio_order(pin.buildModelFromUrdf(str(BAXTER)))
    with pytest.raises(kinfk.ConfigurationError) as caught:
        baxter.configuration_from(np.zeros(len(order)), order)
    follower = order.index("l_gripper_r_finger_joint")
    assert str(caught.value) == (
        f"joint_names[{follower}] 'l_gripper_r_finger_joint' is a mimic joint (it follows 'l_gripper_l_finger_joint'), "
        "not in robot.joint_names; leave its column out of q"
    )


def test_the_result_is_a_new_array_in_joint_names_order(planar: kinfk.Robot) -> None:
    given = np.array([0.5, -0.25])  # elbow, shoulder
    q = planar.configuration_from(given, ["elbow", "shoulder"])
    assert q.tolist() == [-0.25, 0.5] and q.flags.writeable and not np.shares_memory(q, given)
    T_root_tool = planar.pose("tool", q)  # planar 2R closed form: l1 = 1.0 m, l2 = 0.5 m
    np.testing.assert_allclose(
        T_root_tool[:2, 3], [math.cos(-0.25) + 0.5 * math.cos(0.25), math.sin(-0.25) + 0.5 * math.sin(0.25)], atol=1e-15
    )


@pytest.mark.parametrize(
    ("names", "q", "error", "message"),
    [
        (["shoulder", "elbw"], [0, 0], kinfk.UnknownNameError, "robot 'planar_2r': unknown joint 'elbw'; did you mean 'elbow'?"),
        (["shoulder", "shoulder"], [0, 0], kinfk.ConfigurationError, "joint_names names joint 'shoulder' twice (at 0 and 1); expected each joint once"),
        (["elbow"], [0], kinfk.ConfigurationError, "joint_names has no joint 'shoulder'; expected every joint in robot.joint_names once"),
        (["elbow", "shoulder", "tool_joint"], [0, 0, 0], kinfk.ConfigurationError, "joint_names[2] 'tool_joint' is a fixed joint, not in robot.joint_names; leave its column out of q"),
        (["elbow", "shoulder"], [0, 0, 0], kinfk.ConfigurationError, "q has shape (3,); expected (2,) or (N, 2), one column per name of joint_names"),
        (["elbow", "shoulder"], [[[0, 0]]], kinfk.ConfigurationError, "q has shape (1, 1, 2); expected (2,) or (N, 2), one column per name of joint_names"),
        ("elbow", [0, 0], kinfk.ConfigurationError, "joint_names='elbow': expected a sequence of joint names, the order of q's columns"),
    ],
)  # fmt: skip
def test_a_name_that_is_not_exactly_the_robot_s_is_an_error(
    planar: kinfk.Robot, names: object, q: object, error: type[Exception], message: str
) -> None:
    with pytest.raises(error) as caught:
        planar.configuration_from(q, names)  # type: ignore[arg-type]
    assert str(caught.value) == message


def test_a_partial_mapping_names_the_helper_that_fills_the_rest(planar: kinfk.Robot) -> None:
    with pytest.raises(kinfk.ConfigurationError) as caught:
        planar.fk({"elbow": 0.5})
    assert str(caught.value) == (
        "q has no value for joint 'shoulder'; a mapping must name every joint in joint_names "
        "(robot.configuration(mapping) fills the rest with 0)"
    )
    np.testing.assert_array_equal(planar.fk(planar.configuration({"elbow": 0.5}))["tool"], planar.fk([0.0, 0.5])["tool"])


LIMITS = """<robot name="limits">
  <link name="a"/><link name="b"/><link name="c"/><link name="d"/><link name="e"/><link name="f"/><link name="g"/>
  <joint name="spin" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>
  <joint name="half" type="revolute"><parent link="b"/><child link="c"/><axis xyz="0 0 1"/>
    <limit upper="1.5" effort="1" velocity="1"/></joint>
  <joint name="inverted" type="revolute"><parent link="c"/><child link="d"/><axis xyz="0 0 1"/>
    <limit lower="1" upper="-1" effort="1" velocity="1"/></joint>
  <joint name="slide" type="prismatic"><parent link="d"/><child link="e"/><axis xyz="1 0 0"/>
    <limit lower="-0.1" upper="0.2" effort="1" velocity="1"/></joint>
  <joint name="follow" type="prismatic"><parent link="e"/><child link="f"/><axis xyz="1 0 0"/>
    <limit lower="-5" upper="5" effort="1" velocity="1"/><mimic joint="slide"/></joint>
  <joint name="bare" type="revolute"><parent link="f"/><child link="g"/><axis xyz="0 0 1"/></joint>
</robot>
"""


def test_limits_are_two_read_only_arrays_in_joint_names_order() -> None:
    """What the docstring says: (dof,) each, q's order, radians and metres; no bound is -inf/inf,
    a missing attribute 0 (urdfdom), a mimic follower has no entry."""
    robot = kinfk.load_string(LIMITS)
    assert robot.joint_names == ("spin", "half", "inverted", "slide", "bare")
    lower, upper = robot.limits
    assert lower.shape == upper.shape == (robot.dof,) and lower.dtype == upper.dtype == np.float64
    assert lower.tolist() == [-math.inf, 0.0, -math.inf, -0.1, -math.inf]
    assert upper.tolist() == [math.inf, 1.5, math.inf, 0.2, math.inf]
    assert not lower.flags.writeable and not upper.flags.writeable
    np.testing.assert_array_equal(np.clip([9.0, 9.0, 9.0, 9.0, 9.0], *robot.limits), [9.0, 1.5, 9.0, 0.2, 9.0])
