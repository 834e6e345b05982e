"""``kinfk chain``: one path in the lecture's notation (Savin, "3D linkages", Lecture 3).

The partial products ^W T_i it prints are checked against a hand computation written here: the
constant offsets C_i copied from the URDF files' ``<origin>``s, R_x / R_y / R_z from the lecture's
eqs. (17)-(19), multiplied in order as in eq. (14), and positions summed as in eq. (16).
"""

from __future__ import annotations

import math
import re
import shlex

import numpy as np
import pytest

import kinfk
from kinfk.cli import main

from conftest import PRINT_TOL, REPO, ROBOTS, SEED, one_line, run_cli

LECTURE = str(ROBOTS / "lecture_chain.urdf")
LINEAR = str(ROBOTS / "linear_axis.urdf")
FLOATING = str(ROBOTS / "floating_base.urdf")
GRIPPER = str(ROBOTS / "gripper.urdf")
QUADRUPED = str(ROBOTS / "quadruped.urdf")

EXAMPLE_LINE = r"^(?:\s+|examples?: )(kinfk {command} .*)$"  # an example command in --help (not the usage line)
MATRIX_ROW = re.compile(r"^\s+\[(.*) \]$")

# robots/lecture_chain.urdf: (joint, origin xyz, origin rpy, moves about x?)
LECTURE_JOINTS = (
    ("joint1", (0.0, 0.0, 0.3), (0.0, 0.0, 0.5), True),
    ("joint2", (0.0, 0.4, 0.1), (0.2, 0.0, 0.0), True),
    ("joint3", (0.0, 0.35, 0.0), (0.0, 0.3, -0.4), True),
    ("tool_joint", (0.0, 0.2, 0.0), (0.0, 0.0, 0.0), False),
)
LECTURE_PRODUCT = "^W T_tool = C_1 R_x(φ_1) C_2 R_x(φ_2) C_3 R_x(φ_3) C_4"
LECTURE_CONFIGS = [(0.3, -0.7, 1.1), (-2.5, 0.05, 3.0)]  # radians, within [-pi, pi]

QUADRUPED_CLIMB = ("fl_foot_joint", "fl_knee", "fl_hip_pitch", "fl_hip_roll")
QUADRUPED_DESCEND = ("hr_hip_roll", "hr_hip_pitch", "hr_knee", "hr_foot_joint")
QUADRUPED_PRODUCT = (
    "^W T_hr_foot = (C_1)⁻¹ (C_2 R_y(φ_2))⁻¹ (C_3 R_y(φ_3))⁻¹ (C_4 R_x(φ_4))⁻¹ C_5 R_x(φ_5) C_6 R_y(φ_6) C_7 R_y(φ_7) C_8"
)


# --- the hand computation ------------------------------------------------------------------------
def R_x(phi: float) -> np.ndarray:  # lecture eq. (17)
    return np.array([[1, 0, 0], [0, math.cos(phi), -math.sin(phi)], [0, math.sin(phi), math.cos(phi)]])


def R_y(phi: float) -> np.ndarray:  # lecture eq. (18)
    return np.array([[math.cos(phi), 0, math.sin(phi)], [0, 1, 0], [-math.sin(phi), 0, math.cos(phi)]])


def R_z(phi: float) -> np.ndarray:  # lecture eq. (19)
    return np.array([[math.cos(phi), -math.sin(phi), 0], [math.sin(phi), math.cos(phi), 0], [0, 0, 1]])


def homogeneous(R: np.ndarray | None = None, p: tuple[float, ...] | np.ndarray = (0.0, 0.0, 0.0)) -> np.ndarray:
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    T[:3, 3] = p
    return T


def C(xyz: tuple[float, float, float], rpy: tuple[float, float, float]) -> np.ndarray:
    """A URDF <origin>: translation xyz, rotation R_z(yaw) R_y(pitch) R_x(roll)."""
    roll, pitch, yaw = rpy
    return homogeneous(R_z(yaw) @ R_y(pitch) @ R_x(roll), xyz)


