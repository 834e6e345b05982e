"""How fast is kinfk's forward kinematics? Measured side by side with pinocchio, yourdfpy and urchin.

One process, example-robot-data's Panda and Talos (talos_reduced), every number the best of
several repeats with ``time.perf_counter``, printed as microseconds per configuration; then the
ratios issues 6, 15 and 28 state their targets in, each marked PASS or FAIL under its issue:

- kinfk batched (N = 10^5 random configurations within limits, seeded): all links (a new array,
  and ``out=`` a preallocated one), and one link (the tip: its path only) as ``robot.pose(tip, Q)``
  and as ``robot.fk(Q, links=[tip])``; kinfk single-configuration in a loop: ``robot.fk(q)``,
  ``robot.pose(tip, q)``;
- kinfk's Jacobian of the tip, ``robot.jacobian(tip, Q)`` batched and ``robot.jacobian(tip, q)``
  in a loop ((6, dof) each, frame="world");
- all of those on the kernel kinfk picks (the compiled one where built), then on the NumPy kernel
  (what an install without a C compiler runs), with their ratios to the compiled kernel and pinocchio;
- pinocchio in a Python loop (q vectors built beforehand, continuous joints as (cos, sin)):
  ``forwardKinematics`` + ``updateFramePlacements`` (all links), ``forwardKinematics`` +
  ``updateFramePlacement`` (the tip), ``forwardKinematics`` alone (joint placements only, less
  work than any kinfk row: shown, not a target's denominator), and
  ``computeFrameJacobian(model, data, q, tip, LOCAL_WORLD_ALIGNED)``;
- write rates, GB/s of the output array: kinfk's batched all-link ``fk(Q, out=buffer)``
  (``buffer.nbytes`` / its time) next to ``np.copyto(buffer, src)`` and ``buffer.fill(0.0)`` on
  the same buffer (numpy's copy and fill run on one thread, the compiled kernel's large batches on
  its OpenMP threads);
- yourdfpy: ``update_cfg(q)`` then ``get_transform(link, base)`` for every link (few configurations: slow);
- urchin (if installed): ``link_fk_batch``;
- load time of each (best of LOAD_REPEATS, in rounds: every loader once a round, garbage
  collection off as timeit does), and kinfk's and pinocchio's again each right after a
  ``gc.collect()`` (caches cold; no target);
- whole processes, wall time (best of REPEATS, in rounds): ``python -c "import kinfk"`` and
  ``python -m kinfk pose PANDA --link panda_hand`` next to ``python -c "import numpy"`` and
  pinocchio's ``python -c "import pinocchio as pin; m = pin.buildModelFromUrdf(PANDA); d =
  m.createData(); pin.forwardKinematics(m, d, pin.neutral(m)); pin.updateFramePlacements(m, d)"``;
- ``kinfk check`` over the description packages of scripts/bench_check.py's CHECK_PACKAGES (each
  at its listed version: example-robot-data as installed, the others unpacked under
  KINFK_BENCH_PACKAGES, default /tmp/real23/pkgs; a package missing or at another version is an
  n/a row): ``kinfk check --no-config --format json FOLDER`` as one process, its wall time, files
  checked and findings by severity (its exit 1 on an error is a finding, not a failed row); next
  to it pinocchio's ``buildModelFromUrdf`` over the same folder's .urdf files in one process (the
  process, and its loop alone) and Debian's ``check_urdf`` on each of them as a process (where
  installed): neither reads xacro, so their file counts are the .urdf files only; seconds and
  files/s, best of SLOW_REPEATS, no target (issue 28 sets none);
- with ``--big``: a 10^7-configuration one-link batch streamed through ``kinfk pose --configs``,
  its wall time and peak resident memory (``/usr/bin/time -f %M``).

Issue 15's targets: single-configuration ``robot.fk(q)`` within 1.2x the time of pinocchio's
forwardKinematics + updateFramePlacements (the same work: every link's pose); ``kinfk.load`` within
1.5x of ``pin.buildModelFromUrdf``; on Panda, batched one-link poses (the faster of ``pose`` and
``fk(links=)``) and batched Jacobians at least 10x faster per configuration than pinocchio's
loops; and batched all-link fk "near the memory bandwidth of writing the output", read here as a
write rate at least 50% of ``np.copyto``'s on the same buffer.

Before timing, kinfk and pinocchio (and yourdfpy, urchin) must agree on one configuration, poses
and the tip's Jacobian, so the table compares equal work. The kinfk measured is this working
tree's (``import kinfk`` and ``python -m kinfk`` with the repository first on the path), not a
copy installed in site-packages.
Environment variables are left as they are (see OPENBLAS_CORETYPE in the printed header).

    python scripts/bench.py                  # a few minutes
    python scripts/bench.py --big            # adds the streamed 10^7 batch (+30 s or more, 2 GB of temporary files)
    python scripts/bench.py --json bench.json
    python scripts/bench.py --dask           # only: 10^8 Panda rows Parquet to Parquet, one process vs Dask (minutes, ~9 GB)
"""

from __future__ import annotations

import argparse
import compileall
import dataclasses
import functools
import gc
import importlib.metadata
import json
import logging
import operator
import os
import pathlib
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterable, Mapping
from typing import Any

REPO = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

import numpy as np  # noqa: E402
import pinocchio as pin  # noqa: E402
from bench_check import CHECK_PACKAGES, bench_packages, erd_robots, report_packages  # noqa: E402  (scripts/, first on the path)
from bench_jacobian import (  # noqa: E402
    JAC_BATCH,
    JAC_SINGLE,
    NP_JAC_BATCH,
    NP_JAC_SINGLE,
    PIN_JAC,
    pinocchio_columns,
    pinocchio_jacobian,
)
from bench_jacobian import agreement as jacobian_agreement  # noqa: E402

import kinfk  # noqa: E402
from kinfk import solver  # noqa: E402

