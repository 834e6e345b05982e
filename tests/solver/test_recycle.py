"""Fresh batch results in memory an earlier result released (kinfk/solver/recycle.py, issue 28).

A result of at least ``MIN_BYTES`` is a view of a block its robot keeps: a later call reuses the
block once nothing views the result, and never while anything does (an array, a Poses, a
memoryview). Expected values: the closed form of robots/planar_2r.urdf derived by hand in
tests/solver/test_jacobian.py (imported from there), and the same call into a NaN-filled ``out=``
(the values must not depend on what the memory held before).
"""

from __future__ import annotations

import multiprocessing
import os
import threading
import weakref
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
import pytest
from test_jacobian import L1, L2, _planar_2r_expected

import kinfk
from kinfk.solver.recycle import MAX_BLOCKS, MAX_BYTES, MIN_BYTES, Recycler

from conftest import ORACLE_TOL, ROBOTS, SEED

if TYPE_CHECKING:
    from multiprocessing.synchronize import Event

N = 20_000  # configurations: every result of planar_2r (fk 10 MB, the tool's pose 2.6 MB, J 1.9 MB) over MIN_BYTES
MB = 1 << 20


def _robot() -> tuple[kinfk.Robot, np.ndarray, np.ndarray]:
    robot = kinfk.load(ROBOTS / "planar_2r.urdf")
    rng = np.random.default_rng(SEED)
    return robot, rng.uniform(-np.pi, np.pi, size=(N, robot.dof)), rng.uniform(-np.pi, np.pi, size=(N, robot.dof))


# Each fresh result through the public call, as the array the kernel wrote.
CALLS: dict[str, Callable[[kinfk.Robot, np.ndarray], np.ndarray]] = {
    "fk": lambda robot, q: robot.fk(q).array,
    "fk links=": lambda robot, q: robot.fk(q, links=["tool", "link1"]).array,
    "pose": lambda robot, q: robot.pose("tool", q),
    "jacobian": lambda robot, q: robot.jacobian("tool", q),
    "jacobian local": lambda robot, q: robot.jacobian("tool", q, frame="local"),
}


def _into_nan(call: str, robot: kinfk.Robot, q: np.ndarray) -> np.ndarray:
    """The same values written into a NaN-filled ``out=`` (fk's columns for pose and links=)."""
    if call.startswith("jacobian"):
        out = np.full((len(q), 6, robot.dof), np.nan)
        return robot.jacobian("tool", q, frame="local" if call.endswith("local") else "world", out=out)
    poses = robot.fk(q, out=np.full((len(q), len(robot.link_names), 4, 4), np.nan))
    return {"fk": poses.array, "fk links=": np.stack([poses["tool"], poses["link1"]], axis=1), "pose": poses["tool"]}[call]


def _block(array: np.ndarray) -> weakref.ref[np.ndarray]:
    """The block a result views (a weak reference: holding the block would keep it in use)."""
    assert isinstance(array.base, np.ndarray) and array.base.ndim == 1 and array.base.flags.owndata, array.base
    return weakref.ref(array.base)


def _expected_tool(q: np.ndarray) -> np.ndarray:
    """T_root_tool (n, 4, 4) by hand: both axes z, the tool at l1 c1 + l2 c12 turned by q1 + q2."""
    q12 = q[:, 0] + q[:, 1]
    T = np.zeros((len(q), 4, 4))
    T[:, 0, 0], T[:, 0, 1], T[:, 1, 0], T[:, 1, 1] = np.cos(q12), -np.sin(q12), np.sin(q12), np.cos(q12)
    T[:, 0, 3] = L1 * np.cos(q[:, 0]) + L2 * np.cos(q12)
    T[:, 1, 3] = L1 * np.sin(q[:, 0]) + L2 * np.sin(q12)
    T[:, 2, 2] = T[:, 3, 3] = 1.0
    return T


# --- a result still alive is never written ------------------------------------------------------
@pytest.mark.parametrize("call", CALLS)
def test_a_later_call_never_writes_into_a_result_still_alive(kernel: str, call: str) -> None:
    robot, q1, q2 = _robot()
    first = CALLS[call](robot, q1)
    kept = first.copy()
    second = CALLS[call](robot, q2)
    assert not np.shares_memory(first, second)
    assert np.array_equal(first, kept) and not np.array_equal(first, second)


