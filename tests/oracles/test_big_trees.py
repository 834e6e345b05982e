"""Very large trees (issue 11): a long chain and a wide tree through every subcommand, as real processes.

The robots are generated here (see :func:`write_chain`, :func:`write_wide`), so every expected
line, count and pose is written out from what the generator puts in the file, not produced by
kinfk. Memory is asserted only loosely, as each process's own peak resident set under a generous
ceiling (read inside each child: ``VmHWM``); time is never asserted (scripts/big_trees.py measures it).
"""

from __future__ import annotations

import csv
import json
import math
import os
import subprocess
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from kinfk.cli import main
from kinfk.cli.commands.info import NAMES_SHOWN
from kinfk.cli.commands.tree import MAX_INDENT
from kinfk.solver import kernel_description

from conftest import PRINT_TOL, REPO, ROBOTS, kinfk_with_peak, peak_mb

CHAIN_LINKS = 20_000  # joints after the root of the chain
WIDE_CHILDREN = 200_000  # children of the wide tree's root
OFFSET_M = 0.125  # each child's origin along x: a power of two, so k * 0.125 is exact for every k here
THETA_RAD = 1e-4  # every chain joint in the --configs test (n * theta = 2 rad)
PEAK_RSS_CEILING_MB = 1024  # issue 11 measured 3.2 GB for `tree` on a 20,000-link chain
POSE_TOL = 1e-9  # metres: 20,000 rigid products in float64 drift by far less
LIMIT = '<limit lower="-3.14159" upper="3.14159" effort="10" velocity="1"/>'
LIMITS_TEXT = "[-3.14159, 3.14159] rad"


def write_chain(path: Path, n: int) -> None:
    """``link0`` and revolute joints ``j1 .. jn`` about +z, link k at (OFFSET_M, 0, 0) in link k-1."""
    with open(path, "w", encoding="utf-8") as out:
        out.write('<robot name="big_chain">\n<link name="link0"/>\n')
        for k in range(1, n + 1):
            out.write(
                f'<link name="link{k}"/><joint name="j{k}" type="revolute"><parent link="link{k - 1}"/>'
                f'<child link="link{k}"/><origin xyz="{OFFSET_M} 0 0"/><axis xyz="0 0 1"/>{LIMIT}</joint>\n'
            )
        out.write("</robot>\n")


def write_wide(path: Path, w: int) -> None:
    """``base`` with children ``c1 .. cw`` at (OFFSET_M, 0, 0): odd ones revolute about +z, even ones fixed."""
    with open(path, "w", encoding="utf-8") as out:
        out.write('<robot name="big_wide">\n<link name="base"/>\n')
        for k in range(1, w + 1):
            kind, extra = ("revolute", f'<axis xyz="0 0 1"/>{LIMIT}') if k % 2 else ("fixed", "")
            out.write(
                f'<link name="c{k}"/><joint name="j{k}" type="{kind}"><parent link="base"/>'
                f'<child link="c{k}"/><origin xyz="{OFFSET_M} 0 0"/>{extra}</joint>\n'
            )
        out.write("</robot>\n")


@dataclass(frozen=True)
class Run:
    returncode: int
    stdout: str
    stderr: str
    peak_mb: float  # the process's own maximum resident set


def run_all(commands: dict[str, list[str]], folder: Path) -> dict[str, Run]:
    """``python -m kinfk ARGS`` for each command, two at a time, each one's peak memory read inside it
    (conftest.PEAK_LAUNCHER: os.wait4's starts from this pytest process's resident set)."""
    results: dict[str, Run] = {}
    pending = list(commands.items())
    running: dict[int, tuple[str, subprocess.Popen[bytes]]] = {}
    while pending or running:
        while pending and len(running) < 2:
            label, args = pending.pop(0)
            with open(folder / f"{label}.out", "wb") as out, open(folder / f"{label}.err", "wb") as err:
                proc = subprocess.Popen(kinfk_with_peak(args, folder / f"{label}.peak"), stdout=out, stderr=err, cwd=REPO)
            running[proc.pid] = (label, proc)
        pid, status = os.waitpid(-1, 0)
        if pid not in running:  # a child of something else in this process
            continue
        label, proc = running.pop(pid)
        proc.returncode = os.waitstatus_to_exitcode(status)  # reaped here, so Popen does not wait again
        stdout, stderr = ((folder / f"{label}{ext}").read_text(encoding="utf-8") for ext in (".out", ".err"))
        results[label] = Run(proc.returncode, stdout, stderr, peak_mb(folder / f"{label}.peak"))
    return results