SEED = 20261213
N_BATCH = 100_000  # kinfk batched
N_SINGLE = 2_000  # kinfk and pinocchio single-configuration loops
N_NUMPY_SINGLE = 200  # the NumPy kernel's single-configuration loop: hundreds of µs each
N_YOURDFPY = 50  # yourdfpy takes milliseconds per configuration
N_URCHIN = 10_000  # urchin's batch takes tens of microseconds per configuration
N_BIG = 10_000_000  # --big: streamed one-link batch
REPEATS = 5  # best of, for quick measurements
SLOW_REPEATS = 3  # best of, for batches and yourdfpy
# best of, for loads (a millisecond each): in rounds, each loader once a round, as per_config's rows
LOAD_REPEATS = 15
AGREE_TOL = 1e-12  # max abs difference of any matrix entry, as in tests/conftest.py

ROBOTS = {  # name -> (path under example-robot-data/robots, tip link for the one-link measurements)
    # panda_hand, as in issue 6's `kinfk pose` (9 joints deep; its fingers and panda_hand_tcp are one joint deeper)
    "Panda": ("panda_description/urdf/panda.urdf", "panda_hand"),
    # the first of Talos's deepest links (14 joints deep, through the left arm and gripper)
    "Talos": ("talos_data/robots/talos_reduced.urdf", "gripper_left_fingertip_1_link"),
}
# Row names, as printed.
BATCH_ALL, BATCH_ONE = "kinfk batched, all links", "kinfk batched, one link"
BATCH_SELECT = "kinfk batched, one link, fk(links=)"
# The same batch written into a preallocated array (fk(Q, out=buffer)): what a loop over chunks
# does, and the fair match for pinocchio's loop, which also writes into memory it owns.
BATCH_OUT = "kinfk batched, all links, out="
SINGLE_ALL, SINGLE_ONE = "kinfk single, all links", "kinfk single, one link"
NP_BATCH_ALL, NP_BATCH_OUT = "kinfk numpy batched, all links", "kinfk numpy batched, all links, out="
NP_BATCH_ONE, NP_SINGLE_ALL = "kinfk numpy batched, one link", "kinfk numpy single, all links"
NP_SINGLE_ONE = "kinfk numpy single, one link"
PIN_ALL, PIN_ONE = "pinocchio loop, all links", "pinocchio loop, one link"
PIN_JOINTS = "pinocchio loop, forwardKinematics only"
YDF_ALL, YDF_ONE = "yourdfpy loop, all links", "yourdfpy loop, one link"
URCHIN_ALL, URCHIN_ONE = "urchin batched, all links", "urchin batched, one link"
LOAD_KINFK, LOAD_PIN = "kinfk.load", "pin.buildModelFromUrdf"
LOAD_KINFK_COLD, LOAD_PIN_COLD = "kinfk.load, each after gc.collect()", "pin.buildModelFromUrdf, after gc.collect()"
LOAD_YDF, LOAD_URCHIN = "yourdfpy URDF.load (no meshes)", "urchin URDF.load (lazy meshes)"
POSE_CMD, NUMPY_CMD = "kinfk pose PANDA --link panda_hand", 'python -c "import numpy"'
IMPORT_CMD, PIN_CMD = 'python -c "import kinfk"', "pinocchio: build PANDA, fk + frames"
# PIN_CMD's process: what `kinfk pose PANDA --link panda_hand` does, in pinocchio (PANDA: the file's path).
PIN_PROCESS_SCRIPT = (
    "import pinocchio as pin; m = pin.buildModelFromUrdf({path!r}); d = m.createData();"
    " pin.forwardKinematics(m, d, pin.neutral(m)); pin.updateFramePlacements(m, d)"
)
# Write rates (GB/s of the output array of the batched all-link fk, N_BATCH configurations).
RATE_KINFK, RATE_NUMPY = "kinfk fk(Q, out=buffer)", "kinfk numpy fk(Q, out=buffer)"
RATE_COPYTO, RATE_FILL = "np.copyto(buffer, src)", "buffer.fill(0.0)"
# Targets: (issue, label, numerator row, denominator row, op, bound per robot or for every robot, unit);
# ratio = numerator / denominator; a tuple of rows stands for the fastest of them (least µs).
Rows = str | tuple[str, ...]
TARGETS: tuple[tuple[int, str, Rows, Rows, str, float | dict[str, float], str], ...] = (
    (6, "batched all-link (out=) vs pinocchio loop", PIN_ALL, BATCH_OUT, ">=", {"Panda": 3.0, "Talos": 2.0}, "x faster"),
    (6, "batched one-link vs batched all-link", BATCH_ALL, BATCH_ONE, ">", 1.0, "x faster"),
    (6, "single-config kinfk vs pinocchio", SINGLE_ALL, PIN_ALL, "<=", 5.0, "x slower"),
    (6, "single-config kinfk vs yourdfpy", YDF_ALL, SINGLE_ALL, ">=", 30.0, "x faster"),
    (6, "load kinfk vs yourdfpy", LOAD_KINFK, LOAD_YDF, "<=", 1.0, "x the time"),
    (6, "kinfk pose process vs import numpy", POSE_CMD, NUMPY_CMD, "<=", {"Panda": 1.5}, "x the time"),
    # pinocchio's forwardKinematics + updateFramePlacements: every link's pose, as robot.fk(q) returns.
    (15, "single-config fk(q) vs pinocchio fk + frames", SINGLE_ALL, PIN_ALL, "<=", 1.2, "x the time"),
    (15, "kinfk.load vs pin.buildModelFromUrdf", LOAD_KINFK, LOAD_PIN, "<=", 1.5, "x the time"),
    (15, "batched one-link vs pinocchio loop", PIN_ONE, (BATCH_ONE, BATCH_SELECT), ">=", {"Panda": 10.0}, "x faster"),
    (15, "batched jacobian vs pinocchio loop", PIN_JAC, JAC_BATCH, ">=", {"Panda": 10.0}, "x faster"),
    # "Near the memory bandwidth of writing the output", read as at least half of numpy's copy rate.
    (15, "batched all-link (out=) write rate vs np.copyto", RATE_KINFK, RATE_COPYTO, ">=", 0.5, "x the rate"),
    # Issue 28's, on every robot (its load target is issue 15's row): batched Jacobians and one-link
    # poses 10x faster per configuration than pinocchio's loop, all links into a fresh array (no
    # out=) 3x, and a single fk(q) at most pinocchio's forwardKinematics + updateFramePlacements.
    (28, "batched jacobian vs pinocchio loop", PIN_JAC, JAC_BATCH, ">=", 10.0, "x faster"),
    (28, "batched one-link vs pinocchio loop", PIN_ONE, (BATCH_ONE, BATCH_SELECT), ">=", 10.0, "x faster"),
    (28, "batched all-link, fresh array, vs pinocchio loop", PIN_ALL, BATCH_ALL, ">=", 3.0, "x faster"),
    (28, "single-config fk(q) vs pinocchio fk + frames", SINGLE_ALL, PIN_ALL, "<=", 1.0, "x the time"),
)