@pytest.mark.parametrize(
    "holder",
    [
        lambda poses: poses["tool"],  # a Poses item: a strided view
        lambda poses: poses.array[::3, 1:],  # a view of a view
        lambda poses: memoryview(poses.array),
        lambda poses: poses,  # the Poses itself
        lambda poses: np.frombuffer(memoryview(poses.array).cast("B"), dtype=np.float64),  # through the buffer protocol
    ],
    ids=["item", "view", "memoryview", "poses", "frombuffer"],
)
def test_anything_derived_from_a_result_keeps_its_memory(holder: Callable[[kinfk.Poses], object]) -> None:
    robot, q1, q2 = _robot()
    poses = robot.fk(q1)
    block = _block(poses.array)
    held = holder(poses)
    kept = np.array(held.array if isinstance(held, kinfk.Poses) else held, copy=True)
    del poses
    later = robot.fk(q2).array  # the same size: the block would be reused if it were free
    assert later.base is not block()
    viewed = np.asarray(held.array if isinstance(held, kinfk.Poses) else held)
    assert not np.shares_memory(viewed, later) and np.array_equal(viewed, kept)


# --- a released result's memory is reused, with the values of a fresh array -----------------------
@pytest.mark.parametrize("call", CALLS)
def test_the_next_call_of_the_same_size_reuses_a_released_result(kernel: str, call: str) -> None:
    robot, q1, q2 = _robot()
    first = CALLS[call](robot, q1)
    block = _block(first)
    first[...] = np.nan  # whatever the memory held must not show through
    del first
    second = CALLS[call](robot, q2)
    assert second.base is block(), "written into the released result's block"
    assert np.array_equal(second, _into_nan(call, robot, q2)), "bit for bit the values of out="
    rows = slice(0, 50)
    if call.startswith("jacobian"):
        frame = "local" if call.endswith("local") else "world"
        expected = [_planar_2r_expected(a, b, np.zeros(3))[frame] for a, b in q2[rows]]
        np.testing.assert_allclose(second[rows], expected, rtol=0, atol=ORACLE_TOL)
    else:
        tool = second if call == "pose" else second[:, 0 if call == "fk links=" else 3]
        np.testing.assert_allclose(tool[rows], _expected_tool(q2[rows]), rtol=0, atol=ORACLE_TOL)


def test_a_loop_rebinding_its_result_alternates_two_blocks() -> None:
    robot, q1, q2 = _robot()
    Ts = robot.fk(q1).array
    blocks = {id(Ts.base)}
    for q in (q2, q1, q2, q1):
        previous = Ts.base
        Ts = robot.fk(q).array  # the last result is still bound while this one is computed
        assert Ts.base is not previous
        blocks.add(id(Ts.base))
        del previous
    assert len(blocks) == 2


