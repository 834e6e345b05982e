"""Robot.jacobian against values from outside kinfk (issue 15).

- pinocchio's computeFrameJacobian (LOCAL_WORLD_ALIGNED = kinfk's "world", LOCAL = "local") on every
  example-robot-data URDF both load, and on the floating-base and unaligned-axis robots in robots/;
- central finite differences of kinfk's own poses (a different code path: the FK kernel, not the
  Jacobian pass);
- the closed form of robots/planar_2r.urdf, derived by hand below;
- the compiled kernel against the NumPy kernel, a batch against a loop of singles (threaded too);
- properties: zero columns off the path, [a; 0] prismatic columns, unit-norm revolute axes, the
  local Jacobian is the world one rotated into the link's axes; and the errors.
"""

from __future__ import annotations

import pathlib
from collections.abc import Iterator
from typing import Literal

import numpy as np
import pytest

import kinfk
from kinfk.solver import choice
from kinfk.solver.run import THREADED_FROM, threads_for

from conftest import KERNELS, ORACLE_TOL, ROBOTS, SEED, erd_id, erd_urdfs, path_joints, pinocchio_q

Frame = Literal["world", "local"]
FRAMES: tuple[Frame, ...] = ("world", "local")
CONFIGS = 3  # seeded random configurations per robot
POINT = np.array([0.05, -0.02, 0.1])  # a tool tip in the link's frame, metres
FD_STEP = 1e-5  # central differences: truncation ~ h^2 |J''| ~ 1e-10, rounding ~ eps / h ~ 1e-11
FD_TOL = 1e-6  # looser than ORACLE_TOL: finite differences of O(1) poses, with FD_STEP's error
KERNEL_TOL = 1e-13  # compiled against NumPy kernel, per entry
needs_compiled = pytest.mark.skipif("compiled" not in KERNELS, reason="installed without the compiled kernel")

# A planar joint on a tilted axis, a floating joint, a revolute elbow and a prismatic slide that
# mimics it (multiplier 0.5, offset 0.1) on a non-principal axis: every free and mimic case at once.
FREE_URDF = """<robot name="free_jacobian">
<link name="ground"/><link name="puck"/><link name="flyer"/><link name="arm"/><link name="slider"/><link name="tip"/>
<joint name="plane" type="planar"><parent link="ground"/><child link="puck"/><origin xyz="1 2 0" rpy="0 0 0.3"/>
  <axis xyz="0.6 0 0.8"/></joint>
<joint name="fly" type="floating"><parent link="puck"/><child link="flyer"/><origin xyz="0 0 0.5"/></joint>
<joint name="elbow" type="revolute"><parent link="flyer"/><child link="arm"/><origin xyz="0.1 0 0" rpy="0.2 -0.4 1"/>
  <axis xyz="0 -1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
<joint name="slide" type="prismatic"><parent link="arm"/><child link="slider"/><origin xyz="0.3 0 0"/><axis xyz="0 0.6 0.8"/>
  <limit lower="-1" upper="1" effort="1" velocity="1"/><mimic joint="elbow" multiplier="0.5" offset="0.1"/></joint>
<joint name="wrist" type="continuous"><parent link="slider"/><child link="tip"/><origin xyz="0 0.2 0" rpy="1 0 0"/>
  <axis xyz="1 0 0"/></joint>
</robot>
"""
# robots/ files pinocchio reads too: a floating base, non-principal revolute and prismatic axes.
LOCAL_FOR_PINOCCHIO = ("floating_base.urdf", "wrist_quat.urdf", "linear_axis.urdf", "ur5.urdf", "quadruped.urdf")


# --- helpers ----------------------------------------------------------------------------------------
def _load(path: pathlib.Path) -> kinfk.Robot:
    try:
        return kinfk.load(path)
    except kinfk.InvalidRobotError:
        pytest.skip("kinfk refuses the file (tests/oracles/test_oracles.py asserts why)")


def _free_robot() -> kinfk.Robot:
    return kinfk.load_string(FREE_URDF)


