"""robot.ik's compiled loop (kinfk/solver/_kernel.h, kinfk_ik_solve) against its NumPy reference
(kinfk/ik/levenberg.py) and against pinocchio.

Both loops take the same steps, so on every target they agree on success and, where they ran as
many iterations, on q to rounding (1e-9). Every q within the limits, a success re-posed by
pinocchio within the tolerance; the batch over two threads equal to one thread bit for bit, and
the same call twice the same; a process forked after a threaded batch solves on one thread.
Cases: robots/ur5.urdf, example-robot-data's Panda (full pose, position only, the posture pull),
the planar 2R arm (more rows than joints: the normal equations; an unreachable target) and
test_ik.py's mimic case file (a follower's limits bounding its leader).
"""

from __future__ import annotations

import multiprocessing

import numpy as np
import pytest
from test_ik import MIMIC_URDF, TOL, random_targets, rotation_angle

import kinfk
from kinfk.solver import choice

from conftest import ROBOTS, SEED, erd_share, pinocchio_poses

pytestmark = pytest.mark.skipif("compiled" not in choice.KERNELS, reason="kinfk installed without its compiled kernel")

Q_TOLERANCE = 1e-9  # radians: the two loops' q where both ran the same iterations
ITERATIONS_DIFFER = 0.01  # at most this share of targets may take a different number of iterations (rounding flips a test)
PANDA = "example-robot-data/robots/panda_description/urdf/panda.urdf"


def both(path, link: str, target: np.ndarray, **options) -> tuple[kinfk.IKResult, kinfk.IKResult, kinfk.Robot]:
    """(compiled result, NumPy result, the compiled robot) of the same call."""
    compiled = kinfk.load(path, kernel="compiled", threads=1)
    numpy_robot = kinfk.load(path, kernel="numpy")
    return compiled.ik(link, target, **options), numpy_robot.ik(link, target, **options), compiled


def assert_same_steps(a: kinfk.IKResult, b: kinfk.IKResult) -> None:
    success_a, success_b = np.atleast_1d(a.success), np.atleast_1d(b.success)
    assert np.array_equal(success_a, success_b), np.flatnonzero(success_a != success_b)
    same = np.atleast_1d(a.iterations) == np.atleast_1d(b.iterations)
    assert np.mean(~same) <= ITERATIONS_DIFFER, np.flatnonzero(~same)
    rows = same & success_a
    assert np.abs(np.atleast_2d(a.q)[rows] - np.atleast_2d(b.q)[rows]).max(initial=0.0) <= Q_TOLERANCE


def assert_within_limits(robot: kinfk.Robot, q: np.ndarray) -> None:
    lower, upper = robot.limits
    assert np.all(q >= lower) and np.all(q <= upper)


def assert_reached_by_pinocchio(path, robot: kinfk.Robot, link: str, result, Ts: np.ndarray, orientation: bool) -> None:
    success = np.atleast_1d(result.success)
    poses = pinocchio_poses(path, robot.joint_names, (link,), np.atleast_2d(result.q)[success])
    for pose, T_target in zip(poses, Ts.reshape(-1, 4, 4)[success], strict=True):
        assert np.linalg.norm(pose[link][:3, 3] - T_target[:3, 3]) <= TOL * 1.0001
        if orientation:
            assert rotation_angle(pose[link][:3, :3], T_target[:3, :3]) <= TOL * 1.0001 + 1e-7


ARMS = [("ur5", lambda: ROBOTS / "ur5.urdf", "tool0"), ("panda", lambda: erd_share() / PANDA, "panda_link8")]
OPTIONS = [
    ("pose", {}),
    ("position_only", {"position_only": True}),
    ("posture", {"posture_gain": 0.5}),
    ("position_only_posture", {"position_only": True, "posture_gain": 0.5}),
]


@pytest.mark.parametrize(("name", "where", "link"), ARMS, ids=[a[0] for a in ARMS])
@pytest.mark.parametrize(("how", "options"), OPTIONS, ids=[o[0] for o in OPTIONS])
def test_compiled_takes_the_numpy_loops_steps_on_random_targets(name: str, where, link: str, how: str, options: dict) -> None:
    path = where()
    robot = kinfk.load(path)
    Ts = random_targets(robot, link, 120, seed=SEED + 1)
    compiled, reference, robot = both(path, link, Ts, **options)
    assert_same_steps(compiled, reference)
    assert compiled.success.mean() >= 0.99
    assert_within_limits(robot, compiled.q)
    assert_reached_by_pinocchio(path, robot, link, compiled, Ts, orientation="position_only" not in options)