# The NumPy kernel next to the compiled one and the contenders: (label, numerator row, denominator row, unit).
NUMPY_RATIOS = (
    ("numpy batched all-link (out=) vs compiled", NP_BATCH_OUT, BATCH_OUT, "x the time"),
    ("numpy batched one-link vs compiled", NP_BATCH_ONE, BATCH_ONE, "x the time"),
    ("numpy single-config vs compiled", NP_SINGLE_ALL, SINGLE_ALL, "x the time"),
    ("numpy batched all-link (out=) vs pinocchio loop", NP_BATCH_OUT, PIN_ALL, "x the time"),
    ("numpy single-config vs pinocchio", NP_SINGLE_ALL, PIN_ALL, "x the time"),
    ("numpy single-config vs yourdfpy", NP_SINGLE_ALL, YDF_ALL, "x the time"),
    ("numpy batched jacobian vs compiled", NP_JAC_BATCH, JAC_BATCH, "x the time"),
    ("numpy single jacobian vs compiled", NP_JAC_SINGLE, JAC_SINGLE, "x the time"),
    ("numpy batched jacobian vs pinocchio loop", NP_JAC_BATCH, PIN_JAC, "x the time"),
    ("numpy write rate vs np.copyto", RATE_NUMPY, RATE_COPYTO, "x the rate"),
)
BIG_PEAK_MB = 1000.0  # --big: peak resident memory under 1 GB (MB of 10^6 bytes; /usr/bin/time %M reports KiB)
OPS = {">=": operator.ge, "<=": operator.le, ">": operator.gt, "<": operator.lt}

Value = float | str  # a measurement, or "n/a: why"


# --- timing -----------------------------------------------------------------------------------
def best_of(fn: Callable[[], object], repeats: int) -> list[float]:
    """Wall times in seconds of ``repeats`` calls of ``fn``, garbage collection off (as timeit does)."""
    times = []
    for _ in range(repeats):
        gc.collect()
        gc.disable()
        try:
            start = time.perf_counter()
            fn()
            times.append(time.perf_counter() - start)
        finally:
            gc.enable()
    return times


@dataclasses.dataclass
class Results:
    """Everything measured, as written by --json. Tables map row -> robot -> value."""

    machine: dict[str, Any]
    agreement: dict[str, dict[str, float]] = dataclasses.field(default_factory=dict)  # library -> robot -> max abs diff
    us_per_config: dict[str, dict[str, Value]] = dataclasses.field(default_factory=dict)
    configs: dict[str, int] = dataclasses.field(default_factory=dict)  # row -> configurations per repeat
    load_ms: dict[str, dict[str, Value]] = dataclasses.field(default_factory=dict)
    process_s: dict[str, dict[str, Value]] = dataclasses.field(default_factory=dict)
    write_gb_per_s: dict[str, dict[str, Value]] = dataclasses.field(default_factory=dict)
    output_mb: dict[str, float] = dataclasses.field(default_factory=dict)  # robot -> the batched all-link output array
    big: dict[str, Any] = dataclasses.field(default_factory=dict)
    # distribution -> its version, folder and `kinfk check` / pinocchio / check_urdf rows (scripts/bench_check.py)
    check_packages: dict[str, dict[str, Any]] = dataclasses.field(default_factory=dict)
    targets: list[dict[str, Any]] = dataclasses.field(default_factory=list)
    numpy_ratios: list[dict[str, Any]] = dataclasses.field(default_factory=list)
    raw_s: dict[str, list[float]] = dataclasses.field(default_factory=dict)  # every repeat, for the curious

    def per_config(self, robot: str, rows: Mapping[str, tuple[Callable[[], object], int, int]], why: str | None = None) -> None:
        """Time each row's ``(fn, configurations, repeats)``; or mark every row n/a with ``why``.

        In rounds, each row once a round (while its repeats last): the rows a ratio compares, kinfk's
        and pinocchio's, then see the same stretches of a shared machine's load, not minutes apart."""
        times: dict[str, list[float]] = {}
        for row, (_, n, _) in rows.items():
            self.configs[row] = n
            if why is not None:
                self.us_per_config.setdefault(row, {})[robot] = f"n/a: {why}"
        for round_ in range(max((repeats for _, _, repeats in rows.values()), default=0) if why is None else 0):
            for row, (fn, _, repeats) in rows.items():
                if round_ < repeats:
                    times.setdefault(row, []).extend(best_of(fn, 1))
        for row, row_times in times.items():
            self.us_per_config.setdefault(row, {})[robot] = min(row_times) / rows[row][1] * 1e6
            self.raw_s[f"{row} / {robot}"] = row_times

    def value(self, row: str, robot: str) -> Value | None:
        for table in (self.us_per_config, self.load_ms, self.process_s, self.write_gb_per_s):
            if row in table:
                return table[row].get(robot)
        return None


# --- the libraries ----------------------------------------------------------------------------
def random_configs(robot: kinfk.Robot, n: int, seed: int) -> np.ndarray:
    """(n, dof) uniform within limits; continuous joints in [-pi, pi]."""
    lower, upper = robot.limits
    lower = np.where(np.isfinite(lower), lower, -np.pi)
    upper = np.where(np.isfinite(upper), upper, np.pi)
    return np.random.default_rng(seed).uniform(lower, upper, size=(n, robot.dof))


