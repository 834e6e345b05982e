"""How good is kinfk's inverse kinematics? TRAC-IK's benchmark protocol, side by side with TRAC-IK and ikpy.

One process, one run (issue 27 item 5). The protocol is TRAC-IK's published one (Beeson and
Ames, "TRAC-IK", Humanoids 2015): per chain, N random configurations uniform within the joint
limits (a seeded numpy Generator), their forward-kinematics poses as the targets, every query
seeded from the mid-limit configuration, the full 6-D pose requested at 1e-5, TRAC-IK's timeout
5 ms. Measured per solver, one target a call on one thread: the solve rate, the mean and 95th
percentile time a target, and the limit violations (a returned q outside [lower, upper] by more
than 1e-12); for kinfk also every target in one batched ``robot.ik(tip, Ts)`` call (its default
threads).

- **kinfk**: ``kinfk.load(file)``, then ``robot.ik(tip, T, q0=mid)`` per target (``threads=1``)
  and ``robot.ik(tip, Ts, q0=mid)`` for the batch. The robot has every joint of the file; the
  seed holds the joints off the chain at mid-limit too (they do not move the tip; a note counts
  the answers that moved them anyway).
- **TRAC-IK** (``pip install pytracik``: TRAC-IK's own C++, KDL + NLopt, Speed mode): the chain
  base -> tip of the same file, eps 1e-5 (the protocol), and again at eps 1e-5/sqrt(3), whose
  per-component test implies the 1e-5 norm. Its joint limits are set to the file's ``<limit>``
  values in double precision (``set_joint_limits``) so both solvers solve the same problem: TRAC-IK
  reads them as floats and prefers a ``<safety_controller>``'s soft limits, which pytracik 0.0.3
  reads as 0 (Panda's seven joints came out [0, 0], joint 4 [0, -0.0698]); the output names the
  chains where its own reading differed. TRAC-IK runs its KDL and NLopt solvers in two threads of
  each call, as it always does.
- **ikpy** (``pip install ikpy``, if installed): ``inverse_kinematics_frame`` with
  ``orientation_mode="all"``; it takes tens of milliseconds a target, so it gets fewer targets
  (``--ikpy-targets``) and a time budget a chain (``--ikpy-budget``); the table says how many.

A solver's "success" counts only once verified: kinfk's ``robot.fk`` of the returned q puts the
tip within 1e-5 m and 1e-5 rad (angle of R_target R^T) of the target, and so does pinocchio's
``forwardKinematics`` where pinocchio loads the file. TRAC-IK's own success test bounds each of
the six twist components by eps, so a TRAC-IK success can miss the 1e-5 norm by up to sqrt(3)
(the "fk rejects" column counts those). A chain is run only when every chain joint has finite
limits (TRAC-IK reads a missing bound as 0, kinfk as unbounded) and a range (lower < upper: a
``<limit>`` without lower and upper reads as [0, 0], as Centauro's wheels, "actually continuous",
have), and no mimic joint (KDL would treat it as independent); skipped chains are printed with
the reason.

    python scripts/bench_ik.py                      # every chain, 10,000 targets each (long)
    python scripts/bench_ik.py --quick              # 200 targets a chain: a smoke run
    python scripts/bench_ik.py --robots panda ur5 --targets 2000
    python scripts/bench_ik.py --single-budget 60   # kinfk's single-target loop: at most 60 s a chain
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import gc
import importlib.metadata
import os
import pathlib
import platform
import subprocess
import sys
import tempfile
import time
import warnings
import zlib
from collections.abc import Callable, Iterator, Sequence

REPO = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

import numpy as np  # noqa: E402
from bench_check import PACKAGE_DIRS, erd_robots  # noqa: E402  (scripts/, first on the path)
from numpy.typing import NDArray  # noqa: E402

import kinfk  # noqa: E402
from kinfk import solver  # noqa: E402

Array = NDArray[np.float64]

SEED = 20261225
N_TARGETS = 10_000  # TRAC-IK's protocol
N_QUICK = 200  # --quick
N_IKPY = 50  # ikpy's targets a chain (tens of ms each)
IKPY_BUDGET_S = 20.0  # and at most this long a chain
TOLERANCE = 1e-5  # metres and radians: the requested accuracy, and the verification's bound
TRACIK_TIMEOUT_S = 0.005
LIMIT_SLACK = 1e-12  # a returned joint value beyond its limit by more than this is a violation
# Row names, as printed.
TRACIK, TRACIK_STRICT = "TRAC-IK", "TRAC-IK eps 1e-5/sqrt3"  # the protocol's eps; one whose norm is within 1e-5
KINFK, KINFK_BATCH = "kinfk robot.ik", "kinfk robot.ik batched"
# Where a "dist:" locator looks when the distribution is not installed: DIR/<distribution>/<path>.

# The chains: (name for --robots, file, base link, tip link). A file is "repo:PATH" (this
# repository), "erd:PATH" (example-robot-data's robots/ folder) or "dist:DISTRIBUTION:PATH" (an
# installed distribution's file, or PACKAGE_DIRS/DISTRIBUTION/PATH). Tips are the arm's or leg's
# end link; gripper and finger joints are left out. Of two mirrored limbs the left one is run.
CHAINS: tuple[tuple[str, str, str, str], ...] = (
    ("ur5", "repo:robots/ur5.urdf", "base_link", "tool0"),
    ("panda", "erd:panda_description/urdf/panda.urdf", "panda_link0", "panda_hand"),
    ("baxter-left-arm", "erd:baxter_description/urdf/baxter.urdf", "base", "left_gripper"),
    # ROS-Industrial's kuka_lbr_iiwa_support, as rtb-data (Robotics Toolbox's data) ships it
    ("iiwa14", "dist:rtb-data:rtbdata/xacro/kuka_description/kuka_lbr_iiwa/urdf/lbr_iiwa_14_r820.urdf", "base_link", "tool0"),
    # every example-robot-data chain of six or more joints (variants of one file: the first)
    ("ur3-erd", "erd:ur_description/urdf/ur3_robot.urdf", "world", "tool0"),
    ("ur5-erd", "erd:ur_description/urdf/ur5_robot.urdf", "world", "tool0"),
    ("ur10-erd", "erd:ur_description/urdf/ur10_robot.urdf", "world", "tool0"),
    ("xarm7", "erd:xarm_description/urdf/xarm7.urdf", "world", "link_eef"),
    ("z1", "erd:z1_description/urdf/z1.urdf", "world", "link06"),
    ("anymal-kinova-arm", "erd:anymal_b_simple_description/robots/anymal-kinova.urdf", "base", "j2s6s200_end_effector"),
    ("kinova", "erd:kinova_description/robots/kinova.urdf", "base", "j2s6s200_end_effector"),
    ("pr2-left-arm", "erd:pr2_description/urdf/pr2.urdf", "base_footprint", "l_gripper_tool_frame"),
    ("tiago-arm", "erd:tiago_description/robots/tiago.urdf", "base_footprint", "arm_tool_link"),
    ("tiago-pro-left-arm", "erd:tiago_pro_description/robots/tiago_pro.urdf", "base_footprint", "arm_left_tool_link"),
    ("talos-left-arm", "erd:talos_data/robots/talos_reduced.urdf", "base_link", "arm_left_7_link"),
    ("talos-left-leg", "erd:talos_data/robots/talos_reduced.urdf", "base_link", "left_sole_link"),
    ("talos-arm-only", "erd:talos_data/robots/talos_left_arm.urdf", "arm_left_1_link", "arm_left_7_link"),
    ("centauro-left-arm", "erd:centauro_description/urdf/centauro.urdf", "pelvis", "arm1_8"),
    ("centauro-leg", "erd:centauro_description/urdf/centauro.urdf", "pelvis", "wheel_1"),
    ("g1-left-arm", "erd:g1_description/urdf/g1_29dof_rev_1_0.urdf", "pelvis", "left_rubber_hand"),
    ("g1-left-leg", "erd:g1_description/urdf/g1_29dof_rev_1_0.urdf", "pelvis", "left_ankle_roll_link"),
    ("icub-left-arm", "erd:icub_description/robots/icub.urdf", "base_link", "l_hand_dh_frame"),
    ("icub-left-leg", "erd:icub_description/robots/icub.urdf", "base_link", "l_sole"),
    ("romeo-left-arm", "erd:romeo_description/urdf/romeo.urdf", "base_link", "l_gripper"),
    ("romeo-left-leg", "erd:romeo_description/urdf/romeo.urdf", "base_link", "l_sole"),
    ("simple-humanoid-left-arm", "erd:simple_humanoid_description/urdf/simple_humanoid.urdf", "base_link", "l_wrist"),
    ("simple-humanoid-left-leg", "erd:simple_humanoid_description/urdf/simple_humanoid.urdf", "base_link", "l_ankle"),
    ("human-left-arm", "erd:human_description/robots/human.urdf", "middle_pelvis", "left_hand"),
    ("human-left-leg", "erd:human_description/robots/human.urdf", "middle_pelvis", "left_foot"),
    ("alex-left-arm", "erd:alex_description/urdf/alex_nub_hands.urdf", "Pelvis", "leftNub"),
    ("alexander-left-leg", "erd:alexander_description/urdf/alexander_v1.lowerBodyOnly.urdf", "PELVIS_LINK", "LEFT_FOOT_IMU_LINK"),
)
# example-robot-data files with a six-joint path that are not run, and why (printed).
NOT_RUN = (
    "right arms and legs: mirrors of the left ones run here",
    "panda_collision, talos_full_v2(_box), talos_reduced_box/_corrected, romeo_small, romeo_laas_small, icub_reduced,"
    " simple_humanoid_classical, g1_29dof_with_hand, alex_psyonic/sake_hands, tiago_no_hand, tiago_dual, b1-z1,"
    " ur*_joint_limited, ur*_gripper: variants of a robot run here (other limits, hands, collision shapes or joint sets)",
    "so100, so101: five arm joints (six only with the gripper's jaw)",
)


# --- chains ------------------------------------------------------------------------------------
def locate(locator: str) -> pathlib.Path:
    """The file a CHAINS locator names; FileNotFoundError (with what to install) if it is not here."""
    kind, _, rest = locator.partition(":")
    if kind == "repo":
        path = REPO / rest
    elif kind == "erd":
        path = erd_robots() / rest
    else:
        assert kind == "dist", locator
        dist, _, rel = rest.partition(":")
        candidates = [pathlib.Path(d) / dist / rel for d in PACKAGE_DIRS]
        try:
            candidates.insert(0, pathlib.Path(str(importlib.metadata.distribution(dist).locate_file(rel))))
        except importlib.metadata.PackageNotFoundError:
            pass
        path = next((c for c in candidates if c.is_file()), candidates[0])
        if not path.is_file():
            raise FileNotFoundError(f"{rel} of {dist}: pip install {dist} (or KINFK_BENCH_PACKAGES=DIR with DIR/{dist}/{rel})")
    if not path.is_file():
        raise FileNotFoundError(str(path))
    return path


@dataclasses.dataclass
class Chain:
    """One chain of one robot: the kinfk robot, the chain's joints base -> tip and their limits."""

    name: str
    path: pathlib.Path
    base: str
    tip: str
    robot: kinfk.Robot
    joints: list[str]  # movable joints base -> tip (TRAC-IK's and ikpy's order)
    elements: list[str]  # base, joint, link, ..., tip (ikpy's base_elements)
    columns: NDArray[np.intp]  # the chain joints' columns of the robot's q
    lower: Array
    upper: Array
    q_mid: Array  # (dof,) the whole robot at mid-limit (0 where a joint is unbounded)


