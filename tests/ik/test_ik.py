"""Robot.ik (issue 27 item 1): values held against closed forms and pinocchio, never kinfk alone.

- the planar 2R arm's two closed-form elbow solutions (law of cosines), each found from a seed on
  its side;
- random reachable targets on robots/ur5.urdf, example-robot-data's Panda and TALOS' two hands at
  once: every success re-posed by pinocchio (buildModelFromUrdf) within the tolerance, every q
  within the limits;
- a mimic follower's own limits bounding its leader (a case file of our own), the follower moving
  as multiplier * leader + offset in pinocchio's poses;
- a floating base moved to reach a target out of the arm's reach (free_base), against a pose
  composed by hand;
- unreachable targets (success False, the closest pose, no exception), determinism, bad input.
"""

from __future__ import annotations

import numpy as np
import pytest

import kinfk
from kinfk import transforms

from conftest import ROBOTS, SEED, erd_share, pinocchio_poses

TOL = 1e-5  # the default tolerances, metres and radians
A, B = 1.0, 0.5  # robots/planar_2r.urdf: shoulder -> elbow 1 m, elbow -> tool 0.5 m, both about z
TARGETS = 40  # random targets per robot


def rotation_angle(R1: np.ndarray, R2: np.ndarray) -> float:
    """The angle of R1 R2^T, from its trace (independent of kinfk's rotation_vector)."""
    return float(np.arccos(np.clip((np.trace(R1 @ R2.T) - 1) / 2, -1.0, 1.0)))


def random_targets(robot: kinfk.Robot, link: str, n: int, seed: int = SEED) -> np.ndarray:
    lower, upper = robot.limits
    q = np.random.default_rng(seed).uniform(lower, upper, size=(n, robot.dof))
    return robot.fk(q, links=[link])[link]


def assert_reached_by_pinocchio(
    path, robot: kinfk.Robot, links: list[str], result, targets: dict[str, np.ndarray], orientation: bool = True
) -> None:
    """Every success of ``result`` re-posed by pinocchio reaches its targets within TOL (and their
    orientations unless not ``orientation``)."""
    qs = np.atleast_2d(result.q)
    success = np.atleast_1d(result.success)
    poses = pinocchio_poses(path, robot.joint_names, tuple(links), qs[success])
    for k, row in enumerate(np.flatnonzero(success)):
        for link in links:
            T_target = targets[link].reshape(-1, 4, 4)[row]
            T = poses[k][link]
            assert np.linalg.norm(T[:3, 3] - T_target[:3, 3]) <= TOL * 1.0001, (link, row)
            if orientation:
                assert rotation_angle(T[:3, :3], T_target[:3, :3]) <= TOL * 1.0001 + 1e-7, (link, row)


def assert_within_limits(robot: kinfk.Robot, q: np.ndarray) -> None:
    lower, upper = robot.limits
    assert np.all(q >= lower) and np.all(q <= upper)


# --- closed forms --------------------------------------------------------------------------
@pytest.mark.parametrize("xy", [(0.6, 0.2), (-0.3, 0.5), (0.4, -0.9), (1.2, 0.3)])
def test_planar_2r_finds_both_elbow_solutions_from_seeds_on_either_side(xy: tuple[float, float]) -> None:
    robot = kinfk.load(ROBOTS / "planar_2r.urdf")
    x, y = xy
    elbow = np.arccos((x * x + y * y - A * A - B * B) / (2 * A * B))  # law of cosines
    for sign in (1.0, -1.0):
        q2 = sign * elbow
        q1 = np.arctan2(y, x) - np.arctan2(B * np.sin(q2), A + B * np.cos(q2))
        seed = np.array([q1, q2]) + np.array([0.2, 0.3 * sign])  # near this solution, elbow on its side
        result = robot.ik("tool", _translation([x, y, 0.0]), seed, position_only=True)
        assert result.success
        assert np.allclose(result.q, [q1, q2], atol=1e-5), (result.q, [q1, q2])
        assert result.position_error <= TOL
        assert result.rotation_error == 0.0  # no orientation asked for