def lecture_partial_products(phis: tuple[float, ...]) -> list[np.ndarray]:
    """^W T_i = ^W T_(i-1) C_i R_x(φ_i), lecture eq. (14) with the parametrization C_i R_x(φ_i)."""
    products, T = [], np.eye(4)
    angles = iter(phis)
    for _, xyz, rpy, moves in LECTURE_JOINTS:
        T = T @ C(xyz, rpy) @ (homogeneous(R_x(next(angles))) if moves else np.eye(4))
        products.append(T)
    return products


def rigid_inverse(T: np.ndarray) -> np.ndarray:
    R, p = T[:3, :3], T[:3, 3]
    return homogeneous(R.T, -R.T @ p)


# --- reading the output --------------------------------------------------------------------------
def partial_products(out: str) -> list[tuple[str, np.ndarray]]:
    """Every printed ``^W T_i (pose of LINK in W)`` with the 4x4 printed under it, in order."""
    lines = out.splitlines()
    found: list[tuple[str, np.ndarray]] = []
    for k, line in enumerate(lines):
        match = re.match(rf"^   \^W T_{len(found) + 1} \(pose of (\S+) in W\): xyz ", line)
        if match:
            rows = [MATRIX_ROW.match(lines[k + 1 + r]) for r in range(4)]
            found.append((match.group(1), np.array([[float(v) for v in row.group(1).split()] for row in rows if row])))
    return found


def steps(out: str) -> np.ndarray:
    """The printed ``^W r_O(i-1)O(i)`` vectors, (n, 3)."""
    found = re.findall(r"^   \^W r_O(\d+)O(\d+) = (.*?)  \(", out, re.MULTILINE)
    assert [(int(a), int(b)) for a, b, _ in found] == [(i, i + 1) for i in range(len(found))]
    return np.array([[float(v) for v in text.split()] for _, _, text in found])


def step_headers(out: str) -> list[str]:
    """Joint names of the numbered steps ``i. joint: parent -> child``, in order."""
    return re.findall(r"^\d+\. (\S+): ", out, re.MULTILINE)


def m_lines(out: str) -> list[str]:
    return [line.strip() for line in out.splitlines() if line.startswith("   M_")]


# --- help, exit codes ----------------------------------------------------------------------------
def test_help_exits_0_and_its_examples_run(capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["chain", "--help"])
    assert exc.value.code == 0
    text = capsys.readouterr().out
    examples = [m.group(1) for m in re.finditer(EXAMPLE_LINE.format(command="chain"), text, re.MULTILINE)]
    assert len(examples) >= 3
    monkeypatch.chdir(REPO)  # the examples use paths relative to the repository
    for example in examples:
        assert main(shlex.split(example)[1:]) == 0, example


def test_help_through_a_subprocess() -> None:
    result = run_cli("chain", "--help")
    assert result.returncode == 0 and result.stderr == ""
    assert "  kinfk chain robots/lecture_chain.urdf --to tool" in result.stdout.splitlines()


@pytest.mark.parametrize("option", ["--to", "--from"])
def test_unknown_link_exits_2_with_a_suggestion(option: str, capsys: pytest.CaptureFixture[str]) -> None:
    args = ["--to", "tol"] if option == "--to" else ["--to", "tool", "--from", "lnk2"]
    assert main(["chain", LECTURE, *args]) == 2
    captured = capsys.readouterr()
    suggestion = "did you mean 'tool'" if option == "--to" else "did you mean 'link2'"
    assert one_line(captured.err) and suggestion in captured.err and captured.out == ""


def test_missing_to_is_an_argparse_error(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["chain", LECTURE])
    assert exc.value.code == 2
    assert "the following arguments are required: --to" in capsys.readouterr().err