def _configurations(robot: kinfk.Robot, n: int, seed: int = SEED) -> np.ndarray:
    lower, upper = robot.limits
    lower = np.where(np.isfinite(lower), lower, -np.pi)
    upper = np.where(np.isfinite(upper), upper, np.pi)
    return np.random.default_rng(seed).uniform(lower, upper, size=(n, robot.dof))


def _rotation(rotvec: np.ndarray) -> np.ndarray:
    """exp of the skew matrix of ``rotvec`` (Rodrigues)."""
    angle = float(np.linalg.norm(rotvec))
    K = _skew(rotvec / angle) if angle > 0 else np.zeros((3, 3))
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def _log(R: np.ndarray) -> np.ndarray:
    """The rotation vector of R (angle below pi): vee(log R)."""
    angle = float(np.arccos(np.clip((np.trace(R) - 1) / 2, -1.0, 1.0)))
    factor = 0.5 if angle < 1e-9 else angle / (2 * np.sin(angle))
    return factor * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])


def _skew(w: np.ndarray) -> np.ndarray:
    return np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])


def _free_values(robot: kinfk.Robot, n: int, seed: int) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Seeded ``floating`` (n, 4, 4) and ``planar`` (n, 3) values for every free joint of ``robot``."""
    rng = np.random.default_rng(seed)
    floating = {}
    for name in robot.floating_joints:
        T = np.tile(np.eye(4), (n, 1, 1))
        for k in range(n):
            T[k, :3, :3] = _rotation(rng.uniform(-2, 2, 3))
        T[:, :3, 3] = rng.uniform(-1, 1, (n, 3))
        floating[name] = T
    planar = {name: rng.uniform(-1, 1, (n, 3)) for name in robot.planar_joints}
    return floating, planar


def _row(values: dict[str, np.ndarray], k: int) -> dict[str, np.ndarray]:
    return {name: value[k] for name, value in values.items()}


def _leader(robot: kinfk.Robot, joint: kinfk.Joint) -> tuple[str, float]:
    """The joint of ``joint_names`` that drives ``joint``, and the factor: followers of followers fold.
    A joint whose ``<mimic>`` names no 1-DoF joint is read as an independent one (as urdfdom reads it)."""
    multiplier = 1.0
    while joint.mimic is not None and joint.name not in robot.joint_names:
        multiplier *= joint.mimic.multiplier
        joint = robot.joint(joint.mimic.joint)
    return joint.name, multiplier


def _moving(path: list[kinfk.Joint]) -> list[kinfk.Joint]:
    return [j for j in path if j.type in ("revolute", "continuous", "prismatic")]


def _cases(robot: kinfk.Robot) -> list[tuple[str, np.ndarray | None]]:
    """(link, point) to compare: the deepest link, one half-way along its path, the deepest link
    below a mimic follower (if any), and the deepest link with a point offset."""
    depth = {link: len(_moving(path_joints(robot, link))) for link in robot.link_names}
    deepest = max(robot.link_names, key=lambda link: depth[link])
    moving = _moving(path_joints(robot, deepest))
    links = [deepest, moving[(len(moving) - 1) // 2].child]
    mimicked = [link for link in robot.link_names if any(j.mimic for j in _moving(path_joints(robot, link)))]
    if mimicked:
        links.append(max(mimicked, key=lambda link: depth[link]))
    return [(link, None) for link in dict.fromkeys(links)] + [(deepest, POINT)]


# --- 1. pinocchio ------------------------------------------------------------------------------------
class _Pinocchio:
    """pinocchio's model of a file, read with ``mimic=True``: a follower becomes a JointModelMimic
    with nv = 0 whose motion pinocchio's Jacobian adds, times its multiplier, into its leader's
    column, which is kinfk's convention (we use pinocchio's own mimic support, no summing here)."""

    def __init__(self, path: pathlib.Path, robot: kinfk.Robot) -> None:
        self.pin = pin = pytest.importorskip("pinocchio")
        try:
            self.model = pin.buildModelFromUrdf(str(path), mimic=True)
        except ValueError as error:  # tests/oracles/test_oracles.py asserts which files and why
            pytest.skip(f"pinocchio rejects the file: {str(error).strip().splitlines()[-1]}")
        self.robot = robot
        # pinocchio's v columns of kinfk's joints, by name (a continuous joint has nq = 2, nv = 1);
        # its other velocity coordinates are free joints', which kinfk gives no columns.
        joints = {self.model.names[i]: self.model.joints[i] for i in range(1, self.model.njoints)}
        self.columns = [joints[name].idx_v for name in robot.joint_names]
        assert all(joints[name].nv == 1 for name in robot.joint_names)
        free = {name: joint.nv for name, joint in joints.items() if name not in robot.joint_names and joint.nv}
        assert free == dict.fromkeys(robot.floating_joints, 6), free

    def frame(self, link: str, point: np.ndarray | None) -> int:
        """The id of ``link``'s BODY frame, or of an operational frame added at ``point`` on it."""
        pin, model = self.pin, self.model
        fid = model.getFrameId(link, pin.BODY)
        assert fid < len(model.frames), link
        if point is None:
            return int(fid)
        body = model.frames[fid]
        placement = body.placement * pin.SE3(np.eye(3), point)
        return int(model.addFrame(pin.Frame(f"{link}+point", body.parentJoint, fid, placement, pin.OP_FRAME)))

    def jacobians(self, fids: list[int], q: np.ndarray, floating: dict[str, np.ndarray]) -> dict[tuple[int, Frame], np.ndarray]:
        pin, model = self.pin, self.model
        data = model.createData()  # after frame() added its frames
        qp = pinocchio_q(pin, model, dict(zip(self.robot.joint_names, q, strict=True)))
        for name, T in floating.items():
            joint = model.joints[model.getJointId(name)]
            qp[joint.idx_q : joint.idx_q + 7] = pin.SE3ToXYZQUAT(pin.SE3(T[:3, :3], T[:3, 3]))
        out = {}
        for fid in fids:
            for frame, reference in (("world", pin.LOCAL_WORLD_ALIGNED), ("local", pin.LOCAL)):
                out[fid, frame] = pin.computeFrameJacobian(model, data, qp, fid, reference)[:, self.columns]
        return out