def test_planar_2r_full_pose_fixes_the_elbow() -> None:
    """With the orientation asked for too, the heading q1 + q2 is given and the solution unique."""
    robot = kinfk.load(ROBOTS / "planar_2r.urdf")
    q1, q2 = 0.7, -1.1
    x, y = A * np.cos(q1) + B * np.cos(q1 + q2), A * np.sin(q1) + B * np.sin(q1 + q2)
    T = _translation([x, y, 0.0])
    T[:3, :3] = transforms.rot_z(q1 + q2)
    result = robot.ik("tool", T, [-0.5, 0.5])  # seed on the other elbow side
    assert result.success
    assert np.allclose(result.q, [q1, q2], atol=1e-5)


def _translation(xyz: list[float]) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = xyz
    return T


# --- real robots against pinocchio -------------------------------------------------------
ARMS = [
    ("ur5", lambda: ROBOTS / "ur5.urdf", "tool0"),
    ("panda", lambda: erd_share() / "example-robot-data/robots/panda_description/urdf/panda.urdf", "panda_link8"),
]


@pytest.mark.parametrize(("name", "where", "link"), ARMS, ids=[a[0] for a in ARMS])
def test_random_reachable_targets_are_solved_within_limits(name: str, where, link: str) -> None:
    path = where()
    robot = kinfk.load(path)
    Ts = random_targets(robot, link, TARGETS)
    result = robot.ik(link, Ts)
    assert result.q.shape == (TARGETS, robot.dof)
    assert result.success.all(), np.flatnonzero(~result.success)
    assert_within_limits(robot, result.q)
    assert (result.position_error <= TOL).all() and (result.rotation_error <= TOL).all()
    assert_reached_by_pinocchio(path, robot, [link], result, {link: Ts})


def test_one_target_gives_scalars_and_is_deterministic() -> None:
    robot = kinfk.load(ROBOTS / "ur5.urdf")
    T = random_targets(robot, "tool0", 1)[0]
    first, second = robot.ik("tool0", T), robot.ik("tool0", T)
    assert first.q.shape == (robot.dof,) and isinstance(first.success, bool) and isinstance(first.iterations, int)
    assert first.success and np.array_equal(first.q, second.q)
    assert_reached_by_pinocchio(ROBOTS / "ur5.urdf", robot, ["tool0"], first, {"tool0": T})


def test_talos_two_hands_both_reached() -> None:
    path = erd_share() / "example-robot-data/robots/talos_data/robots/talos_reduced.urdf"
    robot = kinfk.load(path)
    hands = ["gripper_left_base_link", "gripper_right_base_link"]
    lower, upper = robot.limits
    rng = np.random.default_rng(SEED)
    mid = (lower + upper) / 2
    q_true = np.clip(mid + rng.uniform(-0.4, 0.4, size=(6, robot.dof)), lower, upper)
    poses = robot.fk(q_true, links=hands)
    targets = {hand: poses[hand] for hand in hands}
    result = robot.ik(targets)
    assert result.success.all(), (result.position_error, result.rotation_error)
    assert_within_limits(robot, result.q)
    assert_reached_by_pinocchio(path, robot, hands, result, targets)


# --- limits and mimic ----------------------------------------------------------------------
MIMIC_URDF = """<robot name="narrowed">
<link name="base"/><link name="a"/><link name="b"/><link name="tip"/>
<joint name="lead" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/>
  <limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
<joint name="follow" type="revolute"><parent link="a"/><child link="b"/><origin xyz="1 0 0"/><axis xyz="0 0 1"/>
  <limit lower="-0.5" upper="0.9" effort="1" velocity="1"/><mimic joint="lead" multiplier="-0.5" offset="0.1"/></joint>
<joint name="tool" type="fixed"><parent link="b"/><child link="tip"/><origin xyz="1 0 0"/></joint>
</robot>
"""


