"""The two kernels, compiled (kinfk/solver/_kernel.pyx, where built) and NumPy
(kinfk/solver/numpy_kernel.py), compute the same poses and refuse the same rows; ``kernel=`` and
KINFK_KERNEL choose between them
(the fallback where the compiled one is missing: tests/solver/test_install_without_compiler.py).

The agreement tests compare the kernels with each other (the oracle tests compare each with
yourdfpy and pinocchio): every example-robot-data robot at seeded random configurations, rows with
NaN or infinite joint values, links whose path skips a NaN column, floating and planar joints
(one set for every row or one per row), batches spanning several of the NumPy kernel's passes.
"""

from __future__ import annotations

import os
import pathlib
import platform
import re
import subprocess
import sys

import numpy as np
import pytest

import kinfk
from kinfk.solver import choice, numpy_kernel, protocol
from kinfk.solver.program import Program, compile_program, identity_motions

from conftest import KERNELS, ORACLE_TOL, REPO, ROBOTS, SEED, erd_id, erd_urdfs

needs_compiled = pytest.mark.skipif("compiled" not in KERNELS, reason="installed without the compiled kernel")
N_CONFIGS = 24
BAD_ROWS = {2: np.nan, 5: np.inf, 11: -np.inf}  # row -> the value put in one of its columns

# A planar and a floating joint, a mimic prismatic joint on a non-principal axis, a negative principal axis.
FREE_URDF = """<robot name="free">
<link name="ground"/><link name="puck"/><link name="flyer"/><link name="arm"/><link name="slider"/>
<joint name="plane" type="planar"><parent link="ground"/><child link="puck"/><origin xyz="1 2 0" rpy="0 0 0.3"/>
  <axis xyz="0.6 0 0.8"/></joint>
<joint name="fly" type="floating"><parent link="puck"/><child link="flyer"/><origin xyz="0 0 0.5"/></joint>
<joint name="elbow" type="revolute"><parent link="flyer"/><child link="arm"/><origin xyz="0.1 0 0" rpy="0.2 -0.4 1"/>
  <axis xyz="0 -1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
<joint name="slide" type="prismatic"><parent link="arm"/><child link="slider"/><axis xyz="0 0.6 0.8"/>
  <limit lower="-1" upper="1" effort="1" velocity="1"/><mimic joint="elbow" multiplier="0.5" offset="0.1"/></joint>
</robot>
"""


def on(kernel: str, path: pathlib.Path) -> kinfk.Robot:
    """``path`` loaded with its programs on ``kernel``."""
    return kinfk.load(path, kernel=kernel)


def configurations(robot: kinfk.Robot, n: int = N_CONFIGS) -> np.ndarray:
    lower, upper = robot.limits
    lower = np.where(np.isfinite(lower), lower, -np.pi)
    upper = np.where(np.isfinite(upper), upper, np.pi)
    return np.random.default_rng(SEED).uniform(lower, upper, size=(n, robot.dof))


def solve(program: Program, q: np.ndarray) -> tuple[int, np.ndarray]:
    """The kernel's own answer: rows reported bad, and the poses (free joints at identity)."""
    out = np.full((len(q), len(program.link_names), 4, 4), -7.0)
    return program.kernel.solve(q, identity_motions(len(program.free_joints)), out, 1), out


def assert_agree(a: np.ndarray, b: np.ndarray) -> None:
    np.testing.assert_allclose(a, b, rtol=0, atol=ORACLE_TOL)


# --- the one Kind ---------------------------------------------------------------------------------
def test_the_compiled_kernel_switches_on_the_numbers_of_kind() -> None:
    """The C constants of kinfk/solver/_kernel.h are kinfk.solver.protocol.Kind's numbers, name for
    name (the source; the built module checks the same when it loads, see the next test)."""
    text = (REPO / "kinfk" / "solver" / "_kernel.h").read_text()
    block = re.search(r"^enum \{(.*)\};$", text, re.MULTILINE)
    assert block is not None, "no `enum { ... };` line in kinfk/solver/_kernel.h"
    constants = dict(re.findall(r"KINFK_([A-Z_]+) = (\d+)", block.group(1)))
    assert {name: int(value) for name, value in constants.items()} == {k.name: k.value for k in protocol.Kind}


@needs_compiled
def test_the_compiled_module_checked_its_kinds_and_reexports_the_one_kind() -> None:
    from kinfk.solver import _kernel

    assert _kernel._C_KINDS == {k.name: k.value for k in protocol.Kind}
    assert _kernel.Kind is protocol.Kind
    assert isinstance(_kernel.OPENMP, bool)