def pinocchio_q(model: Any, values: dict[str, float]) -> np.ndarray:
    """pinocchio's q from joint values (as tests/oracles/test_oracles.py): continuous joints take (cos, sin)."""
    q = pin.neutral(model)
    for jid in range(1, model.njoints):
        name, joint = model.names[jid], model.joints[jid]
        if name not in values:
            assert joint.nq in (0, 4, 7) or "Mimic" in joint.shortname(), name
            continue
        if joint.nq == 1:
            q[joint.idx_q] = values[name]
        else:
            assert joint.nq == 2, name
            q[joint.idx_q : joint.idx_q + 2] = np.cos(values[name]), np.sin(values[name])
    return q


def load_yourdfpy(path: pathlib.Path) -> Any:
    import yourdfpy

    logging.getLogger("yourdfpy").setLevel(logging.ERROR)
    return yourdfpy.URDF.load(str(path), load_meshes=False, load_collision_meshes=False, build_scene_graph=True)


def load_urchin(path: pathlib.Path) -> Any:
    import urchin

    return urchin.URDF.load(str(path), lazy_load_meshes=True)


def load_on(kernel: str, path: pathlib.Path, tip: str) -> kinfk.Robot:
    """The robot with its programs (every link, and the tip's path) on ``kernel``."""
    robot = kinfk.load(path, kernel=kernel)
    robot.pose(tip, np.zeros((1, robot.dof)))  # compiles the tip's program now
    return robot


def reason(err: BaseException) -> str:
    return f"{type(err).__name__}: {err}".splitlines()[0][:80]


def max_diff(poses: Iterable[tuple[str, np.ndarray]], reference: Callable[[str], np.ndarray]) -> float:
    """Max abs difference of any entry between each (link, T) and ``reference(link)``."""
    return max(float(np.abs(T - reference(link)).max()) for link, T in poses)