# --- the lecture chain ---------------------------------------------------------------------------
def test_lecture_chain_product_line(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["chain", LECTURE, "--to", "tool"]) == 0
    captured = capsys.readouterr()
    lines = captured.out.splitlines()
    assert lines[0] == "lecture_chain: chain base -> tool, W = base, 4 joints"
    assert lines[1] == LECTURE_PRODUCT
    assert step_headers(captured.out) == [name for name, *_ in LECTURE_JOINTS]
    assert m_lines(captured.out) == [f"M_{i} = R_x(φ_{i}), φ_{i} = joint{i}" for i in (1, 2, 3)]
    assert partial_products(captured.out) == [] and captured.err == ""  # no -q: no numbers


def test_lecture_chain_prints_each_origin(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["chain", LECTURE, "--to", "tool", "--matrix"]) == 0
    out = capsys.readouterr().out
    printed = [np.array([[float(v) for v in m.group(1).split()]]) for m in map(MATRIX_ROW.match, out.splitlines()) if m]
    matrices = np.concatenate(printed).reshape(len(LECTURE_JOINTS), 4, 4)
    for k, (name, xyz, rpy, _) in enumerate(LECTURE_JOINTS):
        np.testing.assert_allclose(matrices[k], C(xyz, rpy), rtol=0, atol=PRINT_TOL, err_msg=name)


@pytest.mark.parametrize("phis", LECTURE_CONFIGS, ids=["config-a", "config-b"])
def test_lecture_chain_partial_products_match_the_hand_computation(
    phis: tuple[float, ...], capsys: pytest.CaptureFixture[str]
) -> None:
    q_args = [arg for k, phi in enumerate(phis, start=1) for arg in ("-q", f"joint{k}={phi!r}")]
    assert main(["chain", LECTURE, "--to", "tool", *q_args]) == 0
    captured = capsys.readouterr()
    assert captured.err == ""
    printed = partial_products(captured.out)
    assert [link for link, _ in printed] == ["link1", "link2", "link3", "tool"]
    for i, ((link, T_printed), T_hand) in enumerate(zip(printed, lecture_partial_products(phis), strict=True), start=1):
        np.testing.assert_allclose(T_printed, T_hand, rtol=0, atol=PRINT_TOL, err_msg=f"^W T_{i} ({link})")
    assert m_lines(captured.out) == [f"M_{i} = R_x(φ_{i}), φ_{i} = joint{i} = {phi:.6g}" for i, phi in enumerate(phis, start=1)]


@pytest.mark.parametrize("phis", LECTURE_CONFIGS, ids=["config-a", "config-b"])
def test_lecture_chain_steps_sum_to_the_tool_position(phis: tuple[float, ...], capsys: pytest.CaptureFixture[str]) -> None:
    q_args = [arg for k, phi in enumerate(phis, start=1) for arg in ("-q", f"joint{k}={phi!r}")]
    assert main(["chain", LECTURE, "--to", "tool", *q_args]) == 0
    printed_steps = steps(capsys.readouterr().out)
    hand = lecture_partial_products(phis)
    # eq. (15): each step is the joint's origin offset turned into W by the parent's orientation ^W T_(i-1)
    previous = [np.eye(4), *hand[:-1]]
    for i, (step, T_parent, (_, xyz, _, _)) in enumerate(zip(printed_steps, previous, LECTURE_JOINTS, strict=True), start=1):
        np.testing.assert_allclose(step, T_parent[:3, :3] @ np.array(xyz), rtol=0, atol=PRINT_TOL, err_msg=f"step {i}")
    # eq. (16): ^W r_K = ^W r_O1 + ^W r_O1O2 + ^W r_O2O3 + ^W r_O3K
    np.testing.assert_allclose(printed_steps.sum(axis=0), hand[-1][:3, 3], rtol=0, atol=len(printed_steps) * PRINT_TOL)