def test_a_mimic_followers_limits_bound_its_leader(tmp_path) -> None:
    """follow = -0.5 lead + 0.1 within [-0.5, 0.9] means lead within [-1.6, 1.2] (by hand); a target
    only lead = 1.8 reaches is out of that range: not solved, and lead stays <= 1.2."""
    path = tmp_path / "narrowed.urdf"
    path.write_text(MIMIC_URDF)
    robot = kinfk.load(path)
    assert robot.joint_names == ("lead",)
    assert np.allclose(robot.ik_limits, ([-1.6], [1.2]), atol=1e-15) and np.array_equal(robot.limits, ([-2.0], [2.0]))

    def tip(lead: float) -> np.ndarray:  # by hand: link a 1 m at angle lead, b at lead + follow
        follow = -0.5 * lead + 0.1
        return _translation([np.cos(lead) + np.cos(lead + follow), np.sin(lead) + np.sin(lead + follow), 0.0])

    reachable = robot.ik("tip", tip(1.0), position_only=True)
    assert reachable.success and np.isclose(reachable.q[0], 1.0, atol=1e-5)
    blocked = robot.ik("tip", tip(1.8), position_only=True)
    assert not blocked.success
    assert -1.6 <= blocked.q[0] <= 1.2 + 1e-12
    follow = -0.5 * blocked.q[0] + 0.1
    assert -0.5 <= follow <= 0.9
    pose = pinocchio_poses(path, robot.joint_names, ("tip",), blocked.q[None])[0]["tip"]
    assert np.allclose(pose[:3, 3], tip(float(blocked.q[0]))[:3, 3], atol=1e-12)  # pinocchio moves the follower so too


def test_a_seed_outside_the_limits_is_refused(tmp_path) -> None:
    path = tmp_path / "narrowed.urdf"
    path.write_text(MIMIC_URDF)
    robot = kinfk.load(path)
    with pytest.raises(kinfk.ConfigurationError, match=r"joint 'lead' at 1.5, outside \[-1.6, 1.2\] \(narrowed by its mimic"):
        robot.ik("tip", np.eye(4), [1.5])
    assert robot.ik("tip", np.eye(4), np.clip([1.5], *robot.ik_limits)).q.shape == (1,)  # what the message advises


# --- free base -------------------------------------------------------------------------------
def test_free_base_moves_the_floating_joint_to_reach_far_away() -> None:
    robot = kinfk.load(ROBOTS / "floating_base.urdf")
    link = robot.link_names[-1]
    T_far = _translation([5.0, -3.0, 2.0])  # far beyond the arm's reach from the base at the origin
    fixed = robot.ik(link, T_far, position_only=True)
    assert not fixed.success and fixed.position_error > 1.0
    moved = robot.ik(link, T_far, position_only=True, free_base=True)
    assert moved.success
    (name,) = robot.floating_joints
    T_world_body = moved.floating[name]
    assert np.allclose(T_world_body[:3, :3].T @ T_world_body[:3, :3], np.eye(3), atol=1e-9)
    # by hand: the floating joint has an identity origin, so T_world_link = T_world_body @ T_body_link
    # with T_body_link the arm's own pose (base at identity)
    T_body_link = robot.fk(moved.q)[link]
    assert np.linalg.norm((T_world_body @ T_body_link)[:3, 3] - T_far[:3, 3]) <= TOL


def test_free_base_without_free_joints_is_refused() -> None:
    robot = kinfk.load(ROBOTS / "ur5.urdf")
    with pytest.raises(kinfk.ArgumentError, match="no floating or planar joint"):
        robot.ik("tool0", np.eye(4), free_base=True)


# --- failures and bad input --------------------------------------------------------------
def test_an_unreachable_target_returns_the_closest_pose() -> None:
    robot = kinfk.load(ROBOTS / "planar_2r.urdf")
    result = robot.ik("tool", _translation([2.5, 0.0, 0.0]), position_only=True, restarts=3)
    assert not result.success
    assert np.isclose(result.position_error, 2.5 - (A + B), atol=1e-6)  # stretched out toward it
    assert np.allclose(np.cos(result.q[1]), 1.0, atol=1e-5)


