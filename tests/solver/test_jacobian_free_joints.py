"""Robot.jacobian(..., free_joints=True): the floating and planar joints' columns (issue 27 item 2).

- pinocchio's computeFrameJacobian (LOCAL_WORLD_ALIGNED = "world", LOCAL = "local") on legged and
  humanoid example-robot-data robots: pinocchio reads the file under its JointModelFreeFlyer (or
  JointModelPlanar) root, kinfk the same file wrapped under a floating (or planar) joint of our own,
  both at the same base pose; the free joint's columns and every joint's column compared;
- the closed form of a link 1 m along x on a planar joint, derived by hand below;
- central finite differences of kinfk's poses along a body-frame twist of the free joint's child
  (a different code path: fk, not the Jacobian);
- the default shape unchanged, the dof columns unchanged, zero columns off the path, batches.
"""

from __future__ import annotations

import pathlib
import re
from typing import Literal

import numpy as np
import pytest

import kinfk

from conftest import ORACLE_TOL, SEED, erd_share, pinocchio_q

Frame = Literal["world", "local"]
FRAMES: tuple[Frame, ...] = ("world", "local")
FD_STEP = 1e-5  # central differences: truncation ~ h^2, rounding ~ eps / h
FD_TOL = 1e-6
CONFIGS = 2  # seeded random configurations per robot and frame
# Legged robots and humanoids whose base pinocchio's free flyer moves (none of them has mimic joints).
FREE_BASE = (
    "anymal_c_simple_description/urdf/anymal.urdf",
    "solo_description/robots/solo12.urdf",
    "go1_description/urdf/go1.urdf",
    "talos_data/robots/talos_reduced.urdf",
    "g1_description/urdf/g1_29dof_rev_1_0.urdf",
)
FREE_JOINT = "kinfk_base_joint"  # the wrapping joint's name, and its parent link's with "_world"

# A planar joint (axis z) and a link 1 m along x on it: the hand-derived case.
PLANAR_URDF = """<robot name="planar_puck">
<link name="ground"/><link name="puck"/><link name="tip"/><link name="beside"/>
<joint name="plane" type="planar"><parent link="ground"/><child link="puck"/><axis xyz="0 0 1"/></joint>
<joint name="arm" type="fixed"><parent link="puck"/><child link="tip"/><origin xyz="1 0 0"/></joint>
<joint name="other" type="revolute"><parent link="ground"/><child link="beside"/><axis xyz="0 0 1"/>
  <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
"""
# A planar joint on a tilted axis, a floating joint below it, a revolute and a continuous joint:
# the finite-difference case (every free column moves the tip; none is on a principal axis).
CHAIN_URDF = """<robot name="free_chain">
<link name="ground"/><link name="puck"/><link name="flyer"/><link name="arm"/><link name="tip"/>
<joint name="plane" type="planar"><parent link="ground"/><child link="puck"/><origin xyz="1 2 0" rpy="0 0 0.3"/>
  <axis xyz="0.6 0 0.8"/></joint>
<joint name="fly" type="floating"><parent link="puck"/><child link="flyer"/><origin xyz="0 0 0.5" rpy="0.1 0.2 0.3"/></joint>
<joint name="elbow" type="revolute"><parent link="flyer"/><child link="arm"/><origin xyz="0.1 0 0" rpy="0.2 -0.4 1"/>
  <axis xyz="0 -1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
<joint name="wrist" type="continuous"><parent link="arm"/><child link="tip"/><origin xyz="0 0.2 0.3" rpy="1 0 0"/>
  <axis xyz="1 0 0"/></joint>
</robot>
"""