def chain_of(name: str, path: pathlib.Path, base: str, tip: str) -> Chain:
    """The chain, or ValueError saying why it cannot be run."""
    robot = kinfk.load(path)
    by_child = {j.child: j for j in robot.joints}
    joints: list[str] = []
    elements, link = [tip], tip
    while link != base:
        if link not in by_child:
            raise ValueError(f"{base} is not an ancestor of {tip}")
        joint = by_child[link]
        elements[:0] = [joint.parent, joint.name]
        if joint.mimic is not None:
            raise ValueError(f"mimic joint {joint.name} on the chain (KDL would treat it as independent)")
        if joint.type in ("floating", "planar"):
            raise ValueError(f"{joint.type} joint {joint.name} on the chain")
        if joint.type != "fixed":
            joints.insert(0, joint.name)
        link = joint.parent
    while link in by_child:  # the base must not move relative to the root: targets are in the root frame
        if by_child[link].type != "fixed":
            raise ValueError(f"joint {by_child[link].name} moves the base {base} relative to the root {robot.root}")
        link = by_child[link].parent
    lower_all, upper_all = robot.limits
    columns = np.array([robot.joint_names.index(j) for j in joints], dtype=np.intp)
    lower, upper = lower_all[columns], upper_all[columns]
    unbounded = [j for j, lo, hi in zip(joints, lower, upper, strict=True) if not (np.isfinite(lo) and np.isfinite(hi))]
    if unbounded:
        raise ValueError(f"no finite limits on {', '.join(unbounded)} (TRAC-IK would read 0, kinfk unbounded)")
    stuck = [j for j, lo, hi in zip(joints, lower, upper, strict=True) if not lo < hi]
    if stuck:  # a <limit> without lower and upper reads as [0, 0] (urdfdom, TRAC-IK and kinfk alike)
        raise ValueError(f"limits [lower, upper] leave no range on {', '.join(stuck)} (a <limit> without lower/upper reads as 0)")
    if len(joints) < 6:
        raise ValueError(f"{len(joints)} joints, fewer than six")
    finite = np.isfinite(lower_all) & np.isfinite(upper_all)
    q_mid = np.where(finite, (np.where(finite, lower_all, 0.0) + np.where(finite, upper_all, 0.0)) / 2, 0.0)
    return Chain(name, path, base, tip, robot, joints, elements, columns, lower.copy(), upper.copy(), q_mid)