@pytest.fixture(scope="module")
def chain(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Run]:
    folder = tmp_path_factory.mktemp("chain")
    path, last = folder / "chain.urdf", f"link{CHAIN_LINKS}"
    write_chain(path, CHAIN_LINKS)
    configs = folder / "theta.csv"
    configs.write_text(
        ",".join(f"j{k}" for k in range(1, CHAIN_LINKS + 1)) + "\n" + ",".join([repr(THETA_RAD)] * CHAIN_LINKS) + "\n"
    )
    f = str(path)
    return run_all(
        {
            "check": ["check", f],
            "tree": ["tree", f],
            "info": ["info", f],
            "info-json": ["info", f, "--json"],
            "chain": ["chain", f, "--to", last],
            "chain-q": ["chain", f, "--to", last, "-q", f"j{CHAIN_LINKS // 2}=0.5"],
            "pose-json": ["pose", f, "--link", last, "--json"],
            "pose-configs": ["pose", f, "--link", last, "--configs", str(configs)],
            "pose-all": ["pose", f, "--all", "--csv"],
        },
        folder,
    )


@pytest.fixture(scope="module")
def wide(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Run]:
    folder = tmp_path_factory.mktemp("wide")
    path = folder / "wide.urdf"
    write_wide(path, WIDE_CHILDREN)
    f, last = str(path), f"c{WIDE_CHILDREN}"
    return run_all(
        {
            "tree": ["tree", f],
            "info-json": ["info", f, "--json"],
            "chain": ["chain", f, "--to", last, "-q", "j1=0.5"],
            "pose-json": ["pose", f, "--link", last, "--json"],
        },
        folder,
    )


def ok(run: Run, note: str = "") -> list[str]:
    """The lines of a run that succeeded within the memory ceiling, quietly or with one stderr
    line starting with ``note``."""
    if note:
        assert run.stderr.startswith(f"kinfk: {note}") and run.stderr.count("\n") == 1, run.stderr[:2000]
    else:
        assert run.stderr == "", run.stderr[-2000:]
    assert run.returncode == 0
    assert run.peak_mb < PEAK_RSS_CEILING_MB, f"peak resident memory {run.peak_mb:.0f} MB"
    return run.stdout.splitlines()


UNSET = "joints not given sit at 0: j1, j2, j3, "  # what pose and chain -q say of joints they set to 0


def chain_line(k: int) -> str:
    """The drawing of link k of the chain (depth k): k - 1 columns of spaces, at most MAX_INDENT, then its depth."""
    marker = f"… (depth {k}) " if k - 1 > MAX_INDENT else ""
    return " " * 4 * min(k - 1, MAX_INDENT) + f"{marker}└── link{k}  ← j{k}: revolute about +z, {LIMITS_TEXT}"