# --- helpers ----------------------------------------------------------------------------------------
def _skew(w: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def _exp(twist: np.ndarray) -> np.ndarray:
    """exp of the se(3) twist (v; w) as a (4, 4) transform (closed form, not kinfk's)."""
    v, w = twist[:3], twist[3:]
    angle = float(np.linalg.norm(w))
    K = _skew(w)
    if angle < 1e-12:
        R, V = np.eye(3) + K, np.eye(3) + K / 2
    else:
        R = np.eye(3) + np.sin(angle) / angle * K + (1 - np.cos(angle)) / angle**2 * K @ K
        V = np.eye(3) + (1 - np.cos(angle)) / angle**2 * K + (angle - np.sin(angle)) / angle**3 * K @ K
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, V @ v
    return T


def _random_pose(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """(T (4, 4), quaternion xyzw) of a random base pose."""
    quat = rng.normal(size=4)
    quat /= np.linalg.norm(quat)
    x, y, z, w = quat
    R = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, rng.uniform(-1, 1, size=3)
    return T, quat


def _wrapped(path: pathlib.Path, root: str, joint_type: str, tmp_path: pathlib.Path) -> pathlib.Path:
    """The file with a new root link and a ``joint_type`` joint (identity origin, axis z) to its root."""
    text = path.read_text()
    extra = (
        f'<link name="{FREE_JOINT}_world"/><joint name="{FREE_JOINT}" type="{joint_type}">'
        f'<parent link="{FREE_JOINT}_world"/><child link="{root}"/><axis xyz="0 0 1"/></joint>'
    )
    text = re.sub(r"(<robot\b[^>]*>)", lambda m: m.group(1) + extra, text, count=1)
    out = tmp_path / path.name
    out.write_text(text)
    return out


def _configuration(robot: kinfk.Robot, rng: np.random.Generator) -> np.ndarray:
    lower, upper = robot.limits
    return rng.uniform(np.where(np.isfinite(lower), lower, -np.pi), np.where(np.isfinite(upper), upper, np.pi))


def _pinocchio_case(name: str, joint_type: str, tmp_path: pathlib.Path):  # type: ignore[no-untyped-def]
    pin = pytest.importorskip("pinocchio")
    path = erd_share() / "example-robot-data" / "robots" / name
    if not path.exists():
        pytest.skip(f"{name} is not in this example-robot-data")
    root = kinfk.load(path).root
    robot = kinfk.load(_wrapped(path, root, joint_type, tmp_path))
    root_joint = pin.JointModelFreeFlyer() if joint_type == "floating" else pin.JointModelPlanar()
    model = pin.buildModelFromUrdf(str(path), root_joint)
    return pin, robot, model, model.createData()


def _pinocchio_columns(pin, model, robot: kinfk.Robot, width: int) -> list[int]:  # type: ignore[no-untyped-def]
    """pinocchio's v index of each of kinfk's columns: the joints', then the free root's ``width``."""
    return [model.joints[model.getJointId(n)].idx_v for n in robot.joint_names] + list(range(width))


# --- pinocchio --------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", FREE_BASE)
@pytest.mark.parametrize("frame", FRAMES)
def test_floating_columns_equal_pinocchio_free_flyer(name: str, frame: Frame, tmp_path: pathlib.Path) -> None:
    pin, robot, model, data = _pinocchio_case(name, "floating", tmp_path)
    reference = pin.LOCAL_WORLD_ALIGNED if frame == "world" else pin.LOCAL
    columns = _pinocchio_columns(pin, model, robot, 6)
    assert robot.free_column_names == tuple(f"{FREE_JOINT}.{c}" for c in ("vx", "vy", "vz", "wx", "wy", "wz"))
    rng = np.random.default_rng(SEED)
    for _ in range(CONFIGS):
        q = _configuration(robot, rng)
        T, quat = _random_pose(rng)
        q_pin = pinocchio_q(pin, model, dict(zip(robot.joint_names, q, strict=True)))
        q_pin[:3], q_pin[3:7] = T[:3, 3], quat  # pinocchio's free flyer: x y z qx qy qz qw
        pin.computeJointJacobians(model, data, q_pin)
        pin.updateFramePlacements(model, data)
        for link in robot.link_names[1:]:  # the wrapper's own root link is not in pinocchio's model
            J = robot.jacobian(link, q, frame=frame, floating={FREE_JOINT: T}, free_joints=True)
            assert J.shape == (6, robot.dof + 6)
            frame_id = model.getFrameId(link, pin.BODY)
            expected = pin.getFrameJacobian(model, data, frame_id, reference)[:, columns]
            np.testing.assert_allclose(J, expected, rtol=0, atol=ORACLE_TOL, err_msg=f"{name} {link} {frame}")


@pytest.mark.parametrize("frame", FRAMES)
def test_planar_columns_equal_pinocchio_planar(frame: Frame, tmp_path: pathlib.Path) -> None:
    pin, robot, model, data = _pinocchio_case(FREE_BASE[1], "planar", tmp_path)
    reference = pin.LOCAL_WORLD_ALIGNED if frame == "world" else pin.LOCAL
    columns = _pinocchio_columns(pin, model, robot, 3)
    assert robot.free_column_names == (f"{FREE_JOINT}.v1", f"{FREE_JOINT}.v2", f"{FREE_JOINT}.w")
    rng = np.random.default_rng(SEED + 1)
    for _ in range(CONFIGS):
        q = _configuration(robot, rng)
        u, v, angle = rng.uniform(-1, 1, size=3)
        q_pin = pinocchio_q(pin, model, dict(zip(robot.joint_names, q, strict=True)))
        q_pin[:4] = u, v, np.cos(angle), np.sin(angle)  # pinocchio's planar: x y cos sin
        pin.computeJointJacobians(model, data, q_pin)
        pin.updateFramePlacements(model, data)
        for link in robot.link_names[1:]:
            J = robot.jacobian(link, q, frame=frame, planar={FREE_JOINT: (u, v, angle)}, free_joints=True)
            expected = pin.getFrameJacobian(model, data, model.getFrameId(link, pin.BODY), reference)[:, columns]
            np.testing.assert_allclose(J, expected, rtol=0, atol=ORACLE_TOL, err_msg=f"{link} {frame}")


# --- the closed form --------------------------------------------------------------------------------
@pytest.mark.parametrize("angle", [0.0, 0.7, -2.0])
def test_planar_closed_form(angle: float) -> None:
    # tip = puck's origin (u, v, 0) + Rz(angle) (1, 0, 0). Body-frame units in puck's axes Rz(angle):
    # v1 moves along (c, s, 0), v2 along (-s, c, 0); w turns about z, the tip moving as
    # z × (p − o) = z × (c, s, 0) = (-s, c, 0). In tip's axes (also Rz(angle)): (1,0,0), (0,1,0), (0,1,0).
    c, s = np.cos(angle), np.sin(angle)
    robot = kinfk.load_string(PLANAR_URDF)
    planar = {"plane": (0.3, -0.4, angle)}
    world = robot.jacobian("tip", [0.5], planar=planar, free_joints=True)
    expected = np.zeros((6, 4))
    expected[:, 1] = [c, s, 0, 0, 0, 0]
    expected[:, 2] = [-s, c, 0, 0, 0, 0]
    expected[:, 3] = [-s, c, 0, 0, 0, 1]
    np.testing.assert_allclose(world, expected, rtol=0, atol=ORACLE_TOL)
    local = robot.jacobian("tip", [0.5], frame="local", planar=planar, free_joints=True)
    expected_local = np.zeros((6, 4))
    expected_local[:, 1] = [1, 0, 0, 0, 0, 0]
    expected_local[:, 2] = [0, 1, 0, 0, 0, 0]
    expected_local[:, 3] = [0, 1, 0, 0, 0, 1]
    np.testing.assert_allclose(local, expected_local, rtol=0, atol=ORACLE_TOL)
    # a point 0.5 m further along the tip's y: w moves it by z × (c·1 − s·0.5, s·1 + c·0.5, 0)
    pointed = robot.jacobian("tip", [0.5], planar=planar, point=[0, 0.5, 0], free_joints=True)
    np.testing.assert_allclose(pointed[:, 3], [-(s + 0.5 * c), c - 0.5 * s, 0, 0, 0, 1], rtol=0, atol=ORACLE_TOL)
    # the revolute joint's link is not below the planar joint: zero planar columns
    np.testing.assert_array_equal(robot.jacobian("beside", [0.5], planar=planar, free_joints=True)[:, 1:], 0.0)


# --- finite differences of fk -----------------------------------------------------------------------
def _velocity(robot: kinfk.Robot, point: np.ndarray, q: np.ndarray, states: list[dict]) -> np.ndarray:  # type: ignore[type-arg]
    """(v; w) of ``point`` on "tip" in root axes by central differences of fk; ``states``: the
    ``floating=``/``planar=`` keywords at t = +FD_STEP, -FD_STEP and 0 along the motion."""
    T_plus, T_minus, T0 = (robot.pose("tip", q, **state) for state in states)
    v = ((T_plus[:3, :3] @ point + T_plus[:3, 3]) - (T_minus[:3, :3] @ point + T_minus[:3, 3])) / (2 * FD_STEP)
    W = (T_plus[:3, :3] - T_minus[:3, :3]) / (2 * FD_STEP) @ T0[:3, :3].T
    return np.concatenate([v, [W[2, 1], W[0, 2], W[1, 0]]])


@pytest.mark.parametrize("frame", FRAMES)
def test_free_columns_are_the_velocity_of_a_body_twist(frame: Frame) -> None:
    robot = kinfk.load_string(CHAIN_URDF)
    assert robot.free_column_names[:6] == tuple(f"fly.{c}" for c in ("vx", "vy", "vz", "wx", "wy", "wz"))
    rng = np.random.default_rng(SEED + 2)
    point = np.array([0.05, -0.02, 0.1])
    for _ in range(3):
        q = _configuration(robot, rng)
        T_fly, _ = _random_pose(rng)
        u, v, angle = rng.uniform(-1, 1, size=3)
        J = robot.jacobian(
            "tip", q, frame=frame, point=point, floating={"fly": T_fly}, planar={"plane": (u, v, angle)}, free_joints=True
        )
        assert J.shape == (6, robot.dof + 9)
        R_tip = robot.pose("tip", q, floating={"fly": T_fly}, planar={"plane": (u, v, angle)})[:3, :3]
        plane = {"plane": (u, v, angle)}
        to_frame = np.eye(6) if frame == "world" else np.kron(np.eye(2), R_tip.T)
        for k in range(6):  # the floating joint: its child moves by T_fly @ exp(t e_k)
            twist = np.eye(6)[k]
            states = [{"floating": {"fly": T_fly @ _exp(t * twist)}, "planar": plane} for t in (FD_STEP, -FD_STEP, 0.0)]
            expected = to_frame @ _velocity(robot, point, q, states)
            np.testing.assert_allclose(J[:, robot.dof + k], expected, rtol=0, atol=FD_TOL, err_msg=f"fly column {k}")
        # the planar joint: a body-frame unit along e1 (e2) moves (u, v) by (c, s) ((-s, c)) in the
        # plane basis, the puck's axes being the joint's turned by angle; w turns the angle only
        c, s = np.cos(angle), np.sin(angle)
        for k, rate in enumerate(([c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0])):
            states = [
                {"floating": {"fly": T_fly}, "planar": {"plane": np.array([u, v, angle]) + t * np.array(rate)}}
                for t in (FD_STEP, -FD_STEP, 0.0)
            ]
            expected = to_frame @ _velocity(robot, point, q, states)
            np.testing.assert_allclose(J[:, robot.dof + 6 + k], expected, rtol=0, atol=FD_TOL, err_msg=f"plane column {k}")


# --- shape, order, batches --------------------------------------------------------------------------
def test_default_shape_and_dof_columns_unchanged() -> None:
    robot = kinfk.load_string(CHAIN_URDF)
    q = np.array([0.3, -1.1])
    free = {"floating": {"fly": _random_pose(np.random.default_rng(SEED))[0]}, "planar": {"plane": (0.1, 0.2, 0.3)}}
    for frame in FRAMES:
        plain = robot.jacobian("tip", q, frame=frame, **free)
        assert plain.shape == (6, robot.dof)
        full = robot.jacobian("tip", q, frame=frame, free_joints=True, **free)
        assert full.shape == (6, robot.dof + 9)
        np.testing.assert_array_equal(full[:, : robot.dof], plain)
    # a robot with no free joints: no extra columns, no names
    fixed_base = kinfk.load_string(PLANAR_URDF.replace('type="planar"', 'type="fixed"'))
    assert fixed_base.free_column_names == ()
    assert fixed_base.jacobian("tip", [0.2], free_joints=True).shape == (6, 1)


def test_batch_equals_loop_of_singles() -> None:
    robot = kinfk.load_string(CHAIN_URDF)
    rng = np.random.default_rng(SEED + 3)
    qs = np.stack([_configuration(robot, rng) for _ in range(4)])
    Ts = np.stack([_random_pose(rng)[0] for _ in range(4)])
    planar = rng.uniform(-1, 1, size=(4, 3))
    for frame in FRAMES:
        batch = robot.jacobian("tip", qs, frame=frame, floating={"fly": Ts}, planar={"plane": planar}, free_joints=True)
        assert batch.shape == (4, 6, robot.dof + 9)
        for i in range(4):
            single = robot.jacobian(
                "tip", qs[i], frame=frame, floating={"fly": Ts[i]}, planar={"plane": planar[i]}, free_joints=True
            )
            np.testing.assert_allclose(batch[i], single, rtol=0, atol=1e-15)


def test_link_above_the_floating_joint_has_zero_floating_columns() -> None:
    robot = kinfk.load_string(CHAIN_URDF)
    J = robot.jacobian("puck", [0.3, 0.4], floating={"fly": _random_pose(np.random.default_rng(SEED))[0]}, free_joints=True)
    np.testing.assert_array_equal(J[:, robot.dof : robot.dof + 6], 0.0)
    assert np.abs(J[:, robot.dof + 6 :]).max() > 0.5  # the planar joint moves it