def _compare_with_pinocchio(path: pathlib.Path) -> None:
    robot = _load(path)
    if robot.dof == 0:
        pytest.skip("no joints: pinocchio 4.1's computeFrameJacobian crashes at nv = 0 (see test_a_robot_without_joints)")
    reference = _Pinocchio(path, robot)
    cases = _cases(robot)
    fids = [reference.frame(link, point) for link, point in cases]
    floating, _ = _free_values(robot, CONFIGS, SEED + 15)
    for k, q in enumerate(_configurations(robot, CONFIGS, SEED + 15)):
        expected = reference.jacobians(fids, q, _row(floating, k))
        for (link, point), fid in zip(cases, fids, strict=True):
            # Linear rows grow with the distance from the joint axes: scale the tolerance past 1 m.
            reach = np.abs(robot.pose(link, q, floating=_row(floating, k))[:3, 3]).max()
            atol = ORACLE_TOL * max(1.0, reach + (0.0 if point is None else np.abs(point).max()))
            for frame in FRAMES:
                J = robot.jacobian(link, q, frame=frame, point=point, floating=_row(floating, k))
                np.testing.assert_allclose(J, expected[fid, frame], rtol=0, atol=atol, err_msg=f"{link} {frame} point={point}")


@pytest.mark.parametrize("path", erd_urdfs(), ids=erd_id)
def test_equals_pinocchio_on_every_example_robot(path: pathlib.Path) -> None:
    _compare_with_pinocchio(path)


@pytest.mark.parametrize("name", LOCAL_FOR_PINOCCHIO)
def test_equals_pinocchio_on_our_robots(name: str) -> None:
    _compare_with_pinocchio(ROBOTS / name)