# --- measurements -----------------------------------------------------------------------------
def bench_robot(name: str, path: pathlib.Path, tip: str, res: Results) -> bool:
    """Agreement check, then every per-configuration and load timing for one robot. False if they disagree."""
    robot = kinfk.load(path)
    links = robot.link_names
    qs_batch = random_configs(robot, N_BATCH, SEED)
    qs_single = list(qs_batch[:N_SINGLE])
    by_child = {j.child: j.parent for j in robot.joints}
    depth, link = 0, tip
    while link in by_child:
        depth, link = depth + 1, by_child[link]
    print(f"\n{name}: {path.relative_to(erd_robots())}: {len(links)} links, {robot.dof} dof; tip {tip} ({depth} joints deep)")

    model = pin.buildModelFromUrdf(str(path), mimic=True)
    data = model.createData()
    frames = {link: model.getFrameId(link, pin.BODY) for link in links}
    assert all(f < len(model.frames) for f in frames.values()), "pinocchio lacks a link frame"
    pin_qs = [pinocchio_q(model, dict(zip(robot.joint_names, q, strict=True))) for q in qs_single]

    # Equal work: every link's pose agrees at one configuration, through each kinfk call timed below
    # (a single q and row 0 of a batch, all links and the tip alone).
    pin.forwardKinematics(model, data, pin_qs[0])
    pin.updateFramePlacements(model, data)
    T_single = robot.fk(qs_single[0])
    poses = [*T_single.items(), *((link, Ts[0]) for link, Ts in robot.fk(qs_batch[:1000]).items())]
    poses += [(tip, robot.pose(tip, qs_single[0])), (tip, robot.pose(tip, qs_batch[:1000])[0])]
    diff = max_diff(poses, lambda link: data.oMf[frames[link]].homogeneous)
    res.agreement.setdefault("pinocchio", {})[name] = diff
    print(f"  agreement at one configuration, max |kinfk - pinocchio| over {len(links)} links: {diff:.1e}")
    if not diff < AGREE_TOL:
        print(f"  MISMATCH (> {AGREE_TOL:g}): the timings would compare different work; stopping")
        return False

    ydf: Any = None  # the contenders, or why each is n/a
    urdf_u: Any = None
    ydf_why: str | None = None
    urchin_why: str | None = None
    try:
        ydf = load_yourdfpy(path)
        ydf.update_cfg(qs_single[0])
        res.agreement.setdefault("yourdfpy", {})[name] = diff = max_diff(
            T_single.items(), lambda k: ydf.get_transform(k, ydf.base_link)
        )
        print(f"  max |kinfk - yourdfpy|: {diff:.1e}")
    except Exception as err:  # an optional contender: report why and go on
        ydf, ydf_why = None, reason(err)
    try:
        urdf_u = load_urchin(path)
        fk_u = urdf_u.link_fk_batch(cfgs={j: qs_batch[:1, i] for i, j in enumerate(robot.joint_names)}, use_names=True)
        res.agreement.setdefault("urchin", {})[name] = diff = max_diff(T_single.items(), lambda k: fk_u[k][0])
        print(f"  max |kinfk - urchin|: {diff:.1e}")
    except Exception as err:  # an optional contender (often not installed): report why and go on
        urdf_u, urchin_why = None, "not installed (pip install urchin)" if isinstance(err, ImportError) else reason(err)

    def loop(step: Callable[[Any], object], qs: list[np.ndarray]) -> Callable[[], None]:
        def run() -> None:
            for q in qs:
                step(q)

        return run

    def pin_all(q: np.ndarray) -> None:
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)

    def pin_one(q: np.ndarray) -> None:
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacement(model, data, frames[tip])

    def ydf_all(q: np.ndarray) -> None:
        ydf.update_cfg(q)
        for link in links:
            ydf.get_transform(link, ydf.base_link)

    def ydf_one(q: np.ndarray) -> None:
        ydf.update_cfg(q)
        ydf.get_transform(tip, ydf.base_link)

    robot_np = load_on("numpy", path, tip)
    poses_np = [*robot_np.fk(qs_single[0]).items(), *((link, Ts[0]) for link, Ts in robot_np.fk(qs_batch[:1000]).items())]
    poses_np += [(tip, robot_np.pose(tip, qs_single[0])), (tip, robot_np.pose(tip, qs_batch[:1000])[0])]
    res.agreement.setdefault("kinfk numpy kernel vs pinocchio", {})[name] = diff = max_diff(
        poses_np, lambda link: data.oMf[frames[link]].homogeneous
    )
    same = float(np.abs(robot_np.fk(qs_batch[:1000]).array - robot.fk(qs_batch[:1000]).array).max())
    res.agreement.setdefault(f"kinfk numpy kernel vs {robot.kernel}", {})[name] = same
    print(f"  max |kinfk numpy kernel - pinocchio|: {diff:.1e}; - kinfk {robot.kernel} kernel, 1000 configurations: {same:.1e}")
    if not diff < AGREE_TOL:
        print(f"  MISMATCH (> {AGREE_TOL:g}): the NumPy kernel's timings would compare different work; stopping")
        return False

    # The tip's Jacobian, frame="world" (pinocchio's LOCAL_WORLD_ALIGNED), through each call timed below.
    pin_jacobian, columns = pinocchio_jacobian(model, data, tip), pinocchio_columns(model, robot.joint_names)
    kernels = {robot.kernel: robot, "numpy": robot_np}
    diffs = jacobian_agreement(kernels, pin_jacobian, columns, tip, qs_single[0], pin_qs[0], qs_batch[:1000])
    for kernel, diff in diffs.items():
        res.agreement.setdefault(f"kinfk {kernel} kernel jacobian vs pinocchio", {})[name] = diff
    print(
        f"  Jacobian of {tip}, max |kinfk - pinocchio computeFrameJacobian (LOCAL_WORLD_ALIGNED)|: "
        + ", ".join(f"{kernel} kernel {diff:.1e}" for kernel, diff in diffs.items())
    )
    if not max(diffs.values()) < AGREE_TOL:
        print(f"  MISMATCH (> {AGREE_TOL:g}): the Jacobian timings would compare different work; stopping")
        return False

    buffer = np.empty((len(qs_batch), len(robot.link_names), 4, 4))
    qs_np = qs_single[:N_NUMPY_SINGLE]
    robot.fk(qs_batch[:1], links=[tip])  # compiles the selection's program now, outside the timing
    robot.jacobian(tip, qs_batch[:1])
    robot_np.jacobian(tip, qs_batch[:1])
    res.per_config(
        name,
        {
            BATCH_ALL: (lambda: robot.fk(qs_batch), N_BATCH, SLOW_REPEATS),
            BATCH_OUT: (lambda: robot.fk(qs_batch, out=buffer), N_BATCH, SLOW_REPEATS),
            BATCH_ONE: (lambda: robot.pose(tip, qs_batch), N_BATCH, SLOW_REPEATS),
            BATCH_SELECT: (lambda: robot.fk(qs_batch, links=[tip]), N_BATCH, SLOW_REPEATS),
            SINGLE_ALL: (loop(robot.fk, qs_single), N_SINGLE, REPEATS),
            SINGLE_ONE: (loop(lambda q: robot.pose(tip, q), qs_single), N_SINGLE, REPEATS),
            NP_BATCH_ALL: (lambda: robot_np.fk(qs_batch), N_BATCH, SLOW_REPEATS),
            NP_BATCH_OUT: (lambda: robot_np.fk(qs_batch, out=buffer), N_BATCH, SLOW_REPEATS),
            NP_BATCH_ONE: (lambda: robot_np.pose(tip, qs_batch), N_BATCH, SLOW_REPEATS),
            NP_SINGLE_ALL: (loop(robot_np.fk, qs_np), N_NUMPY_SINGLE, REPEATS),
            NP_SINGLE_ONE: (loop(lambda q: robot_np.pose(tip, q), qs_np), N_NUMPY_SINGLE, REPEATS),
            PIN_ALL: (loop(pin_all, pin_qs), N_SINGLE, REPEATS),
            PIN_ONE: (loop(pin_one, pin_qs), N_SINGLE, REPEATS),
            PIN_JOINTS: (loop(lambda q: pin.forwardKinematics(model, data, q), pin_qs), N_SINGLE, REPEATS),
            JAC_BATCH: (lambda: robot.jacobian(tip, qs_batch), N_BATCH, SLOW_REPEATS),
            JAC_SINGLE: (loop(lambda q: robot.jacobian(tip, q), qs_single), N_SINGLE, REPEATS),
            NP_JAC_BATCH: (lambda: robot_np.jacobian(tip, qs_batch), N_BATCH, SLOW_REPEATS),
            NP_JAC_SINGLE: (loop(lambda q: robot_np.jacobian(tip, q), qs_np), N_NUMPY_SINGLE, REPEATS),
            PIN_JAC: (loop(pin_jacobian, pin_qs), N_SINGLE, REPEATS),
        },
    )
    write_rates(name, buffer, res)
    qs_y = qs_single[:N_YOURDFPY]
    ydf_rows = {YDF_ALL: (loop(ydf_all, qs_y), N_YOURDFPY, SLOW_REPEATS)}
    ydf_rows[YDF_ONE] = (loop(ydf_one, qs_y), N_YOURDFPY, SLOW_REPEATS)
    res.per_config(name, ydf_rows, ydf_why)
    cfgs = {j: qs_batch[:N_URCHIN, i] for i, j in enumerate(robot.joint_names)}
    urchin_rows = {URCHIN_ALL: (lambda: urdf_u.link_fk_batch(cfgs=cfgs), N_URCHIN, SLOW_REPEATS)}
    urchin_rows[URCHIN_ONE] = (lambda: urdf_u.link_fk_batch(cfgs=cfgs, link=tip), N_URCHIN, SLOW_REPEATS)
    res.per_config(name, urchin_rows, urchin_why)

    loaders: dict[str, tuple[Callable[[], object], str | None]] = {
        LOAD_KINFK: (lambda: kinfk.load(path), None),
        LOAD_PIN: (lambda: pin.buildModelFromUrdf(str(path), mimic=True), None),
        LOAD_YDF: (lambda: load_yourdfpy(path), ydf_why),
        LOAD_URCHIN: (lambda: load_urchin(path), urchin_why),
    }
    # In rounds (kinfk's and pinocchio's loads see the same stretches of the machine), as timeit
    # times: one collection first, none between the calls. A collection walks every object of
    # this process (yourdfpy and trimesh bring some 50,000) and leaves the caches cold for the
    # next call, which costs a Python reader more than a C++ one: shown beside, from best_of.
    load_times: dict[str, list[float]] = {row: [] for row, (_, why) in loaders.items() if not why}
    cold_times: dict[str, list[float]] = {LOAD_KINFK_COLD: [], LOAD_PIN_COLD: []}
    gc.collect()
    gc.disable()
    try:
        for _ in range(LOAD_REPEATS):
            for row, times in load_times.items():
                start = time.perf_counter()
                loaders[row][0]()
                times.append(time.perf_counter() - start)
    finally:
        gc.enable()
    for _ in range(LOAD_REPEATS):
        for row, base in ((LOAD_KINFK_COLD, LOAD_KINFK), (LOAD_PIN_COLD, LOAD_PIN)):
            cold_times[row].extend(best_of(loaders[base][0], 1))
    for row, (_, why) in loaders.items():
        res.load_ms.setdefault(row, {})[name] = f"n/a: {why}" if why else min(load_times[row]) * 1e3
    for row, times in {**load_times, **cold_times}.items():
        res.raw_s[f"{row} / {name}"] = times
    for row, times in cold_times.items():
        res.load_ms.setdefault(row, {})[name] = min(times) * 1e3
    return True