# --- other motions -------------------------------------------------------------------------------
def test_linear_axis_prismatic_terms_and_negative_axis(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["chain", LINEAR, "--to", "tool"]) == 0
    out = capsys.readouterr().out
    assert out.splitlines()[1] == "^W T_tool = C_1 T_x(d_1) C_2 T_z(d_2) C_3 R_z(-φ_3) C_4"
    assert m_lines(out) == ["M_1 = T_x(d_1), d_1 = x_axis", "M_2 = T_z(d_2), d_2 = z_axis", "M_3 = R_z(-φ_3), φ_3 = head_yaw"]


def test_linear_axis_partial_products_match_the_hand_computation(capsys: pytest.CaptureFixture[str]) -> None:
    d1, d2, phi3 = 0.5, 0.2, 0.4
    assert main(["chain", LINEAR, "--to", "tool", "-q", f"x_axis={d1}", "-q", f"z_axis={d2}", "-q", f"head_yaw={phi3}"]) == 0
    # robots/linear_axis.urdf origins, then T_x(d_1), T_z(d_2) and, for axis -z, R_z(-φ_3)
    T1 = homogeneous(p=(0, 0, 0.05)) @ homogeneous(p=(d1, 0, 0))
    T2 = T1 @ homogeneous(p=(0, 0, 0.1)) @ homogeneous(p=(0, 0, d2))
    T3 = T2 @ homogeneous(p=(0, 0, 0.6)) @ homogeneous(R_z(-phi3))
    T4 = T3 @ homogeneous(p=(0.1, 0, 0.03))
    printed = partial_products(capsys.readouterr().out)
    assert [link for link, _ in printed] == ["carriage", "column", "head", "tool"]
    for (link, T_printed), T_hand in zip(printed, (T1, T2, T3, T4), strict=True):
        np.testing.assert_allclose(T_printed, T_hand, rtol=0, atol=PRINT_TOL, err_msg=link)


def test_floating_base_non_principal_axis(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["chain", FLOATING, "--to", "camera"]) == 0
    out = capsys.readouterr().out
    assert out.splitlines()[1] == "^W T_camera = C_1 M_1 C_2 R_axis(φ_2)"
    assert "M_2 = R_axis(φ_2), φ_2 = camera_tilt" in m_lines(out)
    assert "(revolute about (0, 0.6, 0.8), [-2, 2] rad)" in out


def test_floating_joint_value_source_says_something(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["chain", FLOATING, "--to", "camera", "-q", "camera_tilt=0.2", "-q", "arm_joint=0"]) == 0
    captured = capsys.readouterr()
    assert "base_joint = base_joint" not in captured.out
    assert "identity" in captured.out + captured.err


@pytest.mark.parametrize(
    ("link", "term", "source", "d"),
    [
        ("right_finger", "T_y(d_2)", "-1 × left_finger_joint + 0", -1 * 0.02 + 0),
        ("thumb", "T_x(d_2)", "-0.5 × left_finger_joint + 0.01", 0.5 * (-1 * 0.02 + 0) + 0.01),
    ],
)
def test_gripper_mimic_value_source(link: str, term: str, source: str, d: float, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["chain", GRIPPER, "--to", link]) == 0
    assert m_lines(capsys.readouterr().out)[-1] == f"M_2 = {term}, d_2 = {source}"
    wrist = 0.3
    assert main(["chain", GRIPPER, "--to", link, "-q", "left_finger_joint=0.02", "-q", f"wrist={wrist}"]) == 0
    out = capsys.readouterr().out
    assert m_lines(out)[-1] == f"M_2 = {term}, d_2 = {source} = {d:.6g}"
    # robots/gripper.urdf: wrist origin (0, 0, 0.04) about +z; the finger / thumb origin, then its slide
    offset, axis = ((0, -0.01, 0.04), np.array([0, 1, 0])) if link == "right_finger" else ((0.04, 0, 0.02), np.array([1, 0, 0]))
    T_hand = homogeneous(R_z(wrist), (0, 0, 0.04)) @ homogeneous(p=offset) @ homogeneous(p=d * axis)
    *_, (last, T_printed) = partial_products(out)
    assert last == link
    np.testing.assert_allclose(T_printed, T_hand, rtol=0, atol=PRINT_TOL)


