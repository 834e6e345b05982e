"""Properties every forward-kinematics result must have, over every robot we ship plus three
example-robot-data robots: panda, talos_reduced, and romeo (22 mimic finger joints, most of them on
another branch than their leader, and non-principal axes).

Configurations are seeded random ones within ``robot.limits`` (infinite bounds replaced by +-pi),
plus near-zero and near-+-pi ones clipped to the limits; hypothesis adds more for planar_2r and ur5.
The reference computations here (products of origins, Rodrigues, inverses) are written in the test,
never taken from kinfk. Every property is checked on each kernel (compiled and NumPy, the
``kernel`` fixture of conftest.py).
"""

from __future__ import annotations

import functools
import math
import pathlib

import numpy as np
import pytest
from hypothesis import HealthCheck, given, seed, settings
from hypothesis import strategies as st

import kinfk

from conftest import ORACLE_TOL, ROBOTS, SEED, erd_share, path_joints

SCALE_TOL = 1e-12  # relative: entries must agree to SCALE_TOL * (1 + largest magnitude involved)
N_RANDOM = 8
SHIFTS = (-0.3, 0.2, 0.7)  # the three t of the prismatic linearity check (metres)

ERD_ROBOTS = ("panda_description/urdf/panda.urdf", "talos_data/robots/talos_reduced.urdf", "romeo_description/urdf/romeo.urdf")
LOCAL_FILES = sorted(ROBOTS.glob("*.urdf"))
FILES = [pytest.param(path, id=path.name) for path in LOCAL_FILES] + [
    pytest.param(rel, id=pathlib.Path(rel).name) for rel in ERD_ROBOTS
]
ROTATIONAL = ("revolute", "continuous")
# robots in robots/ with a prismatic joint (a text scan at collection: no kinfk involved)
PRISMATIC_FILES = [pytest.param(p, id=p.name) for p in LOCAL_FILES if 'type="prismatic"' in p.read_text()]


@functools.cache
def load(path: pathlib.Path | str, kernel: str) -> kinfk.Robot:
    """The robot, its program on ``kernel`` (the test's, which the ``kernel`` fixture has set)."""
    if isinstance(path, str):
        path = erd_share() / "example-robot-data" / "robots" / path
    robot = kinfk.load(path)
    assert robot.kernel == kernel
    return robot


# --- references written here ---------------------------------------------------------------------
def homogeneous(R: np.ndarray | None = None, p: np.ndarray | None = None) -> np.ndarray:
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    if p is not None:
        T[:3, 3] = p
    return T


def rodrigues(axis: np.ndarray, angle: float) -> np.ndarray:
    x, y, z = axis
    K = np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]], dtype=float)
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * (K @ K)


def random_rigid(rng: np.random.Generator) -> np.ndarray:
    """Uniform random rotation (from a normalised Gaussian quaternion) and a translation in a 4 m box."""
    quat_wxyz = rng.normal(size=4)
    w, x, y, z = quat_wxyz / np.linalg.norm(quat_wxyz)
    R = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )
    return homogeneous(R, rng.uniform(-2, 2, size=3))


def assert_close(actual: np.ndarray, expected: np.ndarray) -> None:
    scale = 1.0 + max(np.abs(actual).max(), np.abs(expected).max())
    np.testing.assert_allclose(actual, expected, rtol=0, atol=SCALE_TOL * scale)


def zero_angle(robot: kinfk.Robot, joint: kinfk.Joint) -> float:
    """A joint's value at q = 0: 0 for an independent joint, m * value(leader) + o for a mimic."""
    if joint.mimic is None or joint.type == "fixed":
        return 0.0
    return joint.mimic.multiplier * zero_angle(robot, robot.joint(joint.mimic.joint)) + joint.mimic.offset


def motion(joint: kinfk.Joint, value: float) -> np.ndarray:
    if joint.type in ROTATIONAL:
        return homogeneous(R=rodrigues(joint.axis, value))
    if joint.type == "prismatic":
        return homogeneous(p=value * joint.axis)
    return np.eye(4)


def followers(robot: kinfk.Robot, leader: str) -> dict[str, float]:
    return {name: of.multiplier for name, of in robot.model.mimic_of.items() if of.joint == leader}