def write_rates(robot: str, buffer: np.ndarray, res: Results) -> None:
    """GB/s of ``buffer`` (the batched all-link output) written by kinfk's fk(Q, out=buffer), both
    kernels (from their rows' best times), and by numpy's copy into it and fill of it (best of
    SLOW_REPEATS each): how near kinfk comes to the rate memory takes the output at."""
    seconds = {row: min(res.raw_s[f"{batch} / {robot}"]) for row, batch in ((RATE_KINFK, BATCH_OUT), (RATE_NUMPY, NP_BATCH_OUT))}
    src = np.ones_like(buffer)  # written once here, so the copy times copying, not page faults
    for row, fn in ((RATE_COPYTO, lambda: np.copyto(buffer, src)), (RATE_FILL, lambda: buffer.fill(0.0))):
        res.raw_s[f"{row} / {robot}"] = times = best_of(fn, SLOW_REPEATS)
        seconds[row] = min(times)
    for row, s in seconds.items():
        res.write_gb_per_s.setdefault(row, {})[robot] = buffer.nbytes / s / 1e9
    res.output_mb[robot] = buffer.nbytes / 1e6


def bench_process(panda: pathlib.Path, res: Results) -> None:
    """Whole-process wall time of ``import kinfk``, `kinfk pose`, importing numpy and pinocchio's
    load + fk of Panda, best of REPEATS each, in rounds (every command once a round).

    kinfk's bytecode is compiled first, as `pip install` does for an installed package (numpy's
    is): where PYTHONDONTWRITEBYTECODE is set, a working tree would otherwise be compiled from
    source at every start, which no installed kinfk ever is. The kinfk rows are n/a unless the
    process imports this working tree's kinfk.
    """
    compileall.compile_dir(str(REPO / "kinfk"), quiet=1)
    commands = {
        IMPORT_CMD: [sys.executable, "-c", "import kinfk"],
        POSE_CMD: [sys.executable, "-m", "kinfk", "pose", str(panda), "--link", "panda_hand"],
        NUMPY_CMD: [sys.executable, "-c", "import numpy"],
        PIN_CMD: [sys.executable, "-c", PIN_PROCESS_SCRIPT.format(path=str(panda))],
    }
    # cwd=REPO: `python -c` and `python -m kinfk` then import this working tree's kinfk (checked here).
    where = subprocess.run(
        [sys.executable, "-c", "import kinfk; print(kinfk.__file__)"], cwd=REPO, capture_output=True, text=True
    )
    imported = pathlib.Path(where.stdout.strip() or ".").resolve()
    tree = REPO / "kinfk" / "__init__.py"
    runs: dict[str, Callable[[], object]] = {}
    for row, cmd in commands.items():
        if row in (IMPORT_CMD, POSE_CMD) and imported != tree:
            res.process_s[row] = {
                "Panda": f"n/a: the process imports {where.stdout.strip() or where.stderr.strip()[-80:]}, not {tree}"
            }
            continue
        run = functools.partial(subprocess.run, cmd, cwd=REPO, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        first = run()
        if first.returncode == 0:
            runs[row] = run
        else:
            res.process_s[row] = {"Panda": f"n/a: exit {first.returncode}: {first.stderr.strip()[-120:]}"}
    times: dict[str, list[float]] = {}
    for _ in range(REPEATS):
        for row, again in runs.items():
            times.setdefault(row, []).extend(best_of(again, 1))
    for row in commands:  # in the order above
        if row in times:
            res.process_s[row] = {"Panda": min(times[row])}
            res.raw_s[f"{row} / Panda"] = times[row]
    res.process_s = {row: res.process_s[row] for row in commands}


def bench_big(panda: pathlib.Path, res: Results) -> None:
    """Stream N_BIG Panda configurations through `kinfk pose --configs ... -o out.npy`; wall time and peak RSS, one run."""
    robot = kinfk.load(panda)
    if not os.path.exists("/usr/bin/time"):
        res.big = {"error": "n/a: /usr/bin/time not found (apt-get install time)"}
        return
    tmp = pathlib.Path(tempfile.mkdtemp(prefix="kinfk-bench-"))
    try:
        configs, out = tmp / "configs.npy", tmp / "out.npy"
        Q = np.lib.format.open_memmap(configs, mode="w+", dtype=np.float64, shape=(N_BIG, robot.dof))
        chunk = 1_000_000
        for row in range(0, N_BIG, chunk):
            Q[row : row + chunk] = random_configs(robot, min(chunk, N_BIG - row), SEED + row)
        Q.flush()
        spots = [0, N_BIG // 2, N_BIG - 1]
        q_spots = Q[spots].copy()
        del Q
        cmd = ["/usr/bin/time", "-f", "%M", sys.executable, "-m", "kinfk", "pose", str(panda)]
        cmd += ["--configs", str(configs), "--link", "panda_hand", "-o", str(out)]
        start = time.perf_counter()
        done = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True)
        wall = time.perf_counter() - start
        if done.returncode != 0:
            res.big = {"error": f"exit {done.returncode}: {done.stderr.strip()[-300:]}"}
            return
        poses = np.load(out, mmap_mode="r")
        assert poses.shape == (N_BIG, 1, 4, 4), poses.shape
        res.big = {
            "configs": N_BIG,
            "configs_MB": configs.stat().st_size / 1e6,
            "out_MB": out.stat().st_size / 1e6,
            "wall_s": wall,
            "us_per_config": wall / N_BIG * 1e6,
            "peak_rss_MB": int(done.stderr.strip().splitlines()[-1]) * 1024 / 1e6,
            "spot_check_max_abs_diff": float(np.abs(poses[spots, 0] - robot.pose("panda_hand", q_spots)).max()),
        }
        del poses
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


# --- report -----------------------------------------------------------------------------------
def machine() -> dict[str, Any]:
    cpu = next((line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo") if line.startswith("model name")), "?")
    versions = {}
    for dist in ("yourdfpy", "urchin", "example-robot-data"):
        try:
            versions[dist] = importlib.metadata.version(dist)
        except importlib.metadata.PackageNotFoundError:
            versions[dist] = "not installed"
    return {
        "python": platform.python_version(),
        "executable": sys.executable,
        "kinfk": str(pathlib.Path(kinfk.__file__).parent),
        "kinfk_kernel": solver.kernel_description(),
        "kinfk_git": git_state(),
        "numpy": np.__version__,
        "pinocchio": pin.__version__,
        "versions": versions,
        "cpu": cpu,
        "cpu_count": os.cpu_count(),
        "cpus_usable": len(os.sched_getaffinity(0)),
        "OPENBLAS_CORETYPE": os.environ.get("OPENBLAS_CORETYPE", "(unset)"),
        "OPENBLAS_L2_SIZE": os.environ.get("OPENBLAS_L2_SIZE", "(unset)"),
    }


def git_state() -> str:
    """HEAD of the repository, and whether kinfk/ differs from it (what exactly was measured)."""
    try:
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=REPO, capture_output=True, text=True, check=True)
        dirty = subprocess.run(["git", "status", "--porcelain", "kinfk"], cwd=REPO, capture_output=True, text=True, check=True)
    except (OSError, subprocess.CalledProcessError):
        return "unknown (not a git checkout)"
    return head.stdout.strip() + (" + uncommitted changes in kinfk/" if dirty.stdout.strip() else "")


def busy(res: Results, when: str) -> None:
    """Print (and keep) the 1-minute load average: other work on the machine inflates every number."""
    load = os.getloadavg()[0]
    res.machine[f"loadavg_1min_{when}"] = load
    # This benchmark itself adds up to 1; more than half a CPU beyond that means competition.
    warning = "  (busy: other processes compete for the CPUs; numbers are inflated)" if load > 1.5 else ""
    print(f"load average at {when}: {load:.2f}{warning}")


def fastest(res: Results, rows: Rows, robot: str) -> Value | None:
    """The row's value; for a tuple of rows, the least of those measured (n/a if none is)."""
    if isinstance(rows, str):
        return res.value(rows, robot)
    values = [v for v in (res.value(row, robot) for row in rows) if isinstance(v, float)]
    return min(values) if values else "n/a"


def evaluate(res: Results) -> None:
    """Issues 6's, 15's and 28's ratios; a ratio with an n/a input is left out."""
    for issue, label, top, bottom, op, bounds, unit in TARGETS:
        for robot, bound in (bounds if isinstance(bounds, dict) else dict.fromkeys(ROBOTS, bounds)).items():
            a, b = fastest(res, top, robot), fastest(res, bottom, robot)
            if isinstance(a, float) and isinstance(b, float):
                passed = OPS[op](a / b, bound)
                goal = f"{op} {bound:g}{unit}"
                res.targets.append({"issue": issue, "target": f"{robot}: {label}", "value": a / b, "goal": goal, "pass": passed})
    for label, top, bottom, unit in NUMPY_RATIOS:
        for robot in ROBOTS:
            a, b = res.value(top, robot), res.value(bottom, robot)
            if isinstance(a, float) and isinstance(b, float):
                res.numpy_ratios.append({"ratio": f"{robot}: {label}", "value": a / b, "unit": unit})
    if "peak_rss_MB" in res.big:
        peak, label = res.big["peak_rss_MB"], f"Panda: {N_BIG:.0e} one-link batch, peak RSS MB"
        goal, passed = f"< {BIG_PEAK_MB:g} MB", peak < BIG_PEAK_MB
        res.targets.append({"issue": 6, "target": label, "value": peak, "goal": goal, "pass": passed})


def cell(value: Value | None, fmt: str) -> str:
    """A table cell: the number, "n/a" (its reason printed under the table) or "-" (not measured)."""
    return "-" if value is None else "n/a" if isinstance(value, str) else format(value, fmt)


def report(res: Results, robots: list[str]) -> None:
    tables = (
        (f"µs per configuration (best of {SLOW_REPEATS} or {REPEATS}; N configurations per repeat)", res.us_per_config, ".3f"),
        (f"load time, ms (best of {LOAD_REPEATS}, in rounds)", res.load_ms, ".2f"),
        (f"whole process, s (best of {REPEATS})", res.process_s, ".3f"),
        (write_title(res), res.write_gb_per_s, ".2f"),
    )
    width = max(len(row) for _, table, _ in tables for row in table) + 2
    for title, table, fmt in tables:
        columns = [r for r in robots if any(r in per_robot for per_robot in table.values())]
        counts = table is res.us_per_config
        print(f"\n{title}\n{'':<{width}}" + "".join(f"{r:>14}" for r in columns) + (f"{'N':>10}" if counts else ""))
        for row, per_robot in table.items():
            n = f"{res.configs[row]:>10}" if counts else ""
            print(f"{row:<{width}}" + "".join(f"{cell(per_robot.get(r), fmt):>14}" for r in columns) + n)
        why = {value: [r for r, p in table.items() if value in p.values()] for p in table.values() for value in p.values()}
        for value, rows in why.items():
            if isinstance(value, str):  # the reason behind n/a cells, once each
                print(f"  {value} ({'; '.join(rows)})")
    report_packages(res.check_packages, SLOW_REPEATS)
    if res.big:
        print(f"\n--big: kinfk pose --configs ({N_BIG:,} Panda configurations) --link panda_hand -o out.npy, one run")
        b = res.big
        if "error" in b:
            print(f"  {b['error']}")
        else:
            print(f"  configs {b['configs_MB']:.0f} MB in, poses {b['out_MB']:.0f} MB out")
            print(f"  wall {b['wall_s']:.1f} s ({b['us_per_config']:.3f} µs/config), peak RSS {b['peak_rss_MB']:.0f} MB")
            print(f"  spot check against robot.pose at 3 rows: max abs diff {b['spot_check_max_abs_diff']:.1e}")

    print(
        f"\nthe NumPy kernel (what kinfk runs when installed without a C compiler; kinfk rows above: {solver.kernel_description()})"
    )
    rwidth = max((len(r["ratio"]) for r in res.numpy_ratios), default=0) + 2
    for r in res.numpy_ratios:
        print(f"{r['ratio']:<{rwidth}}{r['value']:>10.2f}{r['unit']}")

    twidth, gwidth = (max(len(t[key]) for t in res.targets) + 2 for key in ("target", "goal"))
    for issue in sorted({t["issue"] for t in res.targets}):
        print(f"\ntargets (issue {issue})")
        for t in (t for t in res.targets if t["issue"] == issue):
            print(f"{t['target']:<{twidth}}{t['value']:>10.2f}   {t['goal']:<{gwidth}}{'PASS' if t['pass'] else 'FAIL'}")
    m = res.machine
    met = ", ".join(
        f"issue {i}: {sum(t['pass'] for t in res.targets if t['issue'] == i)} of {sum(t['issue'] == i for t in res.targets)}"
        for i in sorted({t["issue"] for t in res.targets})
    )
    print(f"\ntargets met: {met}; numpy {m['numpy']}, pinocchio {m['pinocchio']}, {m['cpus_usable']} CPUs")


def write_title(res: Results) -> str:
    sizes = ", ".join(f"{robot} {mb:.0f} MB" for robot, mb in res.output_mb.items())
    return (
        f"write rate, GB/s of the batched all-link output array ({sizes}; best of {SLOW_REPEATS};"
        f" numpy's copy and fill on one thread, kinfk's kernel: {res.machine['kinfk_kernel']})"
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--big", action="store_true", help=f"also stream {N_BIG:,} configurations through `kinfk pose` (slow)")
    parser.add_argument("--json", metavar="OUT", help="write every number (and every repeat) to OUT as JSON")
    parser.add_argument(
        "--dask",
        action="store_true",
        help="instead: Panda configurations Parquet to Parquet, one process vs Dask (scripts/bench_dask.py)",
    )
    parser.add_argument("--dask-rows", type=float, default=1e8, metavar="N", help="rows of the --dask dataset (default 1e8)")
    args = parser.parse_args(argv)
    if args.dask:
        return dask_main(int(args.dask_rows), args.json)

    started = time.perf_counter()
    res = Results(machine=machine())
    m, v = res.machine, res.machine["versions"]
    print(f"kinfk bench: python {m['python']} ({m['executable']}), kinfk from {m['kinfk']} at {m['kinfk_git']}")
    print(f"kinfk rows: the {solver.kernel_description()} kernel; 'kinfk numpy' rows: the NumPy kernel")
    print(f"numpy {m['numpy']}, pinocchio {m['pinocchio']}, yourdfpy {v['yourdfpy']}, urchin {v['urchin']}")
    print(f"{m['cpu']}, {m['cpu_count']} CPUs ({m['cpus_usable']} usable)")
    print(f"OPENBLAS_CORETYPE={m['OPENBLAS_CORETYPE']} OPENBLAS_L2_SIZE={m['OPENBLAS_L2_SIZE']} (left as they are)")
    busy(res, "start")

    root = erd_robots()
    for name, (rel, tip) in ROBOTS.items():
        if not bench_robot(name, root / rel, tip, res):
            return 1
    panda = root / ROBOTS["Panda"][0]
    bench_process(panda, res)
    print(f"\nkinfk check over {len(CHECK_PACKAGES)} description packages ...", flush=True)
    res.check_packages = bench_packages(root, REPO, SLOW_REPEATS)
    if args.big:
        print(f"\nstreaming {N_BIG:,} configurations through kinfk pose ...", flush=True)
        bench_big(panda, res)
    evaluate(res)
    report(res, list(ROBOTS))
    busy(res, "end")
    print(f"took {time.perf_counter() - started:.0f} s")
    if args.json:
        pathlib.Path(args.json).write_text(json.dumps(dataclasses.asdict(res), indent=2) + "\n")
        print(f"wrote {args.json}")
    return 0


def dask_main(rows: int, json_out: str | None) -> int:
    """The --dask run: scripts/bench_dask.py's table, the machine it ran on, and JSON if asked."""
    from bench_dask import bench_dask  # here: pyarrow and dask only for this run

    res = Results(machine=machine())
    print(
        f"kinfk bench --dask: kinfk from {res.machine['kinfk']} at {res.machine['kinfk_git']}, kernel {solver.kernel_description()}"
    )
    busy(res, "start")
    runs = bench_dask(erd_robots() / ROBOTS["Panda"][0], rows)
    busy(res, "end")
    if json_out:
        record = {
            "machine": res.machine,
            "rows": rows,
            "runs": [dataclasses.asdict(run) | {"rows_per_s": run.rows_per_s} for run in runs],
        }
        pathlib.Path(json_out).write_text(json.dumps(record, indent=2) + "\n")
        print(f"wrote {json_out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