# --- tree ----------------------------------------------------------------------------------------
def test_tree_of_a_long_chain_caps_its_indentation(chain: dict[str, Run]) -> None:
    lines = ok(chain["tree"])
    assert len(lines) == 1 + 1 + CHAIN_LINKS  # the summary, the root, one line per joint
    assert lines[0] == f"big_chain: {CHAIN_LINKS + 1} links, {CHAIN_LINKS} degrees of freedom"
    assert lines[1] == "link0"
    for k in (1, 2, MAX_INDENT, MAX_INDENT + 1, MAX_INDENT + 2, CHAIN_LINKS // 2, CHAIN_LINKS):
        assert lines[1 + k] == chain_line(k)
    assert (
        lines[-1]
        == " " * 4 * MAX_INDENT
        + f"… (depth {CHAIN_LINKS}) └── link{CHAIN_LINKS}  ← j{CHAIN_LINKS}: revolute about +z, {LIMITS_TEXT}"
    )
    assert max(map(len, lines)) == len(lines[-1])  # no line is longer than the deepest one's


def test_tree_of_a_wide_tree(wide: dict[str, Run]) -> None:
    lines = ok(wide["tree"])
    assert len(lines) == 1 + 1 + WIDE_CHILDREN
    assert lines[0] == f"big_wide: {WIDE_CHILDREN + 1} links, {WIDE_CHILDREN // 2} degrees of freedom"
    assert lines[1:4] == ["base", f"├── c1  ← j1: revolute about +z, {LIMITS_TEXT}", "├── c2  ← j2: fixed"]
    assert lines[-1] == f"└── c{WIDE_CHILDREN}  ← j{WIDE_CHILDREN}: fixed"
    assert all(line.startswith("├── ") for line in lines[2:-1])


def test_max_indent_draws_deeper_links_with_their_depth(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["tree", str(ROBOTS / "quadruped.urdf"), "--max-indent", "1"]) == 0
    lines = capsys.readouterr().out.splitlines()
    # robots/quadruped.urdf: torso -> fl_hip -> fl_thigh -> fl_shank -> fl_foot, the first of four legs
    assert lines[2:6] == [
        "├── fl_hip  ← fl_hip_roll: revolute about +x, [-0.8, 0.8] rad",
        "│   └── fl_thigh  ← fl_hip_pitch: revolute about +y, [-1.6, 1.6] rad",
        "│   … (depth 3) └── fl_shank  ← fl_knee: revolute about +y, [-2.6, 2.6] rad",
        "│   … (depth 4) └── fl_foot  ← fl_foot_joint: fixed",
    ]
    assert lines[-1] == "    … (depth 4) └── hr_foot  ← hr_foot_joint: fixed"


@pytest.mark.parametrize("value", ["-1", "two"])
def test_max_indent_must_be_a_count(value: str, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["tree", str(ROBOTS / "quadruped.urdf"), "--max-indent", value])
    assert exc.value.code == 2 and "--max-indent" in capsys.readouterr().err


def test_tree_help_documents_the_cap(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        main(["tree", "--help"])
    text = capsys.readouterr().out
    assert f"the first {MAX_INDENT} levels are indented" in text and "… (depth 40) └── link40" in text


# --- check, info ---------------------------------------------------------------------------------
def test_check_accepts_the_chain(chain: dict[str, Run]) -> None:
    assert ok(chain["check"])[-1] == "kinfk check: 1 file, 0 errors, 0 warnings, 0 infos"


def test_info_of_a_long_chain_cuts_long_lists(chain: dict[str, Run]) -> None:
    rows = ok(chain["info"])
    first = ", ".join(f"j{k}" for k in range(1, NAMES_SHOWN + 1))
    assert f"dof     {CHAIN_LINKS}: {first}, … and {CHAIN_LINKS - NAMES_SHOWN:,} more (--json lists them all)" in rows
    assert f"links   {CHAIN_LINKS + 1}" in rows and f"joints  {CHAIN_LINKS}: {CHAIN_LINKS} revolute" in rows
    assert rows[-2:] == [f"tips    link{CHAIN_LINKS}", f"kernel  {kernel_description()}"]
    ok(chain["info-json"])
    info = json.loads(chain["info-json"].stdout)
    assert info["joint_names"] == [f"j{k}" for k in range(1, CHAIN_LINKS + 1)] and info["tips"] == [f"link{CHAIN_LINKS}"]


def test_info_json_of_a_wide_tree_lists_every_tip(wide: dict[str, Run]) -> None:
    ok(wide["info-json"])
    info = json.loads(wide["info-json"].stdout)
    assert info["links"] == WIDE_CHILDREN + 1 and info["root"] == "base"
    assert info["joints"] == {"revolute": WIDE_CHILDREN // 2, "fixed": WIDE_CHILDREN // 2}
    assert info["tips"] == [f"c{k}" for k in range(1, WIDE_CHILDREN + 1)]


# --- chain ---------------------------------------------------------------------------------------
def test_chain_to_the_tip_of_a_long_chain(chain: dict[str, Run]) -> None:
    lines = ok(chain["chain"])
    n = CHAIN_LINKS
    assert lines[0] == f"big_chain: chain link0 -> link{n}, W = link0, {n} joints"
    assert lines[1] == f"^W T_link{n} = " + " ".join(f"C_{i} R_z(φ_{i})" for i in range(1, n + 1))
    assert len(lines) == 2 + 4 * n  # per joint: a blank line, the joint, C_i and M_i
    assert lines[-3:] == [
        f"{n}. j{n}: link{n - 1} -> link{n}  (revolute about +z, {LIMITS_TEXT})",
        f"   C_{n}: xyz  {OFFSET_M:.6f}  0.000000  0.000000   rpy  0.000000  0.000000  0.000000",
        f"   M_{n} = R_z(φ_{n}), φ_{n} = j{n}",
    ]


def test_chain_partial_products_of_a_long_chain(chain: dict[str, Run]) -> None:
    lines = ok(chain["chain-q"], UNSET)
    n, k, phi = CHAIN_LINKS, CHAIN_LINKS // 2, 0.5
    printed = [line for line in lines if line.startswith("   ^W T_")]
    assert len(printed) == n
    # links 1..k lie k offsets along x; joint k turns what follows by phi about z
    x, y = k * OFFSET_M + (n - k) * OFFSET_M * math.cos(phi), (n - k) * OFFSET_M * math.sin(phi)
    head, _, numbers = printed[-1].partition(": xyz ")
    assert head == f"   ^W T_{n} (pose of link{n} in W)"
    xyz, rpy = (np.array([float(v) for v in part.split()]) for part in numbers.split("   rpy "))
    np.testing.assert_allclose(xyz, [x, y, 0.0], rtol=0, atol=PRINT_TOL)
    np.testing.assert_allclose(rpy, [0.0, 0.0, phi], rtol=0, atol=PRINT_TOL)
    assert printed[k - 2].startswith(
        f"   ^W T_{k - 1} (pose of link{k - 1} in W): xyz  {(k - 1) * OFFSET_M:.6f}  0.000000  0.000000"
    )


def test_chain_to_the_last_child_of_a_wide_tree(wide: dict[str, Run]) -> None:
    lines = ok(wide["chain"])
    assert lines[:2] == [f"big_wide: chain base -> c{WIDE_CHILDREN}, W = base, 1 joint", f"^W T_c{WIDE_CHILDREN} = C_1"]
    assert lines[-1] == f"   ^W r_O0O1 =  {OFFSET_M:.6f}  0.000000  0.000000  (the step this joint adds to ^W r)"


# --- pose ----------------------------------------------------------------------------------------
def test_pose_of_the_tip_is_n_offsets_along_x(chain: dict[str, Run]) -> None:
    ok(chain["pose-json"], UNSET)
    pose = json.loads(chain["pose-json"].stdout)["poses"][f"link{CHAIN_LINKS}"]
    # at q = 0 every R_z is the identity, so the tip is n offsets along x: exact in float64 (0.125 = 2^-3)
    assert pose["xyz"] == [CHAIN_LINKS * OFFSET_M, 0.0, 0.0]
    assert pose["quat_wxyz"] == [1.0, 0.0, 0.0, 0.0]


def test_pose_of_the_tip_with_every_joint_at_theta(chain: dict[str, Run]) -> None:
    ok(chain["pose-configs"])
    header, row = list(csv.reader(chain["pose-configs"].stdout.splitlines()))
    tip = f"link{CHAIN_LINKS}"
    assert header == [f"{tip}.{c}" for c in ("x", "y", "z", "qw", "qx", "qy", "qz")]
    values = np.array([float(v) for v in row])
    # sum over k < n of OFFSET (cos k theta, sin k theta): a geometric sum of unit complex numbers
    n, t = CHAIN_LINKS, THETA_RAD
    radius = OFFSET_M * math.sin(n * t / 2) / math.sin(t / 2)
    expected_xyz = [radius * math.cos((n - 1) * t / 2), radius * math.sin((n - 1) * t / 2), 0.0]
    np.testing.assert_allclose(values[:3], expected_xyz, rtol=0, atol=POSE_TOL)
    quat = np.array([math.cos(n * t / 2), 0.0, 0.0, math.sin(n * t / 2)])  # about z by n theta
    np.testing.assert_allclose(values[3:] * np.sign(values[3]), quat * np.sign(quat[0]), rtol=0, atol=POSE_TOL)


def test_pose_all_links_of_a_long_chain(chain: dict[str, Run]) -> None:
    lines = ok(chain["pose-all"], UNSET)
    assert len(lines) == 1 + CHAIN_LINKS + 1 and lines[0] == "link,x,y,z,qw,qx,qy,qz,roll,pitch,yaw"
    for k in (0, 1, CHAIN_LINKS // 3, CHAIN_LINKS):
        name, x, *rest = lines[1 + k].split(",")
        assert (
            name == f"link{k}"
            and float(x) == k * OFFSET_M
            and [float(v) for v in rest] == [0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
        )


def test_pose_of_the_last_child_of_a_wide_tree(wide: dict[str, Run]) -> None:
    ok(wide["pose-json"], "joints not given sit at 0: j1, j3, j5, ")
    pose = json.loads(wide["pose-json"].stdout)["poses"][f"c{WIDE_CHILDREN}"]
    assert pose["xyz"] == [OFFSET_M, 0.0, 0.0] and pose["quat_wxyz"] == [1.0, 0.0, 0.0, 0.0]