def test_the_cases_reach_mimic_followers_and_cover_the_deep_links() -> None:
    """The pinocchio comparison exercises what it claims: on PR2 one case lies below a mimic follower
    whose leader is on the same path (two contributions in one column)."""
    robot = kinfk.load(next(p for p in erd_urdfs() if erd_id(p) == "pr2_description/urdf/pr2.urdf"))
    cases = _cases(robot)
    assert len(cases) >= 3 and cases[-1][1] is POINT and all(point is None for _, point in cases[:-1])
    below_mimic = [link for link, _ in cases if any(j.mimic for j in path_joints(robot, link))]
    assert below_mimic
    leaders = [_leader(robot, j)[0] for j in _moving(path_joints(robot, below_mimic[0]))]
    assert len(leaders) > len(set(leaders)), "a leader and its follower on one path"


def test_a_robot_without_joints_has_a_six_by_zero_jacobian() -> None:
    robot = kinfk.load_string('<robot name="lone"><link name="only"/></robot>')
    assert robot.jacobian("only", np.zeros(0)).shape == (6, 0)
    assert robot.jacobian("only", np.zeros((4, 0)), frame="local", point=POINT).shape == (4, 6, 0)


# --- 2. finite differences of kinfk's poses -----------------------------------------------------------
def _fd_robots() -> Iterator[tuple[str, kinfk.Robot]]:
    for name in ("planar_2r.urdf", "ur5.urdf", "linear_axis.urdf", "wrist_quat.urdf", "gripper.urdf", "floating_base.urdf"):
        yield name, kinfk.load(ROBOTS / name)
    yield "free_jacobian", _free_robot()
    panda = next(p for p in erd_urdfs() if erd_id(p) == "panda_description/urdf/panda.urdf")
    yield "panda", kinfk.load(panda)


FD_ROBOTS = dict(_fd_robots())


def _finite_differences(
    robot: kinfk.Robot, q: np.ndarray, free: dict[str, dict[str, np.ndarray]], point: np.ndarray
) -> dict[str, np.ndarray]:
    """Every link's J in world axes from central differences of ``robot.fk`` (one batch of 2 dof rows)."""
    steps = np.vstack([q + FD_STEP * np.eye(robot.dof), q - FD_STEP * np.eye(robot.dof)])
    repeated = {
        kind: {name: np.repeat(value[None], len(steps), axis=0) for name, value in values.items()}
        for kind, values in free.items()
    }
    poses = robot.fk(steps, **repeated)
    out = {}
    for link in robot.link_names:
        T = poses[link]
        plus, minus = T[: robot.dof], T[robot.dof :]
        p_plus = plus[:, :3, 3] + plus[:, :3, :3] @ point
        p_minus = minus[:, :3, 3] + minus[:, :3, :3] @ point
        J = np.empty((6, robot.dof))
        J[:3] = ((p_plus - p_minus) / (2 * FD_STEP)).T
        # R(q + h) R(q - h)^T = exp(2h [w]x) with w in root axes: the spatial angular velocity.
        J[3:] = np.array([_log(a[:3, :3] @ b[:3, :3].T) for a, b in zip(plus, minus, strict=True)]).T / (2 * FD_STEP)
        out[link] = J
    return out


@pytest.mark.parametrize("name", list(FD_ROBOTS))
def test_equals_central_differences_of_the_poses(name: str) -> None:
    robot = FD_ROBOTS[name]
    floating, planar = _free_values(robot, CONFIGS, SEED + 2)
    lower, upper = robot.limits
    # Keep q +- h inside the limits (kinfk does not clamp, but a real limit is where a robot stops).
    qs = np.clip(_configurations(robot, CONFIGS, SEED + 2), lower + FD_STEP, upper - FD_STEP)
    for k, q in enumerate(qs):
        free = {"floating": _row(floating, k), "planar": _row(planar, k)}
        for point in (np.zeros(3), POINT):
            expected = _finite_differences(robot, q, free, point)
            for link in robot.link_names:
                J = robot.jacobian(link, q, point=point, **free)
                np.testing.assert_allclose(J, expected[link], rtol=0, atol=FD_TOL, err_msg=f"{link} point={point}")


