"""Robots in other processes: a child forked after a threaded batch, pickling, a spawn pool (issue 11).

Every pool runs with a timeout and is terminated when it expires, so a hung child fails its test
instead of hanging the suite.
"""

from __future__ import annotations

import multiprocessing
import os
import pickle
from collections.abc import Callable, Sequence

import numpy as np
import pytest

import kinfk
from kinfk.poses import Poses
from kinfk.solver import run

from conftest import ROBOTS, SEED

POOL_TIMEOUT = 60  # seconds for a pool's whole map; a hung child fails the test at this point
ROWS = 2 * run.THREADED_FROM  # a batch this long is threaded
FILES = [pytest.param(ROBOTS / name, id=name) for name in ("ur5.urdf", "quadruped.urdf")]

_INHERITED: dict[str, object] = {}  # what a forked child received from its parent (see _inherit)


def configurations(robot: kinfk.Robot, n: int, seed: int = SEED) -> np.ndarray:
    """(n, dof) seeded configurations within the limits (every joint of these robots is limited)."""
    lower, upper = robot.limits
    return np.random.default_rng(seed).uniform(lower, upper, size=(n, robot.dof))


def in_pool(method: str, function: Callable[..., object], args: Sequence[tuple[object, ...]], initargs: tuple = ()) -> list:
    """``function(*a)`` for each ``a`` of ``args`` in a two-process pool of start ``method``."""
    initializer = _inherit if initargs else None
    pool = multiprocessing.get_context(method).Pool(2, initializer, initargs)
    try:
        return pool.starmap_async(function, args).get(timeout=POOL_TIMEOUT)
    finally:
        pool.terminate()  # SIGTERM ends a child even while it waits inside OpenMP
        pool.join()


def _inherit(robot: kinfk.Robot, q: np.ndarray) -> None:
    # Pool initializer. Under fork its arguments reach the child as copied memory, not pickled, so
    # the child computes with the very robot (and kernel) the parent ran its threaded batch with.
    _INHERITED["robot"], _INHERITED["q"] = robot, q


def _inherited_batch() -> np.ndarray:
    robot, q = _INHERITED["robot"], _INHERITED["q"]
    assert isinstance(robot, kinfk.Robot) and isinstance(q, np.ndarray)
    return robot.fk(q).array


def _poses(robot: kinfk.Robot, q: np.ndarray) -> Poses:
    return robot.fk(q)


@pytest.mark.parametrize("path", FILES)
def test_a_child_forked_after_a_threaded_batch_computes_the_same_batch(path) -> None:
    robot = kinfk.load(path, threads=2)  # threads even on a one-core machine
    q = configurations(robot, ROWS)
    assert run.threads_for(ROWS, robot.threads) == 2, "the parent's batch must be a threaded one"
    parent = robot.fk(q).array
    assert run._OpenMPPool.pid == os.getpid()
    children = in_pool("fork", _inherited_batch, [(), ()], initargs=(robot, q))
    assert len(children) == 2
    for child in children:
        assert np.array_equal(child, parent)


@pytest.mark.parametrize("path", FILES)
def test_a_pickled_robot_has_the_same_names_and_poses(path) -> None:
    robot = kinfk.load(path)
    copy = pickle.loads(pickle.dumps(robot))
    assert isinstance(copy, kinfk.Robot) and copy is not robot
    for attribute in ("name", "root", "joint_names", "link_names", "floating_joints"):
        assert getattr(copy, attribute) == getattr(robot, attribute)
    assert [np.array_equal(a, b) for a, b in zip(copy.limits, robot.limits, strict=True)] == [True, True]
    q = configurations(robot, 64)
    assert np.array_equal(copy.fk(q).array, robot.fk(q).array)
    assert np.array_equal(copy.pose(robot.link_names[-1], q[0]), robot.pose(robot.link_names[-1], q[0]))


def test_a_pickled_robot_keeps_its_floating_joints() -> None:
    robot = kinfk.load(ROBOTS / "floating_base.urdf")
    copy = pickle.loads(pickle.dumps(robot))
    T_world_body = np.eye(4)
    T_world_body[:3, 3] = [0.5, -0.25, 1.0]
    q = configurations(robot, 8)
    mine, theirs = (r.fk(q, floating={"base_joint": T_world_body}).array for r in (copy, robot))
    assert copy.floating_joints == ("base_joint",)
    assert np.array_equal(mine, theirs)
    assert np.array_equal(mine[:, copy.link_names.index("body"), :3, 3], np.tile([0.5, -0.25, 1.0], (8, 1)))


@pytest.mark.parametrize("path", FILES)
def test_a_spawn_pool_given_the_robot_returns_the_parents_poses(path) -> None:
    robot = kinfk.load(path)
    qs = [configurations(robot, 32, seed) for seed in (SEED, SEED + 1)]
    children = in_pool("spawn", _poses, [(robot, q) for q in qs])
    assert len(children) == 2
    for child, q in zip(children, qs, strict=True):
        assert isinstance(child, Poses)
        assert tuple(child) == robot.link_names
        assert np.array_equal(child.array, robot.fk(q).array)