def test_the_kernel_fixture_puts_every_program_on_its_kernel(kernel: str) -> None:
    robot = kinfk.load(ROBOTS / "ur5.urdf")
    program = robot._selection(("wrist_1_link",))[0]  # the program of a selection of links
    expected = choice.KERNELS[kernel]
    assert robot.kernel == kernel
    assert isinstance(robot._program.kernel, expected) and isinstance(program.kernel, expected)


# --- agreement ------------------------------------------------------------------------------------
@needs_compiled
@pytest.mark.parametrize("path", erd_urdfs(), ids=erd_id)
def test_the_kernels_agree_on_every_example_robot(path: pathlib.Path) -> None:
    try:
        compiled = on("compiled", path)
    except kinfk.InvalidRobotError:
        pytest.skip("kinfk refuses the file (tests/oracles/test_oracles.py asserts why)")
    numpy = on("numpy", path)
    Q = configurations(compiled)
    assert_agree(numpy.fk(Q).array, compiled.fk(Q).array)
    for q in Q[:3]:
        assert_agree(numpy.fk(q).array, compiled.fk(q).array)  # solve_lean
    tip = compiled.link_names[-1]
    assert_agree(numpy.pose(tip, Q), compiled.pose(tip, Q))
    assert_agree(numpy.pose(tip, Q[0]), compiled.pose(tip, Q[0]))  # pose_lean
    if compiled.dof == 0:
        return
    # NaN and infinite values: the same rows reported bad, the other rows' poses alike.
    for row, value in BAD_ROWS.items():
        Q[row, row % compiled.dof] = value
    bad_c, out_c = solve(compiled._program, Q)
    bad_n, out_n = solve(numpy._program, Q)
    assert bad_c == bad_n == (len(BAD_ROWS) if compiled._program.reads_every_joint else bad_c)
    good = [n for n in range(len(Q)) if n not in BAD_ROWS]
    assert_agree(out_n[good], out_c[good])
    q_bad = Q[2].copy()  # one configuration: neither lean path takes it (the general path explains)
    for robot in (compiled, numpy):
        kernel, dof = robot._program.kernel, robot.dof
        assert kernel.solve_lean(q_bad, dof) is None and kernel.pose_lean(q_bad, dof) is None


@needs_compiled
@pytest.mark.parametrize("name", ["planar_2r.urdf", "ur5.urdf", "gripper.urdf", "floating_base.urdf"])
def test_a_nan_in_a_column_off_the_path_is_no_bad_row_on_either_kernel(name: str) -> None:
    robot = kinfk.load(ROBOTS / name)
    first = robot.joint(robot.joint_names[0]).child  # one joint from the root: reads column 0 only
    Q = configurations(robot, 6)
    Q[:, 1:] = np.nan
    results = {}
    for kernel in ("compiled", "numpy"):
        program = compile_program(robot.model, [first], kernel=kernel)
        results[kernel] = solve(program, Q)
        assert not program.reads_every_joint
    assert results["compiled"][0] == results["numpy"][0] == 0
    assert_agree(results["numpy"][1], results["compiled"][1])


@needs_compiled
def test_free_joints_agree_one_set_for_every_row_or_one_per_row(tmp_path: pathlib.Path) -> None:
    path = tmp_path / "free.urdf"
    path.write_text(FREE_URDF)
    robots = {kernel: on(kernel, path) for kernel in ("compiled", "numpy")}
    rng = np.random.default_rng(SEED)
    Q = configurations(robots["compiled"])
    angle = rng.uniform(-np.pi, np.pi, size=(len(Q), 3))
    T_fly = np.array([kinfk.transforms.from_xyz_rpy(rng.uniform(-1, 1, 3), a) for a in angle])
    planar = rng.uniform(-2, 2, size=(len(Q), 3))
    cases = [
        {"floating": {"fly": T_fly}, "planar": {"plane": planar}},  # one per row
        {"floating": {"fly": T_fly[0]}, "planar": {"plane": planar[0]}},  # one for every row
        {"planar": {"plane": planar}},  # the floating joint at identity
        {},
    ]
    for free in cases:
        assert_agree(robots["numpy"].fk(Q, **free).array, robots["compiled"].fk(Q, **free).array)
        assert_agree(robots["numpy"].fk(Q[0]).array, robots["compiled"].fk(Q[0]).array)