def test_the_finite_difference_robots_have_prismatic_mimic_and_free_joints() -> None:
    kinds = {j.type for robot in FD_ROBOTS.values() for j in robot.joints}
    assert {"prismatic", "revolute", "continuous", "floating", "planar"} <= kinds
    assert any(j.mimic and j.type == "prismatic" for j in FD_ROBOTS["gripper.urdf"].joints)
    assert any(j.mimic for j in FD_ROBOTS["panda"].joints)


# --- 3. a batch equals a loop of singles ---------------------------------------------------------------
@pytest.mark.parametrize("n", [7, THREADED_FROM + 3], ids=["below-threaded", "threaded"])
@pytest.mark.parametrize("frame", FRAMES)
def test_a_batch_equals_a_loop_of_singles_bit_for_bit(n: int, frame: Frame, kernel: str) -> None:
    robot = _free_robot()
    threaded = 1 if n < THREADED_FROM else robot.threads  # the threaded split where built with OpenMP
    assert threads_for(n, robot.threads) == threaded
    floating, planar = _free_values(robot, n, SEED + 3)
    Q = _configurations(robot, n, SEED + 3)
    point = POINT if frame == "local" else None
    batch = robot.jacobian("tip", Q, frame=frame, point=point, floating=floating, planar=planar)
    assert batch.shape == (n, 6, robot.dof)
    singles = np.array(
        [
            robot.jacobian("tip", q, frame=frame, point=point, floating=_row(floating, k), planar=_row(planar, k))
            for k, q in enumerate(Q)
        ]
    )
    np.testing.assert_array_equal(batch, singles)


# --- 4. the closed form of planar_2r -------------------------------------------------------------------
L1, L2 = 1.0, 0.5  # robots/planar_2r.urdf: elbow origin x = 1.0, tool_joint origin x = 0.5


def _planar_2r_expected(q1: float, q2: float, point: np.ndarray) -> dict[Frame, np.ndarray]:
    """By hand: the point at x = l1 c1 + (l2 + px) c12 - py s12, y = l1 s1 + (l2 + px) s12 + py c12,
    z = pz; both axes are z. In the tool's axes (rotated by q1 + q2) the columns become
    (l1 s2 - py, l1 c2 + l2 + px, 0) and (-py, l2 + px, 0)."""
    px, py, _ = point
    s1, c1, s12, c12 = np.sin(q1), np.cos(q1), np.sin(q1 + q2), np.cos(q1 + q2)
    reach = L2 + px
    world = np.array(
        [
            [-L1 * s1 - reach * s12 - py * c12, -reach * s12 - py * c12],
            [L1 * c1 + reach * c12 - py * s12, reach * c12 - py * s12],
            [0, 0],
            [0, 0],
            [0, 0],
            [1, 1],
        ]
    )
    local = np.array([[L1 * np.sin(q2) - py, -py], [L1 * np.cos(q2) + reach, reach], [0, 0], [0, 0], [0, 0], [1, 1]])
    return {"world": world, "local": local}


def test_planar_2r_matches_its_closed_form(kernel: str) -> None:
    robot = kinfk.load(ROBOTS / "planar_2r.urdf")
    qs = np.vstack([[0.0, 0.0], [np.pi / 2, -np.pi / 2], _configurations(robot, CONFIGS, SEED + 4)])
    for q in qs:
        for point in (np.zeros(3), POINT):
            expected = _planar_2r_expected(q[0], q[1], point)
            for frame in FRAMES:
                J = robot.jacobian("tool", q, frame=frame, point=None if not point.any() else point)
                np.testing.assert_allclose(J, expected[frame], rtol=0, atol=ORACLE_TOL, err_msg=f"q={q} {frame} {point}")
    # At zero the stretched arm: the tip moves along +y at 1.5 m/rad from the shoulder, 0.5 from the elbow.
    np.testing.assert_allclose(robot.jacobian("tool", [0, 0])[:2], [[0, 0], [1.5, 0.5]], rtol=0, atol=ORACLE_TOL)