def full_q(chain: Chain, Q_chain: Array) -> Array:
    """(N, dof): the robot at mid-limit with the chain joints at ``Q_chain`` (N, k)."""
    Q = np.repeat(chain.q_mid[None, :], len(Q_chain), axis=0)
    Q[:, chain.columns] = Q_chain
    return Q


# --- verification ------------------------------------------------------------------------------
def pose_errors(Ts_target: Array, Ts: Array) -> tuple[Array, Array]:
    """(position error m, rotation error rad) of each pose against its target, (N,) each."""
    dp = np.linalg.norm(Ts[:, :3, 3] - Ts_target[:, :3, 3], axis=1)
    M = Ts_target[:, :3, :3] @ np.swapaxes(Ts[:, :3, :3], 1, 2)  # R_target R^T
    cos = (np.trace(M, axis1=1, axis2=2) - 1.0) / 2.0
    sin = (
        np.linalg.norm(np.stack([M[:, 2, 1] - M[:, 1, 2], M[:, 0, 2] - M[:, 2, 0], M[:, 1, 0] - M[:, 0, 1]], axis=1), axis=1) / 2
    )
    return dp, np.arctan2(sin, cos)


def within(Ts_target: Array, Ts: Array) -> NDArray[np.bool_]:
    dp, dr = pose_errors(Ts_target, Ts)
    return (dp <= TOLERANCE) & (dr <= TOLERANCE)