@needs_compiled
def test_a_batch_over_several_numpy_passes_equals_the_compiled_batch(monkeypatch: pytest.MonkeyPatch) -> None:
    path = ROBOTS / "floating_base.urdf"
    compiled = on("compiled", path)
    monkeypatch.setattr(numpy_kernel, "CHUNK", 5)  # 23 rows: passes of 5, 5, 5, 5 and 3
    numpy = on("numpy", path)
    assert isinstance(numpy._program.kernel, numpy_kernel.Kernel) and numpy._program.kernel.per_pass == 5
    rng = np.random.default_rng(SEED)
    Q = configurations(compiled, 23)
    bases = np.array([kinfk.transforms.from_xyz_rpy(rng.uniform(-1, 1, 3), rng.uniform(-3, 3, 3)) for _ in Q])
    assert_agree(numpy.fk(Q, floating={"base_joint": bases}).array, compiled.fk(Q, floating={"base_joint": bases}).array)
    Q[17, 0] = np.nan  # in the fourth pass
    assert solve(numpy._program, Q)[0] == solve(compiled._program, Q)[0] == 1


def test_a_big_tree_takes_fewer_configurations_per_pass() -> None:
    links = 10**5
    arrays = (
        np.full(links, 0, dtype=np.intp), np.zeros(links, dtype=np.intc), np.tile(np.eye(4), (links, 1, 1)),
        np.zeros((links, 3)), np.full(links, -1, dtype=np.intp), np.zeros(links), np.zeros(links), np.full(links, -1, dtype=np.intp),
    )  # fmt: skip
    kernel = numpy_kernel.Kernel(*arrays, np.eye(4)[None])
    assert 12 * links * kernel.per_pass <= numpy_kernel.PASS_DOUBLES or kernel.per_pass == 1
    assert kernel.per_pass < numpy_kernel.CHUNK


def test_an_empty_batch_and_a_robot_without_joints(kernel: str) -> None:
    robot = kinfk.load(ROBOTS / "ur5.urdf")
    assert robot.fk(np.zeros((0, robot.dof))).array.shape == (0, len(robot.link_names), 4, 4)
    lone = kinfk.load_string('<robot name="r"><link name="a"/></robot>')
    np.testing.assert_array_equal(lone.fk(np.zeros(0)).array, np.eye(4)[None])


# --- choosing the kernel --------------------------------------------------------------------------
def python(code: str, **env: str) -> subprocess.CompletedProcess[str]:
    """``python -c CODE`` from the repository root, with KINFK_KERNEL as given (unset if not); an
    install without the compiled kernel is tested in tests/solver/test_install_without_compiler.py."""
    environ = {k: v for k, v in os.environ.items() if k not in ("KINFK_KERNEL", "PYTHONPATH")} | env
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO, env=environ, timeout=120)


def test_kinfk_kernel_numpy_selects_the_numpy_kernel_and_version_says_so() -> None:
    code = "import kinfk; from kinfk.cli import main; print(kinfk.load('robots/ur5.urdf').kernel); main(['--version'])"
    done = python(code, KINFK_KERNEL="numpy")
    assert done.returncode == 0, done.stderr
    assert done.stdout == f"numpy\nkinfk {kinfk.__version__} (kernel: numpy)\n"


@needs_compiled
def test_by_default_the_compiled_kernel_runs_and_version_says_so() -> None:
    from kinfk.solver import _kernel

    done = python("from kinfk.cli import main; main(['--version'])")
    openmp = "OpenMP, " if _kernel.OPENMP else ""
    cpu = "generic"  # the lanes are cloned for AVX2 and SSE2 on x86_64 Linux only (kinfk/solver/_kernel.h)
    if sys.platform.startswith("linux") and platform.machine() == "x86_64":
        cpu = "AVX2" if "avx2" in pathlib.Path("/proc/cpuinfo").read_text().split() else "SSE2"
    trig = f"{_kernel.TRIG} sin/cos"  # kinfk's (kinfk/solver/_kernel_trig.h), or libm's where built with KINFK_TRIG=libm
    assert done.stdout == f"kinfk {kinfk.__version__} (kernel: compiled, {openmp}4 lanes {cpu}, {trig})\n", done.stderr


def test_an_unknown_kinfk_kernel_is_one_line_naming_the_choices_and_exit_2() -> None:
    """import kinfk still works (so --version can say which kernel runs); posing a robot says what is wrong."""
    done = python(
        "import kinfk; from kinfk.cli import main; raise SystemExit(main(['pose', 'robots/ur5.urdf']))", KINFK_KERNEL="fast"
    )
    assert done.returncode == 2, done.stderr
    assert done.stderr == (
        "kinfk: KINFK_KERNEL='fast': expected 'compiled' or 'numpy', or unset for the compiled kernel where built\n"
    )