# --- 5. both kernels -----------------------------------------------------------------------------------
def _on(kernel: str, source: pathlib.Path | str) -> kinfk.Robot:
    return kinfk.load(source, kernel=kernel) if isinstance(source, pathlib.Path) else kinfk.load_string(source, kernel=kernel)


@needs_compiled
@pytest.mark.parametrize(
    "source",
    [
        "panda_description/urdf/panda.urdf",
        "pr2_description/urdf/pr2.urdf",
        "tiago_description/robots/tiago_dual.urdf",
        "floating_base.urdf",
        "gripper.urdf",
        "free_jacobian",
    ],
)
def test_the_numpy_kernel_equals_the_compiled_one(source: str) -> None:
    files = {erd_id(p): p for p in erd_urdfs()}
    where: pathlib.Path | str = files[source] if source in files else FREE_URDF if source == "free_jacobian" else ROBOTS / source
    compiled, numpy = _on("compiled", where), _on("numpy", where)
    assert isinstance(compiled._program.kernel, choice.KERNELS["compiled"])
    assert isinstance(numpy._program.kernel, choice.KERNELS["numpy"])
    floating, planar = _free_values(compiled, 5, SEED + 5)
    Q = _configurations(compiled, 5, SEED + 5)
    for link, point in _cases(compiled):
        for frame in FRAMES:
            args = {"frame": frame, "point": point, "floating": floating, "planar": planar}
            np.testing.assert_allclose(
                numpy.jacobian(link, Q, **args), compiled.jacobian(link, Q, **args), rtol=0, atol=KERNEL_TOL
            )
            one = {**args, "floating": _row(floating, 0), "planar": _row(planar, 0)}
            np.testing.assert_allclose(
                numpy.jacobian(link, Q[0], **one), compiled.jacobian(link, Q[0], **one), rtol=0, atol=KERNEL_TOL
            )


# --- 6. properties -------------------------------------------------------------------------------------
def _property_robots() -> list[pytest.param]:
    params = [pytest.param(ROBOTS / name, id=name) for name in sorted(p.name for p in ROBOTS.glob("*.urdf"))]
    return params + [pytest.param(path, id=erd_id(path)) for path in erd_urdfs()]


@pytest.mark.parametrize("path", _property_robots())
def test_properties_on_every_link(path: pathlib.Path, kernel: str) -> None:
    """For each link: columns of joints off its path are exactly zero, a column driven by one joint
    on the path is [a; 0] (prismatic) or [a x (p - o); a] (revolute) times the folded multiplier,
    and the local J is blockdiag(R^T, R^T) @ the world J."""
    robot = _load(path)
    floating, planar = _free_values(robot, 1, SEED + 6)
    free = {"floating": _row(floating, 0), "planar": _row(planar, 0)}
    q = _configurations(robot, 1, SEED + 6)[0]
    poses = robot.fk(q, **free)
    column = {name: i for i, name in enumerate(robot.joint_names)}
    links = robot.link_names if robot.dof <= 12 else [link for link, _ in _cases(robot)]
    for link in links:
        J = robot.jacobian(link, q, **free)
        drivers: dict[str, list[tuple[kinfk.Joint, float]]] = {}
        for joint in _moving(path_joints(robot, link)):
            leader, multiplier = _leader(robot, joint)
            drivers.setdefault(leader, []).append((joint, multiplier))
        off_path = [column[name] for name in robot.joint_names if name not in drivers]
        assert not J[:, off_path].any(), link
        p = poses[link][:3, 3]
        for leader, [*contributions] in drivers.items():
            if len(contributions) != 1:
                continue  # a leader and a follower on one path: pinocchio checks their sum
            joint, multiplier = contributions[0]
            T_root_joint = poses[joint.child]  # URDF: the child link's frame is the joint frame
            a, o = T_root_joint[:3, :3] @ joint.axis, T_root_joint[:3, 3]
            expected = np.concatenate([a, np.zeros(3)]) if joint.type == "prismatic" else np.concatenate([np.cross(a, p - o), a])
            np.testing.assert_allclose(
                J[:, column[leader]], multiplier * expected, rtol=0, atol=ORACLE_TOL, err_msg=f"{link} {leader}"
            )
            if joint.type != "prismatic":
                assert np.linalg.norm(J[3:, column[leader]]) == pytest.approx(abs(multiplier), abs=ORACLE_TOL)
        R = poses[link][:3, :3]
        rotate = np.kron(np.eye(2), R.T)  # blockdiag(R^T, R^T)
        np.testing.assert_allclose(
            robot.jacobian(link, q, frame="local", **free), rotate @ J, rtol=0, atol=ORACLE_TOL, err_msg=link
        )