# --- --from --------------------------------------------------------------------------------------
def test_from_climbs_with_inverted_factors_then_descends(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["chain", QUADRUPED, "--from", "fl_foot", "--to", "hr_foot"]) == 0
    out = capsys.readouterr().out
    lines = out.splitlines()
    assert lines[0] == "quadruped: chain fl_foot -> hr_foot, W = fl_foot, 8 joints"
    assert lines[1] == QUADRUPED_PRODUCT
    assert step_headers(out) == [*QUADRUPED_CLIMB, *QUADRUPED_DESCEND]


def test_from_last_partial_product_is_the_relative_pose(capsys: pytest.CaptureFixture[str]) -> None:
    robot = kinfk.load(QUADRUPED)
    lower, upper = robot.limits
    q = np.random.default_rng(SEED).uniform(lower, upper)
    q_args = [arg for name, v in zip(robot.joint_names, q, strict=True) for arg in ("-q", f"{name}={float(v)!r}")]
    assert main(["chain", QUADRUPED, "--from", "fl_foot", "--to", "hr_foot", *q_args]) == 0
    captured = capsys.readouterr()
    assert captured.err == ""
    printed = partial_products(captured.out)
    # climbing reaches each joint's parent, descending each joint's child
    assert [link for link, _ in printed] == [
        "fl_shank",
        "fl_thigh",
        "fl_hip",
        "torso",
        "hr_hip",
        "hr_thigh",
        "hr_shank",
        "hr_foot",
    ]
    T_root = robot.fk(q)
    for link, T_printed in printed:
        expected = rigid_inverse(T_root["fl_foot"]) @ T_root[link]
        np.testing.assert_allclose(T_printed, expected, rtol=0, atol=PRINT_TOL, err_msg=link)
    np.testing.assert_allclose(steps(captured.out).sum(axis=0), printed[-1][1][:3, 3], rtol=0, atol=len(printed) * PRINT_TOL)