@pytest.mark.parametrize(
    ("call", "error", "message"),
    [
        (lambda r: r.ik("tool1", np.eye(4)), kinfk.UnknownNameError, "tool0"),
        (lambda r: r.ik("tool0", np.full((4, 4), np.nan)), kinfk.ConfigurationError, "NaN"),
        (lambda r: r.ik("tool0", 2 * np.eye(4)), kinfk.ConfigurationError, "not a rigid transform"),
        (lambda r: r.ik("tool0", np.eye(3)), kinfk.ConfigurationError, r"shape \(3, 3\)"),
        (lambda r: r.ik("tool0"), kinfk.ArgumentError, "no target"),
        (lambda r: r.ik("tool0", np.eye(4), position_tolerance=0), kinfk.ArgumentError, "position_tolerance"),
        (lambda r: r.ik("tool0", np.eye(4), restarts=-1), kinfk.ArgumentError, "restarts"),
        (lambda r: r.ik("tool0", np.eye(4), restarts=1 << 20), kinfk.ArgumentError, "restarts=1048576"),
        (lambda r: r.ik("tool0", np.eye(4), seed=1 << 64), kinfk.ArgumentError, "seed=18446744073709551616"),
        (lambda r: r.ik("tool0", np.eye(4), seed=-1), kinfk.ArgumentError, "seed=-1"),
        (lambda r: r.ik("tool0", np.eye(4), posture_gain=float("nan")), kinfk.ArgumentError, "posture_gain"),
        (lambda r: r.ik("tool0", np.eye(4), [0.0, 0.0]), kinfk.ConfigurationError, "shape|columns|joint"),
        (lambda r: r.ik("tool0", np.eye(4), np.full(6, 9.0)), kinfk.ConfigurationError, "outside"),
        (
            lambda r: r.ik("tool0", np.tile(np.eye(4), (3, 1, 1)), np.zeros((2, 6))),
            kinfk.ConfigurationError,
            "3 targets but 2 seeds",
        ),
        (lambda r: r.ik({"tool0": kinfk.IKTarget(np.eye(4), position_weight=0)}), kinfk.ArgumentError, "position_weight"),
    ],
)
def test_bad_input_is_one_line_kinfk_error(call, error, message: str) -> None:
    robot = kinfk.load(ROBOTS / "ur5.urdf")
    with pytest.raises(error, match=message) as raised:
        call(robot)
    assert "\n" not in str(raised.value)


def test_posture_pulls_a_redundant_arm_toward_the_seed() -> None:
    """Panda, position only (4 redundant joints): with the posture term the solutions lie closer
    to the seed than without, and still reach the targets."""
    path = erd_share() / "example-robot-data/robots/panda_description/urdf/panda.urdf"
    robot = kinfk.load(path)
    Ts = random_targets(robot, "panda_link8", 20)
    lower, upper = robot.limits
    q0 = (lower + upper) / 2
    plain = robot.ik("panda_link8", Ts, q0, position_only=True)
    pulled = robot.ik("panda_link8", Ts, q0, position_only=True, posture_gain=0.5)
    assert plain.success.all() and pulled.success.all()
    assert np.linalg.norm(pulled.q - q0, axis=1).mean() < np.linalg.norm(plain.q - q0, axis=1).mean()
    assert_reached_by_pinocchio(path, robot, ["panda_link8"], pulled, {"panda_link8": Ts}, orientation=False)


def test_joints_off_the_links_path_keep_their_seed() -> None:
    """Baxter's left arm solved for: the right arm's and the head's joints stay at the seed,
    restarts included (one step an attempt toward a target out of reach: the best met is a restart's)."""
    path = erd_share() / "example-robot-data/robots/baxter_description/urdf/baxter.urdf"
    robot = kinfk.load(path)
    lower, upper = robot.limits
    q0 = np.clip(np.zeros(robot.dof), lower, upper)
    far = _translation([0.0, 0.0, -5.0])  # below the robot: a random left-arm draw comes closer than the seed
    result = robot.ik("left_hand_link", far, q0, position_only=True, max_iterations=1, restarts=20)
    assert not result.success and result.iterations >= 21  # one step an attempt, more while still converging
    assert not np.array_equal(result.q, robot.ik("left_hand_link", far, q0, position_only=True, max_iterations=1, restarts=0).q)
    left = np.array([name.startswith("left_") for name in robot.joint_names])
    assert left.any() and np.array_equal(result.q[~left], q0[~left])


@pytest.mark.parametrize("kernel", ["compiled", "numpy"])
def test_the_last_step_of_an_attempt_counts(kernel: str) -> None:
    """A target reached in k steps from the seed is reached with max_iterations=k too (the state
    after an attempt's last step is checked before the attempt ends), on both loops."""
    robot = kinfk.load(ROBOTS / "ur5.urdf", kernel=kernel)
    Ts = random_targets(robot, "tool0", 10)
    free = robot.ik("tool0", Ts, max_iterations=200, restarts=0)
    assert free.success.any()
    for row in np.flatnonzero(free.success):
        k = int(free.iterations[row])
        exact = robot.ik("tool0", Ts[row], max_iterations=k, restarts=0)
        assert exact.success and exact.iterations == k, (row, k)