def configurations(robot: kinfk.Robot) -> np.ndarray:
    """(N, dof): seeded random within limits, then near 0 and near +-pi, clipped to the limits."""
    lower, upper = robot.limits
    lower = np.where(np.isfinite(lower), lower, -np.pi)
    upper = np.where(np.isfinite(upper), upper, np.pi)
    rng = np.random.default_rng(SEED)
    special = [0.0, 1e-12, -1e-12, np.pi - 1e-9, -np.pi + 1e-9, np.pi, -np.pi]
    rows = [rng.uniform(lower, upper, size=(N_RANDOM, robot.dof))]
    rows += [np.full((1, robot.dof), v) for v in special] + [rng.choice(special, size=(4, robot.dof))]
    return np.clip(np.vstack(rows), lower, upper)


def assert_rigid(Ts: np.ndarray) -> None:
    R = Ts[..., :3, :3]
    np.testing.assert_allclose(np.swapaxes(R, -1, -2) @ R, np.broadcast_to(np.eye(3), R.shape), rtol=0, atol=ORACLE_TOL)
    np.testing.assert_allclose(np.linalg.det(R), 1.0, rtol=0, atol=ORACLE_TOL)
    np.testing.assert_array_equal(Ts[..., 3, :], np.broadcast_to([0.0, 0.0, 0.0, 1.0], Ts[..., 3, :].shape))


# --- properties over every robot -----------------------------------------------------------------
@pytest.mark.parametrize("path", FILES)
def test_every_pose_is_a_rigid_transform(path, kernel: str) -> None:
    robot = load(path, kernel)
    Ts = robot.fk(configurations(robot))
    assert set(Ts) == set(robot.link_names)
    for T in Ts.values():
        assert_rigid(T)


@pytest.mark.parametrize("path", FILES)
def test_zero_configuration_is_the_product_of_origins(path, kernel: str) -> None:
    robot = load(path, kernel)
    Ts = robot.fk(np.zeros(robot.dof))
    np.testing.assert_array_equal(Ts[robot.root], np.eye(4))
    for link in robot.link_names:
        expected = np.eye(4)
        for joint in path_joints(robot, link):
            expected = expected @ joint.origin @ motion(joint, zero_angle(robot, joint))
        assert_close(Ts[link], expected)


@pytest.mark.parametrize("path", FILES)
def test_rotational_joints_have_period_two_pi(path, kernel: str) -> None:
    robot = load(path, kernel)
    # A shift of 2 pi on a leader is a shift of 2 pi m on its followers: periodic only for integer m.
    periodic = [
        i
        for i, name in enumerate(robot.joint_names)
        if robot.joint(name).type in ROTATIONAL
        and all(robot.joint(f).type in ROTATIONAL and float(m).is_integer() for f, m in followers(robot, name).items())
    ]
    if not periodic:
        pytest.skip("no rotational joint without non-integer or prismatic followers")
    Q = configurations(robot)
    before = robot.fk(Q)
    for i in periodic:
        after = robot.fk(Q + 2 * np.pi * np.eye(robot.dof)[i])
        for link in robot.link_names:
            assert_close(after[link], before[link])


@pytest.mark.parametrize("path", PRISMATIC_FILES)
def test_prismatic_motion_is_linear_along_the_axis(path, kernel: str) -> None:
    robot = load(path, kernel)
    prismatic = [j for j in robot.joints if j.type == "prismatic"]
    assert prismatic
    q = configurations(robot)[0]
    checked = []
    for joint in prismatic:
        mimic = robot.model.mimic_of.get(joint.name)
        leader, m = (mimic.joint, mimic.multiplier) if mimic else (joint.name, 1.0)
        upstream = {j.name for j in path_joints(robot, joint.parent)}
        if leader in upstream or upstream & set(followers(robot, leader)):
            continue  # the parent frame itself moves with the leader: not a straight line
        checked.append(joint.name)
        e = np.eye(robot.dof)[robot.joint_names.index(leader)]
        T_root_parent = robot.pose(joint.parent, q)
        direction = T_root_parent[:3, :3] @ joint.origin[:3, :3] @ joint.axis  # the axis in root coordinates
        p0 = robot.pose(joint.child, q)[:3, 3]
        for t in SHIFTS:
            T = robot.pose(joint.child, q + t * e)
            assert_close(T[:3, 3], p0 + t * m * direction)
            np.testing.assert_array_equal(robot.pose(joint.parent, q + t * e), T_root_parent)
    assert checked, "every prismatic joint was skipped"


@pytest.mark.parametrize("path", FILES)
def test_batch_equals_a_loop_of_single_calls(path, kernel: str) -> None:
    robot = load(path, kernel)
    Q = configurations(robot)
    batch = robot.fk(Q)
    for n, q in enumerate(Q):
        single = robot.fk(q)
        for link in robot.link_names:
            assert single[link].shape == (4, 4)
            np.testing.assert_array_equal(batch[link][n], single[link])