class Pinocchio:
    """The tip's pose by pinocchio's forwardKinematics, or why not (``error``)."""

    def __init__(self, chain: Chain) -> None:
        self.error = ""
        try:
            import pinocchio as pin

            self.pin = pin
            self.model = pin.buildModelFromUrdf(str(chain.path))
            self.data = self.model.createData()
            if not self.model.existFrame(chain.tip):
                raise ValueError(f"no frame {chain.tip}")
            self.frame = self.model.getFrameId(chain.tip)
            self.q0 = pin.neutral(self.model)
            self.idx_q = []
            for name in chain.joints:
                joint = self.model.joints[self.model.getJointId(name)]
                if joint.nq != 1:
                    raise ValueError(f"joint {name} has nq {joint.nq}")
                self.idx_q.append(joint.idx_q)
        except Exception as error:  # any reason pinocchio cannot check this chain is reported, not fatal
            self.error = f"{type(error).__name__}: {error}".splitlines()[0][:80]

    def poses(self, Q_chain: Array) -> Array:
        out = np.empty((len(Q_chain), 4, 4))
        q = self.q0.copy()
        for i, values in enumerate(Q_chain):
            q[self.idx_q] = values
            self.pin.forwardKinematics(self.model, self.data, q)
            out[i] = self.pin.updateFramePlacement(self.model, self.data, self.frame).homogeneous
        return out


# --- solvers -----------------------------------------------------------------------------------
@dataclasses.dataclass
class Run:
    """One solver on one chain."""

    solver: str
    targets: int = 0
    claimed: int = 0  # the solver said success
    solved: int = 0  # claimed, and verified by kinfk's fk (and pinocchio's where it loads the file)
    fk_rejects: int = 0  # claimed but kinfk's fk puts the tip beyond the tolerance
    pin_rejects: int | None = None  # claimed but pinocchio does; None: not checked
    violations: int = 0  # returned configurations with a joint beyond its limit by > LIMIT_SLACK
    worst_excess: float = 0.0
    times_s: list[float] = dataclasses.field(default_factory=list)  # a target each (single calls)
    batch_s: float | None = None  # the whole batch in one call
    note: str = ""

    @property
    def rate(self) -> float:
        return 100.0 * self.solved / self.targets if self.targets else float("nan")

    @property
    def said(self) -> float:
        return 100.0 * self.claimed / self.targets if self.targets else float("nan")

    @property
    def mean_ms(self) -> float:
        return 1e3 * float(np.mean(self.times_s)) if self.times_s else float("nan")

    @property
    def p95_ms(self) -> float:
        return 1e3 * float(np.percentile(self.times_s, 95)) if self.times_s else float("nan")


def score(run: Run, chain: Chain, pin: Pinocchio, Ts_target: Array, Q_chain: Array, claimed: NDArray[np.bool_]) -> None:
    """Fill in ``run``'s counts from the returned chain configurations ``Q_chain`` (N, k)."""
    excess = np.maximum(chain.lower - Q_chain, Q_chain - chain.upper).max(axis=1)
    bad = claimed & (excess > LIMIT_SLACK)
    run.violations += int(bad.sum())
    run.worst_excess = max(run.worst_excess, float(excess[claimed].max(initial=0.0)))
    run.targets, run.claimed = len(Ts_target), int(claimed.sum())
    ok = claimed & within(Ts_target, chain.robot.pose(chain.tip, full_q(chain, Q_chain)))
    run.fk_rejects = run.claimed - int(ok.sum())
    if not pin.error:
        pin_ok = np.zeros_like(ok)
        pin_ok[claimed] = within(Ts_target[claimed], pin.poses(Q_chain[claimed]))
        run.pin_rejects = run.claimed - int(pin_ok.sum())
        ok &= pin_ok
    run.solved = int(ok.sum())