def test_small_results_are_plain_arrays() -> None:
    robot, q1, _ = _robot()
    small = robot.fk(q1[: MIN_BYTES // (len(robot.link_names) * 128) - 1]).array
    assert small.base is None and small.flags.owndata


# --- threads ---------------------------------------------------------------------------------------
def test_threads_calling_one_robot_each_get_their_own_result(kernel: str) -> None:
    robot, q1, _ = _robot()
    threads, rounds = 8, 12
    qs = [np.roll(q1, t, axis=0) + 0.01 * t for t in range(threads)]
    expected = [robot.fk(q, out=np.empty((N, len(robot.link_names), 4, 4))).array for q in qs]
    start = threading.Barrier(threads)
    wrong: list[tuple[int, int]] = []
    from_blocks: list[bool] = []

    def work(t: int) -> None:
        start.wait()
        last = None
        for r in range(rounds):
            Ts = robot.fk(qs[t]).array
            from_blocks.append(Ts.base is not None)
            if not np.array_equal(Ts, expected[t]) or (last is not None and not np.array_equal(last, expected[t])):
                wrong.append((t, r))
            last = Ts if r % 2 else None  # every other round, hold the last result through the next call

    workers = [threading.Thread(target=work, args=(t,)) for t in range(threads)]
    for worker in workers:
        worker.start()
    for worker in workers:
        worker.join(timeout=120)
    assert not any(worker.is_alive() for worker in workers)
    assert wrong == [] and len(from_blocks) == threads * rounds
    assert any(from_blocks), "some results were views of the robot's blocks"


def test_threads_never_share_a_block() -> None:
    recycler, threads = Recycler(max_blocks=3, max_bytes=16 * MB, min_bytes=MB), 8
    start, clash = threading.Barrier(threads), []

    def work(t: int) -> None:
        start.wait()
        for _ in range(200):
            a = recycler.empty((MB // 8,))
            a[:] = t
            os.sched_yield()
            if not (a == t).all():
                clash.append(t)
            del a

    workers = [threading.Thread(target=work, args=(t,)) for t in range(threads)]
    for worker in workers:
        worker.start()
    for worker in workers:
        worker.join(timeout=120)
    assert not any(worker.is_alive() for worker in workers) and clash == []
    assert 0 < recycler.held_bytes <= 3 * MB


def _claim_in_child(recycler: Recycler, done: Event) -> None:
    recycler.empty((MB // 8,))
    done.set()


def test_a_fork_while_a_claim_holds_the_lock_does_not_hang_the_child() -> None:
    recycler = Recycler(min_bytes=MB)
    recycler.empty((MB // 8,))  # this process's lock exists
    context = multiprocessing.get_context("fork")
    done = context.Event()
    with recycler._locks[os.getpid()]:  # another thread mid-claim as the process forks
        child = context.Process(target=_claim_in_child, args=(recycler, done))
        child.start()
        child.join(timeout=60)
    hung = child.is_alive()
    if hung:
        child.kill()
    assert not hung and done.is_set() and child.exitcode == 0


# --- what is kept ----------------------------------------------------------------------------------
def test_the_byte_cap_and_the_block_count_hold() -> None:
    recycler = Recycler(max_blocks=2, max_bytes=6 * MB, min_bytes=MB)
    a = recycler.empty((4 * MB // 8,))
    assert recycler.held_bytes == 4 * MB
    b = recycler.empty((3 * MB // 8,))  # no room beside a, in use: a plain array
    assert recycler.held_bytes == 4 * MB and b.base is None and not np.shares_memory(a, b)
    c = recycler.empty((2 * MB // 8,))
    assert recycler.held_bytes == 6 * MB
    d = recycler.empty((MB // 8,))  # two blocks kept, both in use
    assert recycler.held_bytes == 6 * MB and d.base is None
    huge = recycler.empty((7 * MB // 8,))  # over the cap: never kept
    assert huge.base is None and recycler.held_bytes == 6 * MB
    del a, b, c, d, huge
    e = recycler.empty((3 * MB // 8,))  # a's block is free and at most twice the request: reused, nothing new
    assert recycler.held_bytes == 6 * MB and e.base is not None and e.base.nbytes == 4 * MB
    f = recycler.empty((3 * MB // 8,))  # c's free block is too small, and dropping it makes no room (4 + 3 > 6)
    assert recycler.held_bytes == 6 * MB and f.base is None
    del e
    g = recycler.empty((2 * MB // 8,))  # c's block again
    assert g.base is not None and g.base.nbytes == 2 * MB
    h = recycler.empty((5 * MB // 8,))  # without a's free 4 MB, 2 + 5 MB is still over 6: a plain array, a kept
    assert h.base is None and recycler.held_bytes == 6 * MB
    del f, h
    i = recycler.empty((MB // 8,))  # a's block is free, but 4 MB is over twice 1 MB: dropped for a 1 MB block
    assert i.base is not None and i.base.nbytes == MB and recycler.held_bytes == 3 * MB


def test_a_small_request_never_takes_a_block_over_twice_its_size() -> None:
    recycler = Recycler(max_blocks=2, max_bytes=16 * MB, min_bytes=MB)
    recycler.empty((8 * MB // 8,))  # kept, then free
    small = recycler.empty((3 * MB // 8,))
    assert small.base is not None and small.base.nbytes == 3 * MB, "a new block: the free one is over twice the request"
    tiny = recycler.empty((MB // 8 - 1,))
    assert tiny.base is None and recycler.held_bytes == 11 * MB


def test_freed_blocks_of_sizes_no_longer_asked_for_are_dropped() -> None:
    recycler = Recycler(max_blocks=2, max_bytes=64 * MB, min_bytes=MB)
    for size in (16, 7, 3, 1):  # each released before the next, each under half the last: the two latest stay
        recycler.empty((size * MB // 8,))
    assert recycler.held_bytes == 4 * MB


def test_the_robot_documents_its_limits() -> None:
    doc = " ".join((kinfk.Robot.__doc__ or "").split())
    assert f"at most {MAX_BLOCKS} blocks, {MAX_BYTES >> 30} GiB together" in doc
    assert f"at least {MIN_BYTES >> 20} MB" in doc