def test_few_restarts_and_iterations_agree_on_failures_too() -> None:
    """With 2 restarts of 1 iteration (extended while the cost keeps falling, to 25 steps at most)
    many Panda targets fail: the best q met, its errors and the iterations still agree (every
    attempt's steps, extensions and draws are the same)."""
    path = erd_share() / PANDA
    Ts = random_targets(kinfk.load(path), "panda_link8", 60, seed=SEED + 2)
    compiled, reference, robot = both(path, "panda_link8", Ts, max_iterations=1, restarts=2)
    assert (~compiled.success).sum() >= 10  # the case exercises failures
    assert_same_steps(compiled, reference)
    assert np.array_equal(compiled.iterations, reference.iterations)
    assert np.allclose(compiled.q, reference.q, atol=Q_TOLERANCE, rtol=0)
    assert np.allclose(compiled.position_error, reference.position_error, atol=1e-12, rtol=1e-9)
    assert np.allclose(compiled.rotation_error, reference.rotation_error, atol=1e-12, rtol=1e-9)
    assert_within_limits(robot, compiled.q)


def test_planar_2r_more_rows_than_joints_and_unreachable() -> None:
    """Position only on the planar 2R arm: 3 error rows, 2 joints (the normal equations). A target
    at 2.5 m, past its 1.5 m reach, is not solved: both stop 1 m short with the arm stretched
    (cos q2 = 1, by hand)."""
    path = ROBOTS / "planar_2r.urdf"
    angles = np.random.default_rng(SEED + 3).uniform(-np.pi, np.pi, size=(40, 2))
    Ts = np.tile(np.eye(4), (41, 1, 1))
    Ts[:40, 0, 3] = np.cos(angles[:, 0]) + 0.5 * np.cos(angles.sum(axis=1))
    Ts[:40, 1, 3] = np.sin(angles[:, 0]) + 0.5 * np.sin(angles.sum(axis=1))
    Ts[40, 0, 3] = 2.5
    compiled, reference, robot = both(path, "tool", Ts, position_only=True)
    assert_same_steps(compiled, reference)
    assert compiled.success[:40].all() and not compiled.success[40]
    assert np.isclose(compiled.position_error[40], 1.0, atol=1e-6) and np.isclose(np.cos(compiled.q[40, 1]), 1.0, atol=1e-5)
    assert np.allclose(compiled.q[40], reference.q[40], atol=Q_TOLERANCE, rtol=0)
    assert_reached_by_pinocchio(path, robot, "tool", compiled, Ts, orientation=False)


def test_mimic_followers_limits_bound_the_leader(tmp_path) -> None:
    """test_ik.py's case: follow = -0.5 lead + 0.1 within [-0.5, 0.9], so lead within [-1.6, 1.2]
    (by hand); tip positions for lead from -1.5 to 1.8, the last ones out of that range."""
    path = tmp_path / "narrowed.urdf"
    path.write_text(MIMIC_URDF)
    lead = np.linspace(-1.5, 1.8, 12)
    follow = -0.5 * lead + 0.1
    Ts = np.tile(np.eye(4), (len(lead), 1, 1))
    Ts[:, 0, 3] = np.cos(lead) + np.cos(lead + follow)
    Ts[:, 1, 3] = np.sin(lead) + np.sin(lead + follow)
    compiled, reference, robot = both(path, "tip", Ts, position_only=True, restarts=5)
    assert_same_steps(compiled, reference)
    assert np.array_equal(compiled.success, lead <= 1.2)
    assert np.all(compiled.q >= -1.6) and np.all(compiled.q <= 1.2 + 1e-12)
    assert np.allclose(compiled.q[compiled.success, 0], lead[compiled.success], atol=1e-5)
    assert_reached_by_pinocchio(path, robot, "tip", compiled, Ts, orientation=False)  # pinocchio moves the follower too


def test_threads_and_repeats_give_the_same_bits() -> None:
    """200 Panda targets (threaded from 64) on two threads, twice, and on one: equal bit for bit."""
    path = erd_share() / PANDA
    one = kinfk.load(path, kernel="compiled", threads=1)
    two = one.with_settings(threads=2)
    Ts = random_targets(one, "panda_link8", 200, seed=SEED + 4)
    a, b, c = one.ik("panda_link8", Ts), two.ik("panda_link8", Ts), two.ik("panda_link8", Ts)
    for result in (b, c):
        assert np.array_equal(a.q, result.q) and np.array_equal(a.success, result.success)
        assert np.array_equal(a.iterations, result.iterations) and np.array_equal(a.position_error, result.position_error)