@pytest.mark.parametrize("q_args", [[], ["-q", "fl_knee=1"]], ids=["symbolic", "with-q"])
def test_from_a_link_to_itself_is_the_identity(q_args: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["chain", QUADRUPED, "--from", "fl_foot", "--to", "fl_foot", *q_args]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines == ["quadruped: chain fl_foot -> fl_foot, W = fl_foot, 0 joints", "^W T_fl_foot = I"]


# --- --velocity ----------------------------------------------------------------------------------
VELOCITY_COLUMN = re.compile(r"^   J_(\S+) = (.*?):  v (.*?)   ω (.*)$", re.MULTILINE)
VELOCITY_STEP = re.compile(r"^(\d+)\. (\S+): a_\1 (.*?)   o_\1 (.*?)(?:   \(.*\))?$", re.MULTILINE)
LEVER = re.compile(r"^   a_(\d+) × \(p − o_\1\) = (.*)$", re.MULTILINE)
# A leader and its mimic follower on one path: J_leader = own term + multiplier × the follower's.
MIMIC_CHAIN = """<robot name="mimic_chain">
<link name="base"/><link name="a"/><link name="b"/><link name="tip"/>
<joint name="leader" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/>
<limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
<joint name="follower" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0.4 0 0"/><axis xyz="0 1 0"/>
<limit lower="-3" upper="3" effort="1" velocity="1"/><mimic joint="leader" multiplier="-2" offset="0.1"/></joint>
<joint name="tip_joint" type="fixed"><parent link="b"/><child link="tip"/><origin xyz="0.3 0 0.1"/></joint>
</robot>
"""


def velocity_columns(out: str) -> dict[str, tuple[str, np.ndarray]]:
    """Every printed column ``J_NAME = SUM:  v ...   ω ...``: name -> (the sum, its 6 numbers)."""
    return {name: (total, np.array([float(x) for x in f"{v} {w}".split()])) for name, total, v, w in VELOCITY_COLUMN.findall(out)}


def assert_columns_equal_jacobian(out: str, path: str, link: str, q: np.ndarray) -> dict[str, tuple[str, np.ndarray]]:
    robot = kinfk.load(path)
    J = robot.jacobian(link, q)
    printed = velocity_columns(out)
    assert printed, out
    for name, (_, column) in printed.items():
        np.testing.assert_allclose(column, J[:, robot.joint_names.index(name)], rtol=0, atol=PRINT_TOL, err_msg=name)
    others = [k for k, name in enumerate(robot.joint_names) if name not in printed]
    assert not J[:, others].any()  # the columns not printed are the zero ones
    return printed


@pytest.mark.parametrize("phis", LECTURE_CONFIGS, ids=["config-a", "config-b"])
def test_velocity_axes_origins_and_columns(phis: tuple[float, ...], capsys: pytest.CaptureFixture[str]) -> None:
    q_args = [arg for k, phi in enumerate(phis, start=1) for arg in ("-q", f"joint{k}={phi!r}")]
    assert main(["chain", LECTURE, "--to", "tool", *q_args, "--velocity"]) == 0
    out = capsys.readouterr().out
    hand = lecture_partial_products(phis)
    p = hand[-1][:3, 3]
    printed_steps = VELOCITY_STEP.findall(out)
    assert [(int(i), name) for i, name, _, _ in printed_steps] == [(1, "joint1"), (2, "joint2"), (3, "joint3")]
    levers = dict(LEVER.findall(out))
    for (i, name, a, o), T in zip(printed_steps, hand, strict=False):
        # each joint moves about the x axis of its own frame (R_x), through that frame's origin
        a_hand, o_hand = T[:3, 0], T[:3, 3]
        np.testing.assert_allclose([float(x) for x in a.split()], a_hand, rtol=0, atol=PRINT_TOL, err_msg=name)
        np.testing.assert_allclose([float(x) for x in o.split()], o_hand, rtol=0, atol=PRINT_TOL, err_msg=name)
        lever = np.cross(a_hand, p - o_hand)
        np.testing.assert_allclose([float(x) for x in levers[i].split()], lever, rtol=0, atol=PRINT_TOL, err_msg=name)
        total, column = velocity_columns(out)[name]
        assert total == f"(a_{i} × (p − o_{i}); a_{i})"
        np.testing.assert_allclose(column, np.concatenate([lever, a_hand]), rtol=0, atol=2 * PRINT_TOL, err_msg=name)
    assert_columns_equal_jacobian(out, LECTURE, "tool", np.array(phis))


def test_velocity_without_q_is_at_zeros(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["chain", LECTURE, "--to", "tool", "--velocity"]) == 0
    out = capsys.readouterr().out
    assert partial_products(out) == []  # what chain prints without -q stays symbolic
    assert "velocity of tool's origin p in W at q (the -q values; joints not given: 0):" in out.splitlines()
    assert_columns_equal_jacobian(out, LECTURE, "tool", np.zeros(3))


def test_velocity_prismatic_has_no_omega_term(capsys: pytest.CaptureFixture[str]) -> None:
    q = np.array([0.5, 0.2, 0.4])
    assert (
        main(["chain", LINEAR, "--to", "tool", "-q", "x_axis=0.5", "-q", "z_axis=0.2", "-q", "head_yaw=0.4", "--velocity"]) == 0
    )
    out = capsys.readouterr().out
    assert "   v += a_1 ḋ_1  (prismatic: no ω term)" in out.splitlines()
    printed = assert_columns_equal_jacobian(out, LINEAR, "tool", q)
    assert printed["x_axis"][0] == "(a_1; 0)" and printed["head_yaw"][0] == "(a_3 × (p − o_3); a_3)"
    np.testing.assert_array_equal(printed["x_axis"][1], [1, 0, 0, 0, 0, 0])  # along +x of the rail
    np.testing.assert_array_equal(printed["z_axis"][1], [0, 0, 1, 0, 0, 0])


def test_velocity_mimic_follower_adds_to_its_leader(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["chain", GRIPPER, "--to", "thumb", "-q", "wrist=0.3", "-q", "left_finger_joint=0.02", "--velocity"]) == 0
    out = capsys.readouterr().out
    assert "(ḋ_2 = -0.5 × rate of left_finger_joint: mimic)" in out
    printed = assert_columns_equal_jacobian(out, GRIPPER, "thumb", np.array([0.3, 0.02]))
    assert printed["left_finger_joint"][0] == "-0.5 × (a_2; 0)"
    # thumb_joint slides along the palm's +x, turned by the wrist: -0.5 (cos 0.3, sin 0.3, 0)
    np.testing.assert_allclose(
        printed["left_finger_joint"][1], [-0.5 * math.cos(0.3), -0.5 * math.sin(0.3), 0, 0, 0, 0], atol=PRINT_TOL
    )


def test_velocity_leader_and_follower_on_one_path(tmp_path, capsys: pytest.CaptureFixture[str]) -> None:  # type: ignore[no-untyped-def]
    path = tmp_path / "mimic_chain.urdf"
    path.write_text(MIMIC_CHAIN)
    phi = 0.6
    assert main(["chain", str(path), "--to", "tip", "-q", f"leader={phi}", "--velocity"]) == 0
    out = capsys.readouterr().out
    printed = assert_columns_equal_jacobian(out, str(path), "tip", np.array([phi]))
    assert printed["leader"][0] == "(a_1 × (p − o_1); a_1) - 2 × (a_2 × (p − o_2); a_2)"
    # by hand: a_1 = z at the origin; a_2 = R_z(phi) y at o_2 = R_z(phi) (0.4, 0, 0), follower angle -2 phi + 0.1
    theta = -2 * phi + 0.1
    Rz = R_z(phi)
    o2 = Rz @ np.array([0.4, 0, 0])
    p = o2 + Rz @ R_y(theta) @ np.array([0.3, 0, 0.1])
    a1, a2 = np.array([0.0, 0, 1]), Rz @ np.array([0.0, 1, 0])
    expected = np.concatenate([np.cross(a1, p), a1]) - 2 * np.concatenate([np.cross(a2, p - o2), a2])
    np.testing.assert_allclose(printed["leader"][1], expected, rtol=0, atol=2 * PRINT_TOL)


def test_velocity_floating_joint_has_no_column(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["chain", FLOATING, "--to", "camera", "--floating", "base_joint=1,2,0.5,0,0,90deg", "-q", "camera_tilt=0.3"]
    assert main([*argv, "--velocity"]) == 0
    out = capsys.readouterr().out
    assert "1. base_joint: floating, no column (its value places the chain; its motion is not in q)" in out.splitlines()
    robot = kinfk.load(FLOATING)
    q = np.zeros(robot.dof)
    q[robot.joint_names.index("camera_tilt")] = 0.3
    J = robot.jacobian("camera", q, floating={"base_joint": kinfk.transforms.from_xyz_rpy([1, 2, 0.5], [0, 0, math.pi / 2])})
    column = velocity_columns(out)["camera_tilt"][1]
    np.testing.assert_allclose(column, J[:, robot.joint_names.index("camera_tilt")], rtol=0, atol=PRINT_TOL)
    assert "(1 other column of J is 0: its joint does not move camera)" in out


def test_velocity_needs_the_root_as_w(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["chain", QUADRUPED, "--from", "fl_foot", "--to", "hr_foot", "--velocity"]) == 2
    captured = capsys.readouterr()
    assert one_line(captured.err) and "--velocity: J is relative to the root 'torso'; drop --from fl_foot" in captured.err
    assert captured.out == ""