def timed_loop(n: int, call: Callable[[int], None], budget_s: float = float("inf")) -> list[float]:
    """Wall time of each ``call(i)``, garbage collection off; stops after ``budget_s`` seconds."""
    times: list[float] = []
    gc.collect()
    gc.disable()
    try:
        for i in range(n):
            start = time.perf_counter()
            call(i)
            times.append(time.perf_counter() - start)
            if sum(times) > budget_s:
                break
    finally:
        gc.enable()
    return times


def bench_kinfk(chain: Chain, pin: Pinocchio, Ts: Array, budget_s: float) -> tuple[Run, Run]:
    """robot.ik a target a call (one thread; as many targets as ``budget_s`` allows), then every target in one call."""
    single, batch = Run(KINFK), Run(KINFK_BATCH)
    if not hasattr(chain.robot, "ik"):
        single.note = batch.note = "n/a: this kinfk has no robot.ik"
        return single, batch
    robot1 = chain.robot.with_settings(threads=1)
    n, q0 = len(Ts), chain.q_mid
    Q = np.empty((n, chain.robot.dof))
    success = np.zeros(n, dtype=bool)

    def one(i: int) -> None:
        result = robot1.ik(chain.tip, Ts[i], q0=q0)
        Q[i], success[i] = result.q, result.success

    single.times_s = timed_loop(n, one, budget_s)
    m = len(single.times_s)
    finish_kinfk(single, chain, pin, Ts[:m], Q[:m], success[:m])
    if m < n:
        single.note = ", ".join(filter(None, (f"the first {m} targets (time budget {budget_s:g} s)", single.note)))
    gc.collect()
    start = time.perf_counter()
    result = chain.robot.ik(chain.tip, Ts, q0=q0)
    batch.batch_s = time.perf_counter() - start
    finish_kinfk(batch, chain, pin, Ts, np.asarray(result.q), np.asarray(result.success))
    differ = int((np.abs(np.asarray(result.q)[:m] - Q[:m]) > 1e-9).any(axis=1).sum())
    if differ:
        batch.note = ", ".join(filter(None, (batch.note, f"{differ} q differ from the single calls'")))
    return single, batch


def finish_kinfk(run: Run, chain: Chain, pin: Pinocchio, Ts: Array, Q: Array, success: NDArray[np.bool_]) -> None:
    """Score kinfk's answers; its promise covers every returned q (failures too) and every joint."""
    lower, upper = chain.robot.limits
    excess = np.maximum(lower - Q, Q - upper)
    excess = np.where(np.isfinite(excess), excess, -np.inf).max(axis=1)
    score(run, chain, pin, Ts, Q[:, chain.columns], success)
    run.violations = int((excess > LIMIT_SLACK).sum())
    run.worst_excess = max(0.0, float(excess.max(initial=0.0)))
    off = np.setdiff1d(np.arange(chain.robot.dof), chain.columns)
    moved = int((np.abs(Q[:, off] - chain.q_mid[off]) > 0).any(axis=1).sum()) if off.size else 0
    if moved:
        run.note = f"{moved} q moved joints off the chain"