@pytest.mark.parametrize("name", ["gripper.urdf", "linear_axis.urdf", "planar_2r.urdf", "floating_base.urdf"])
def test_the_root_link_has_a_zero_jacobian(name: str) -> None:
    robot = kinfk.load(ROBOTS / name)
    Q = _configurations(robot, 2)
    for frame in FRAMES:
        J = robot.jacobian(robot.root, Q, frame=frame, point=POINT)
        assert J.shape == (2, 6, robot.dof) and not J.any()


def test_the_property_robots_have_prismatic_revolute_and_mimic_columns() -> None:
    """The single-driver checks above meet each kind: a plain prismatic column (linear_axis), a
    folded mimic of a mimic alone on its path (gripper's thumb: -0.5 x left_finger_joint's)."""
    gripper = kinfk.load(ROBOTS / "gripper.urdf")
    assert _leader(gripper, gripper.joint("thumb_joint")) == ("left_finger_joint", -0.5)
    J = gripper.jacobian("thumb", np.zeros(gripper.dof))
    np.testing.assert_allclose(
        J[:, gripper.joint_names.index("left_finger_joint")], [-0.5, 0, 0, 0, 0, 0], rtol=0, atol=ORACLE_TOL
    )
    axis = kinfk.load(ROBOTS / "linear_axis.urdf")
    assert {axis.joint(name).type for name in axis.joint_names} >= {"prismatic", "revolute"}


# --- 7. errors -----------------------------------------------------------------------------------------
def test_an_unknown_link_names_close_matches() -> None:
    robot = kinfk.load(ROBOTS / "planar_2r.urdf")
    with pytest.raises(kinfk.UnknownNameError, match="did you mean 'tool'") as info:
        robot.jacobian("tol", [0, 0])
    assert info.value.kind == "link" and info.value.name == "tol"


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        ({"frame": "body"}, "frame='body'"),
        ({"point": [0.1, 0.2]}, "point="),
        ({"point": [[0.1, 0.2, 0.3]] * 2}, "point="),
        ({"point": [0.1, np.nan, 0.3]}, "point="),
        ({"point": "tip"}, "point="),
        ({"point": {"x": 1}}, "point="),
    ],
)
def test_a_bad_frame_or_point_is_an_argument_error(arguments: dict, message: str) -> None:
    robot = kinfk.load(ROBOTS / "planar_2r.urdf")
    with pytest.raises(kinfk.ArgumentError, match=message):
        robot.jacobian("tool", [0, 0], **arguments)


@pytest.mark.parametrize(
    ("q", "message"),
    [
        ([0.0, np.nan], "NaN"),
        ([[0.0, 0.0], [np.inf, 0.0]], r"configuration 1"),
        ([0.0, 0.0, 0.0], r"shape \(3,\)"),
        ([[0.0, 0.0, 0.0]], r"shape \(1, 3\)"),
        (np.zeros((2, 2, 2)), r"shape \(2, 2, 2\)"),
        ({"shoulder": 0.0}, "elbow"),
    ],
)
def test_a_bad_q_is_a_configuration_error(q: object, message: str, kernel: str) -> None:
    robot = kinfk.load(ROBOTS / "planar_2r.urdf")
    with pytest.raises(kinfk.ConfigurationError, match=message):
        robot.jacobian("tool", q)  # type: ignore[arg-type]