def test_one_target_alone_is_row_zero_of_a_batch() -> None:
    """Restarts draw from (seed, row, attempt, joint): a target alone solves as row 0 of a batch does."""
    robot = kinfk.load(ROBOTS / "ur5.urdf", kernel="compiled")
    Ts = random_targets(robot, "tool0", 30, seed=SEED + 5)
    batch = robot.ik("tool0", Ts[:1])
    alone = robot.ik("tool0", Ts[0])
    assert np.array_equal(alone.q, batch.q[0]) and alone.iterations == batch.iterations[0]


def test_the_lean_single_target_path_gives_the_general_paths_bits() -> None:
    """A (4, 4) float64 target (kinfk/ik/lean.py) against the same target as nested lists (the
    general path), as row 0 of a batch, and with a (dof,) array seed against a list seed; position
    only too. A seed outside the limits is refused as by the general path."""
    robot = kinfk.load(erd_share() / PANDA, kernel="compiled")
    lower, upper = robot.limits
    Ts = random_targets(robot, "panda_link8", 12, seed=SEED + 7)
    q0 = np.clip(np.random.default_rng(SEED + 7).uniform(lower, upper), lower, upper)
    for T in Ts:
        for options in ({}, {"position_only": True}):
            lean = robot.ik("panda_link8", T, **options)
            general = robot.ik("panda_link8", T.tolist(), **options)
            batch = robot.ik("panda_link8", T[None], **options)
            assert np.array_equal(lean.q, general.q) and np.array_equal(lean.q, batch.q[0])
            assert (lean.success, lean.iterations, lean.position_error) == (
                general.success,
                general.iterations,
                general.position_error,
            )
            seeded, listed = robot.ik("panda_link8", T, q0, **options), robot.ik("panda_link8", T, q0.tolist(), **options)
            assert np.array_equal(seeded.q, listed.q) and seeded.iterations == listed.iterations
    outside = q0.copy()
    outside[0] = upper[0] + 0.1
    with pytest.raises(kinfk.ConfigurationError, match="outside"):
        robot.ik("panda_link8", Ts[0], outside)
    with pytest.raises(kinfk.ConfigurationError, match="not a rigid transform"):
        robot.ik("panda_link8", 2 * np.eye(4))


def _solve_in_child(queue) -> None:  # type: ignore[no-untyped-def]
    path = erd_share() / PANDA
    robot = kinfk.load(path, kernel="compiled", threads=2)
    result = robot.ik("panda_link8", random_targets(robot, "panda_link8", 100, seed=SEED + 6))
    queue.put(int(result.success.sum()))


def test_a_process_forked_after_a_threaded_batch_still_solves() -> None:
    """GNU OpenMP's pool does not survive fork(): the child runs the plain loop (run.py's guard)."""
    robot = kinfk.load(erd_share() / PANDA, kernel="compiled", threads=2)
    robot.ik("panda_link8", random_targets(robot, "panda_link8", 100, seed=SEED + 6))  # threads start here
    context = multiprocessing.get_context("fork")
    queue = context.Queue()
    child = context.Process(target=_solve_in_child, args=(queue,))
    child.start()
    child.join(timeout=120)  # a bound against a hang, not a timing
    if child.is_alive():
        child.kill()
        pytest.fail("the forked child hung in its IK batch")
    assert queue.get(timeout=5) >= 99


def test_a_plain_call_with_a_seed_outside_the_box_is_refused_as_the_general_path_refuses() -> None:
    """The lean path hands the seed to the kernel, which refuses one outside the box (or NaN)
    before solving; the call then takes the general path, whose one-line error names the joint."""
    robot = kinfk.load(ROBOTS / "ur5.urdf", kernel="compiled")
    T = robot.fk(np.zeros(6))["tool0"]
    for value, message in ((7.0, "outside"), (np.nan, "NaN")):
        q0 = np.zeros(6)
        q0[2] = value
        with pytest.raises(kinfk.ConfigurationError, match=message):
            robot.ik("tool0", T, q0)
    assert robot.ik("tool0", T, np.zeros(6)).iterations == 0