def quat_xyzw(R: Array) -> Array:
    """Unit quaternion (x, y, z, w) of each rotation (N, 3, 3), Shepperd's method."""
    out = np.empty((len(R), 4))
    for i, m in enumerate(R):
        t = np.trace(m)
        k = int(np.argmax([t, m[0, 0], m[1, 1], m[2, 2]]))
        if k == 0:
            s = 2.0 * np.sqrt(1.0 + t)
            out[i] = [(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, s / 4]
        elif k == 1:
            s = 2.0 * np.sqrt(1.0 + 2 * m[0, 0] - t)
            out[i] = [s / 4, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s, (m[2, 1] - m[1, 2]) / s]
        elif k == 2:
            s = 2.0 * np.sqrt(1.0 + 2 * m[1, 1] - t)
            out[i] = [(m[0, 1] + m[1, 0]) / s, s / 4, (m[1, 2] + m[2, 1]) / s, (m[0, 2] - m[2, 0]) / s]
        else:
            s = 2.0 * np.sqrt(1.0 + 2 * m[2, 2] - t)
            out[i] = [(m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, s / 4, (m[1, 0] - m[0, 1]) / s]
    unit: Array = out / np.linalg.norm(out, axis=1, keepdims=True)
    return unit


@contextlib.contextmanager
def captured_output() -> Iterator[list[str]]:
    """What C++ code prints to stdout and stderr meanwhile: its lines, not the terminal."""
    lines: list[str] = []
    sys.stdout.flush()
    sys.stderr.flush()
    saved = os.dup(1), os.dup(2)
    with tempfile.TemporaryFile() as sink:
        os.dup2(sink.fileno(), 1)
        os.dup2(sink.fileno(), 2)
        try:
            yield lines
        finally:
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            os.close(saved[0])
            os.close(saved[1])
            sink.seek(0)
            lines.extend(line.strip() for line in sink.read().decode(errors="replace").splitlines() if line.strip())


def bench_tracik(chain: Chain, pin: Pinocchio, Ts: Array, T_root_base: Array, eps: float, label: str) -> tuple[Run, list[str]]:
    """TRAC-IK a target a call; also notes: what it printed, and where its own reading of the limits differs from the file's."""
    run = Run(label)
    try:
        import pytracik
    except ImportError:
        run.note = "n/a: pip install pytracik"
        return run, []
    with captured_output() as said:  # KDL's parser prints its warnings
        solver_ = pytracik.TRAC_IK(chain.base, chain.tip, chain.path.read_text(), TRACIK_TIMEOUT_S, eps, pytracik.Speed)
    said_note = f"TRAC-IK said: {said[0][:90]}..." if said else ""
    k = pytracik.get_num_joints(solver_)
    if k != len(chain.joints):
        run.note = f"n/a: TRAC-IK found {k} joints on the chain, kinfk {len(chain.joints)}"
        return run, [note for note in (said_note,) if note]
    own_lower, own_upper = np.array(pytracik.get_joint_lower_bounds(solver_)), np.array(pytracik.get_joint_upper_bounds(solver_))
    differ = np.maximum(np.abs(own_lower - chain.lower), np.abs(own_upper - chain.upper))
    limits_note = ""
    if differ.max() > 1e-6:  # beyond float rounding: soft limits
        names = [j for j, d in zip(chain.joints, differ, strict=True) if d > 1e-6]
        limits_note = f"set to the file's <limit>: pytracik read the limits of {len(names)} joints otherwise (up to {differ.max():.3g} off; a safety_controller reads as 0)"
    pytracik.set_joint_limits(solver_, chain.lower.tolist(), chain.upper.tolist())
    Ts_base = np.linalg.inv(T_root_base) @ Ts
    xyz, quats = Ts_base[:, :3, 3].copy(), quat_xyzw(Ts_base[:, :3, :3])
    seed = chain.q_mid[chain.columns].copy()
    n = len(Ts)
    Q = np.tile(seed, (n, 1))
    success = np.zeros(n, dtype=bool)

    def one(i: int) -> None:
        x, y, z = xyz[i]
        qx, qy, qz, qw = quats[i]
        answer = pytracik.ik(solver_, seed, x, y, z, qx, qy, qz, qw)
        if answer[0] >= 0:  # the binding leaves q uninitialised on failure
            success[i], Q[i] = True, answer[1:]

    run.times_s = timed_loop(n, one)
    score(run, chain, pin, Ts, Q, success)
    return run, [note for note in (said_note, limits_note) if note]


def bench_ikpy(chain: Chain, pin: Pinocchio, Ts: Array, T_root_base: Array, n: int, budget_s: float) -> Run:
    """ikpy a target a call, on the first ``n`` targets or as many as ``budget_s`` allows."""
    run = Run("ikpy")
    try:
        from ikpy.chain import Chain as IkpyChain
    except ImportError:
        run.note = "n/a: pip install ikpy"
        return run
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # ikpy warns about every fixed link it marks active
        parsed = IkpyChain.from_urdf_file(str(chain.path), base_elements=chain.elements, name=chain.name)
        links = parsed.links[: (len(chain.elements) + 1) // 2]  # its origin link, then a link a joint; ikpy walks past the tip
        mask = [link.joint_type not in ("fixed",) and link.name in chain.joints for link in links]
        ik_chain = IkpyChain(links, active_links_mask=mask, name=chain.name)
    active = np.flatnonzero(mask)
    if [links[i].name for i in active] != chain.joints:
        run.note = "n/a: ikpy's chain differs from kinfk's"
        return run
    seed = np.zeros(len(links))
    seed[active] = chain.q_mid[chain.columns]
    Ts_base = np.linalg.inv(T_root_base) @ Ts[:n]
    Q = np.tile(chain.q_mid[chain.columns], (n, 1))

    def one(i: int) -> None:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            Q[i] = np.asarray(ik_chain.inverse_kinematics_frame(Ts_base[i], initial_position=seed, orientation_mode="all"))[
                active
            ]

    run.times_s = timed_loop(n, one, budget_s)
    m = len(run.times_s)
    # ikpy reports no success: every answer is a claim, checked like the others
    score(run, chain, pin, Ts[:m], Q[:m], np.ones(m, dtype=bool))
    run.note = f"{m} targets" + (f" (time budget {budget_s:g} s)" if m < n else "")
    return run


# --- one chain, the table ------------------------------------------------------------------------
@dataclasses.dataclass
class Outcome:
    name: str
    dof: int = 0
    runs: list[Run] = dataclasses.field(default_factory=list)
    skipped: str = ""
    notes: list[str] = dataclasses.field(default_factory=list)


def bench_chain(name: str, locator: str, base: str, tip: str, args: argparse.Namespace) -> Outcome:
    out = Outcome(name)
    try:
        chain = chain_of(name, locate(locator), base, tip)
    except (FileNotFoundError, ValueError, kinfk.KinfkError) as error:
        out.skipped = str(error).splitlines()[0]
        return out
    out.dof = len(chain.joints)
    rng = np.random.default_rng([SEED, zlib.crc32(name.encode())])
    Q_chain = rng.uniform(chain.lower, chain.upper, size=(args.targets, len(chain.joints)))
    Ts = chain.robot.pose(chain.tip, full_q(chain, Q_chain))
    T_root_base = chain.robot.pose(base, chain.q_mid)
    pin = Pinocchio(chain)
    if pin.error:
        out.notes.append(f"pinocchio does not check this chain: {pin.error}")
    tracik, tracik_notes = bench_tracik(chain, pin, Ts, T_root_base, TOLERANCE, TRACIK)
    out.notes += tracik_notes
    out.runs = [tracik]
    if not args.no_strict:
        out.runs.append(bench_tracik(chain, pin, Ts, T_root_base, TOLERANCE / np.sqrt(3), TRACIK_STRICT)[0])
    out.runs += bench_kinfk(chain, pin, Ts, args.single_budget)
    if not args.no_ikpy:
        out.runs.append(bench_ikpy(chain, pin, Ts, T_root_base, min(args.ikpy_targets, args.targets), args.ikpy_budget))
    return out


def fmt(value: float | int | None, spec: str) -> str:
    if value is None or (isinstance(value, float) and not np.isfinite(value)):
        return "-"
    return format(value, spec)


def report(outcomes: list[Outcome]) -> None:
    header = f"{'chain':<26}{'dof':>4}  {'solver':<24}{'targets':>8}{'said %':>8}{'solved %':>10}{'mean ms':>9}{'p95 ms':>9}"
    header += f"{'batch s':>9}{'limit viol':>11}{'fk rej':>7}{'pin rej':>8}  note"
    print("\n" + header)
    print("-" * len(header))
    for out in outcomes:
        if out.skipped:
            continue
        for i, run in enumerate(out.runs):
            label = f"{out.name:<26}{out.dof:>4}" if i == 0 else " " * 30
            worst = f"worst violation {run.worst_excess:.2g}" if run.violations else ""
            note = ", ".join(filter(None, (worst, run.note)))
            print(
                f"{label}  {run.solver:<24}{run.targets:>8}{fmt(run.said, '.2f'):>8}{fmt(run.rate, '.2f'):>10}{fmt(run.mean_ms, '.3f'):>9}"
                f"{fmt(run.p95_ms, '.3f'):>9}{fmt(run.batch_s, '.3f'):>9}{run.violations:>11}{run.fk_rejects:>7}"
                f"{fmt(run.pin_rejects, 'd'):>8}  {note}"
            )
        for note in out.notes:
            print(" " * 32 + note)
    print("\nsaid %: the solver's own success (TRAC-IK: each of the six twist components within 1e-5; ikpy: every answer)")
    print("solved %: verified by kinfk's fk (and pinocchio's where it loads the file) within 1e-5 m and 1e-5 rad")
    print("limit viol: returned q beyond [lower, upper] by > 1e-12 (kinfk: every returned q; others: their successes)")
    print("fk rej / pin rej: the solver said success, kinfk's fk / pinocchio puts the tip beyond the tolerance")
    print("\nnot run:")
    for out in outcomes:
        if out.skipped:
            print(f"  {out.name}: {out.skipped}")
    for reason in NOT_RUN:
        print(f"  {reason}")


def mark(passed: bool) -> str:
    return "PASS" if passed else "FAIL"


def targets(outcomes: list[Outcome], n: int) -> None:
    """Issue 27's targets, each PASS or FAIL: kinfk against TRAC-IK in this run, a line a chain."""
    print("\nissue 27 targets, kinfk against TRAC-IK in this run: solve rate (the lower of kinfk's single and batched)")
    print(">= TRAC-IK's own count of its successes and >= 99.9 %; single-target mean time <= 1/5 of TRAC-IK's")
    print("(speed-up: TRAC-IK's mean over kinfk's); no limit violation; no success rejected by fk or pinocchio:")
    header = f"  {'chain':<26}{'solved %':>9}{'goal %':>8}{'':>6}{'speed-up':>10}{'':>6}{'limit viol':>11}{'':>6}{'rejected':>9}"
    print(header)
    panda_batch = None
    for out in outcomes:
        runs = {run.solver: run for run in out.runs}
        tracik, single, batch = runs.get(TRACIK), runs.get(KINFK), runs.get(KINFK_BATCH)
        if not (tracik and single and batch and single.times_s and tracik.times_s):
            continue
        goal = max(tracik.said, 99.9)
        rate = min(single.rate, batch.rate)  # the lower of kinfk's two
        speedup = tracik.mean_ms / single.mean_ms  # TRAC-IK's mean time a target over kinfk's
        bad = single.violations + batch.violations
        rejected = single.fk_rejects + batch.fk_rejects + (single.pin_rejects or 0) + (batch.pin_rejects or 0)
        print(
            f"  {out.name:<26}{rate:>9.2f}{goal:>8.2f}  {mark(rate >= goal)}{speedup:>9.2f}x  {mark(speedup >= 5.0)}"
            f"{bad:>11}  {mark(bad == 0)}{rejected:>9}  {mark(rejected == 0)}"
        )
        if out.name == "panda" and batch.batch_s is not None:
            panda_batch = batch.batch_s
    if panda_batch is not None and n >= 10_000:
        print(
            f"  panda: a batch of {n:,} targets in {panda_batch:.3f} s (goal: 10,000 under 0.5 s)  {mark(panda_batch * 10_000 / n < 0.5)}"
        )
    elif panda_batch is not None:
        print(f"  panda: a batch of {n:,} targets in {panda_batch:.3f} s (the goal, 10,000 under 0.5 s, needs --targets 10000)")


def versions() -> str:
    found = []
    for dist in ("pytracik", "ikpy", "pin", "example-robot-data"):
        try:
            found.append(f"{dist} {importlib.metadata.version(dist)}")
        except importlib.metadata.PackageNotFoundError:
            found.append(f"{dist} not installed")
    return ", ".join(found)


def git_state() -> str:
    try:
        head = subprocess.run(
            ["git", "-C", str(REPO), "rev-parse", "--short", "HEAD"], capture_output=True, text=True, check=True
        )
        dirty = subprocess.run(
            ["git", "-C", str(REPO), "status", "--porcelain", "kinfk"], capture_output=True, text=True, check=True
        )
        changed = [line[3:] for line in dirty.stdout.splitlines()]
        return head.stdout.strip() + (f" (uncommitted in kinfk/: {', '.join(changed)})" if changed else "")
    except (OSError, subprocess.CalledProcessError):
        return "?"


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument(
        "--targets", type=int, metavar="N", help=f"targets a chain (default {N_TARGETS:,}; {N_QUICK} with --quick)"
    )
    parser.add_argument("--quick", action="store_true", help=f"a smoke run: {N_QUICK} targets a chain, 20 for ikpy")
    parser.add_argument("--robots", nargs="+", metavar="NAME", choices=[c[0] for c in CHAINS], help="only these chains")
    parser.add_argument(
        "--ikpy-targets", type=int, default=N_IKPY, metavar="N", help=f"ikpy's targets a chain (default {N_IKPY})"
    )
    parser.add_argument("--ikpy-budget", type=float, default=IKPY_BUDGET_S, metavar="S", help="ikpy's seconds a chain")
    parser.add_argument("--no-ikpy", action="store_true", help="leave ikpy out")
    parser.add_argument(
        "--single-budget",
        type=float,
        default=float("inf"),
        metavar="S",
        help="kinfk's single-target loop: at most S seconds a chain (its first targets; default: every target)",
    )
    parser.add_argument("--no-strict", action="store_true", help=f"leave out the second TRAC-IK run ({TRACIK_STRICT})")
    args = parser.parse_args(argv)
    if args.targets is None:
        args.targets = N_QUICK if args.quick else N_TARGETS
    if args.quick:
        args.ikpy_targets = min(args.ikpy_targets, 20)
    if args.targets < 1:
        parser.error("--targets must be at least 1")
    started = time.perf_counter()
    print(
        f"kinfk bench_ik: python {platform.python_version()}, kinfk from {pathlib.Path(kinfk.__file__).parent} at {git_state()}"
    )
    print(f"kinfk kernel: {solver.kernel_description()}; numpy {np.__version__}; {versions()}")
    print(f"{os.cpu_count()} CPUs ({len(os.sched_getaffinity(0))} usable); load average at start {os.getloadavg()[0]:.2f}")
    print(
        f"protocol: {args.targets:,} random configurations a chain within the limits (seed {SEED}), seeded from mid-limit,"
        f" 6-D pose at {TOLERANCE:g}, TRAC-IK timeout {TRACIK_TIMEOUT_S * 1e3:g} ms (Speed)"
    )
    outcomes = []
    for name, locator, base, tip in CHAINS:
        if args.robots and name not in args.robots:
            continue
        print(f"  {name} ...", flush=True)
        outcomes.append(bench_chain(name, locator, base, tip, args))
    report(outcomes)
    targets(outcomes, args.targets)
    print(f"\nload average at end {os.getloadavg()[0]:.2f}; took {time.perf_counter() - started:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
