"""A robot's own solver settings (issue 24 item 3): ``kernel=`` and ``threads=`` given to
``kinfk.load`` / ``Robot`` / ``with_settings``, their defaults (KINFK_KERNEL, this machine's
cores), kept when a robot pickles, and two robots of one process never sharing them.

Which kernel object a program holds and which thread count reaches the kernel's ``solve`` are
read directly (a recording stand-in for the kernel); the kernels' values are tested against each
other in tests/solver/test_kernels.py and against yourdfpy and pinocchio in tests/oracles/test_oracles.py.
"""

from __future__ import annotations

import dataclasses
import os
import pickle
from typing import Any

import numpy as np
import pytest

import kinfk
from kinfk.solver import choice, run

from conftest import KERNELS, ROBOTS

needs_compiled = pytest.mark.skipif("compiled" not in KERNELS, reason="installed without the compiled kernel")
UR5 = ROBOTS / "ur5.urdf"


class Recording:
    """A kernel's stand-in that records the threads each batch is given, then solves with the real one."""

    def __init__(self, kernel: Any) -> None:
        self.kernel, self.threads = kernel, []

    def solve(self, q: np.ndarray, free: np.ndarray, out: np.ndarray, threads: int) -> int:
        self.threads.append(threads)
        return int(self.kernel.solve(q, free, out, 1))


def recording(robot: kinfk.Robot) -> Recording:
    """Put a :class:`Recording` in front of ``robot``'s all-link program (white box: Robot._program)."""
    recorder = Recording(robot._program.kernel)
    robot._program = dataclasses.replace(robot._program, kernel=recorder)
    return recorder


@needs_compiled
@pytest.mark.parametrize("kernel", ["compiled", "numpy"])
def test_a_robot_runs_the_kernel_it_was_given_whatever_the_environment(kernel: str, monkeypatch: pytest.MonkeyPatch) -> None:
    other = "numpy" if kernel == "compiled" else "compiled"
    monkeypatch.setenv("KINFK_KERNEL", other)
    robot = kinfk.load(UR5, kernel=kernel)
    assert robot.kernel == kernel and kinfk.load(UR5).kernel == other
    selection = robot._selection(("wrist_1_link",))[0]  # a program compiled later, for a selection of links
    assert isinstance(robot._program.kernel, choice.KERNELS[kernel]) and isinstance(selection.kernel, choice.KERNELS[kernel])


def test_the_defaults_are_kinfk_kernel_else_the_best_installed_and_the_machines_cores(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("KINFK_KERNEL", raising=False)
    robot = kinfk.load_string('<robot name="r"><link name="a"/></robot>')
    assert robot.kernel == ("compiled" if "compiled" in KERNELS else "numpy")
    assert robot.threads == min(os.cpu_count() or 1, 8)
    monkeypatch.setenv("KINFK_KERNEL", "numpy")
    assert kinfk.load(UR5).kernel == "numpy"  # read when a robot is built, not when kinfk is imported


def test_two_robots_of_one_model_run_on_their_own_threads() -> None:
    one, four = kinfk.load(UR5, threads=1), kinfk.load(UR5, threads=4)
    recorders = recording(one), recording(four)
    q = np.zeros((run.THREADED_FROM, one.dof))
    for _ in range(2):  # interleaved: neither setting leaks into the other robot
        np.testing.assert_array_equal(one.fk(q).array, four.fk(q).array)
    assert [r.threads for r in recorders] == [[1, 1], [4, 4]]
    one.fk(q[:7])
    assert recorders[0].threads[-1] == 1  # a small batch runs on one thread whatever the setting
    assert run.threads_for(7, 4) == 1


def test_with_settings_gives_a_new_robot_and_leaves_this_one_alone() -> None:
    robot = kinfk.load(UR5, threads=3)
    fewer = robot.with_settings(threads=1)
    assert (fewer.threads, robot.threads) == (1, 3) and fewer.kernel == robot.kernel
    assert fewer._program is robot._program  # the same kernel: the compiled programs are shared
    numpy = robot.with_settings(kernel="numpy")
    assert (numpy.kernel, numpy.threads) == ("numpy", 3)
    assert isinstance(numpy._program.kernel, choice.KERNELS["numpy"])
    assert type(robot.with_settings()) is kinfk.Robot and robot.with_settings().threads == 3
    recorder = recording(fewer)
    fewer.fk(np.zeros((run.THREADED_FROM, robot.dof)))
    assert recorder.threads == [1]


@pytest.mark.parametrize(
    ("settings", "message"),
    [
        ({"kernel": "fast"}, "kernel='fast': expected 'compiled', 'numpy' or None"),
        ({"kernel": ""}, "kernel='': expected 'compiled', 'numpy' or None"),
        ({"threads": 0}, "threads=0; expected a positive integer"),
        ({"threads": -2}, "threads=-2; expected a positive integer"),
        ({"threads": True}, "threads=True; expected a positive integer"),
        ({"threads": 2.0}, "threads=2.0; expected a positive integer"),
    ],
)
def test_a_bad_setting_is_an_argument_error_naming_it(settings: dict[str, Any], message: str) -> None:
    with pytest.raises(kinfk.ArgumentError, match=message):
        kinfk.load(UR5, **settings)
    with pytest.raises(kinfk.ArgumentError, match=message):
        kinfk.load(ROBOTS / "planar_2r.urdf").with_settings(**settings)


def test_an_unusable_kinfk_kernel_is_a_configuration_error_only_for_the_default(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("KINFK_KERNEL", "fast")
    with pytest.raises(kinfk.ConfigurationError, match="KINFK_KERNEL='fast': expected 'compiled' or 'numpy'"):
        kinfk.load(UR5)
    assert kinfk.load(UR5, kernel="numpy").kernel == "numpy"  # an explicit setting does not read it


def test_a_pickled_robot_keeps_the_settings_it_was_given(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("KINFK_KERNEL", raising=False)
    given = kinfk.load(UR5, kernel="numpy", threads=3)
    copy = pickle.loads(pickle.dumps(given))
    assert (copy.kernel, copy.threads) == ("numpy", 3)
    assert pickle.loads(pickle.dumps(given.with_settings(threads=5))).threads == 5
    default = kinfk.load(UR5)
    monkeypatch.setenv("KINFK_KERNEL", "numpy")  # where it is unpickled: a default is chosen there
    assert pickle.loads(pickle.dumps(default)).kernel == "numpy"
    assert pickle.loads(pickle.dumps(default)).threads == min(os.cpu_count() or 1, 8)