@pytest.mark.parametrize("path", FILES)
def test_a_mapping_equals_the_array_in_joint_names_order(path, kernel: str) -> None:
    robot = load(path, kernel)
    Q = configurations(robot)
    by_name = dict(zip(robot.joint_names, Q.T, strict=True))
    from_mapping, from_array = robot.fk(by_name), robot.fk(Q)
    for link in robot.link_names:
        np.testing.assert_array_equal(from_mapping[link], from_array[link])


@pytest.mark.parametrize("path", FILES)
def test_pose_equals_the_fk_entry(path, kernel: str) -> None:
    robot = load(path, kernel)
    Q = configurations(robot)
    Ts = robot.fk(Q)
    for link in robot.link_names:
        np.testing.assert_array_equal(robot.pose(link, Q), Ts[link])
        np.testing.assert_array_equal(robot.pose(link, Q[0]), Ts[link][0])


@pytest.mark.parametrize("path", FILES)
def test_transform_is_the_inverse_of_one_pose_times_the_other(path, kernel: str) -> None:
    robot = load(path, kernel)
    rng = np.random.default_rng(SEED)
    for q in configurations(robot)[:6]:
        Ts = robot.fk(q)
        for a, b in rng.choice(robot.link_names, size=(10, 2)):
            assert_close(robot.transform(a, b, q), np.linalg.inv(Ts[a]) @ Ts[b])


@pytest.mark.parametrize("path", FILES)
def test_transforms_compose(path, kernel: str) -> None:
    robot = load(path, kernel)
    rng = np.random.default_rng(SEED)
    for q in configurations(robot)[:6]:
        for a, b, c in rng.choice(robot.link_names, size=(10, 3)):
            assert_close(robot.transform(a, b, q) @ robot.transform(b, c, q), robot.transform(a, c, q))
            np.testing.assert_allclose(robot.transform(a, a, q), np.eye(4), rtol=0, atol=ORACLE_TOL)


# --- the floating base ---------------------------------------------------------------------------
def test_relative_poses_do_not_change_when_the_floating_base_moves(kernel: str) -> None:
    robot = load(ROBOTS / "floating_base.urdf", kernel)
    rng = np.random.default_rng(SEED)
    bodies = [link for link in robot.link_names if link != robot.root]
    bases = [random_rigid(rng) for _ in range(10)] + [homogeneous(rodrigues(np.array([1.0, 0, 0]), np.pi), [0, 0, 1])]
    for q in configurations(robot):
        still = robot.fk(q)
        for T_world_body in bases:
            moved = robot.fk(q, floating={"base_joint": T_world_body})
            np.testing.assert_array_equal(moved["body"], T_world_body)  # the base joint's origin is identity
            for a in bodies:
                assert_close(moved[a], T_world_body @ still[a])
                for b in bodies:
                    assert_close(np.linalg.inv(moved[a]) @ moved[b], np.linalg.inv(still[a]) @ still[b])


def test_a_batch_of_floating_bases_equals_one_at_a_time(kernel: str) -> None:
    robot = load(ROBOTS / "floating_base.urdf", kernel)
    rng = np.random.default_rng(SEED)
    Q = configurations(robot)
    bases = np.array([random_rigid(rng) for _ in Q])
    batch = robot.fk(Q, floating={"base_joint": bases})
    for n in range(len(Q)):
        single = robot.fk(Q[n], floating={"base_joint": bases[n]})
        for link in robot.link_names:
            np.testing.assert_array_equal(batch[link][n], single[link])


# --- hypothesis ----------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["planar_2r.urdf", "ur5.urdf"])
@seed(SEED)
# the kernel fixture sets KINFK_KERNEL once for every example, as intended
@settings(max_examples=50, deadline=None, database=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_random_configurations_hypothesis(name: str, kernel: str, data: st.DataObject) -> None:
    robot = load(ROBOTS / name, kernel)
    lower, upper = robot.limits
    q = np.array(
        [
            data.draw(st.floats(float(lo), float(hi), allow_nan=False), label=j)
            for j, lo, hi in zip(robot.joint_names, lower, upper, strict=True)
        ]
    )
    Ts = robot.fk(q)
    tip = robot.link_names[-1]
    for link in robot.link_names:
        assert_rigid(Ts[link])
        np.testing.assert_array_equal(robot.pose(link, q), Ts[link])
        assert_close(robot.transform(robot.root, link, q) @ robot.transform(link, tip, q), Ts[tip])
    for i in range(robot.dof):
        shifted = robot.fk(q - 2 * np.pi * np.eye(robot.dof)[i])
        assert_close(shifted[tip], Ts[tip])
