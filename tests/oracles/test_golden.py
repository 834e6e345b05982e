"""Golden forward-kinematics values derived by hand, never produced by kinfk.

Every expected pose below is written out in plain numpy from a source outside kinfk:
the planar two-link closed form, the frame-sequence equations of Savin, "3D linkages"
(Fundamentals of Robotics, Lecture 3, eqs. (12)-(19)), the standard Denavit-Hartenberg
product for the UR5 (Universal Robots' published table), and Rodrigues' rotation formula.
The robots are the hand-written files in robots/; their numbers are repeated here on purpose,
so that a wrong origin in a file or a wrong convention in kinfk makes a test fail.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
import pytest

import kinfk

from conftest import ORACLE_TOL, ROBOTS, SEED

N_RANDOM = 25

PI = np.pi


# --- Plain numpy helpers, independent of kinfk ------------------------------------------


def rot_x(angle_rad: float) -> np.ndarray:
    """Lecture eq. (17): (3, 3) rotation about x."""
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(angle_rad: float) -> np.ndarray:
    """Lecture eq. (18): (3, 3) rotation about y."""
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(angle_rad: float) -> np.ndarray:
    """Lecture eq. (19): (3, 3) rotation about z."""
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rot_from_rpy(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """URDF <origin rpy>: fixed axes x, then y, then z, so R = Rz(yaw) Ry(pitch) Rx(roll)."""
    return rot_z(yaw) @ rot_y(pitch) @ rot_x(roll)


def rot_about_axis(axis: np.ndarray, angle_rad: float) -> np.ndarray:
    """Rodrigues' formula R = I + sin(q) K + (1 - cos(q)) K^2, K the cross-product matrix of a unit axis."""
    kx, ky, kz = axis
    K = np.array([[0.0, -kz, ky], [kz, 0.0, -kx], [-ky, kx, 0.0]])
    return np.eye(3) + np.sin(angle_rad) * K + (1.0 - np.cos(angle_rad)) * (K @ K)


def homogeneous(R: np.ndarray | None = None, p: npt.ArrayLike = (0.0, 0.0, 0.0)) -> np.ndarray:
    """(4, 4) transform [R p; 0 1]; R defaults to the identity."""
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    T[:3, 3] = p
    return T


def assert_close(actual: np.ndarray, expected: np.ndarray) -> None:
    np.testing.assert_allclose(actual, expected, rtol=0.0, atol=ORACLE_TOL)


def load(file_name: str) -> kinfk.Robot:
    return kinfk.load(ROBOTS / file_name)


# --- planar_2r: the textbook closed form -------------------------------------------------

L1, L2 = 1.0, 0.5  # robots/planar_2r.urdf: elbow origin x = 1.0, tool_joint origin x = 0.5
PI_LIMIT = 3.14159265358979  # the planar_2r joint limit, a hair inside pi


def planar_2r_T_base_tool(q1: float, q2: float) -> np.ndarray:
    """x = l1 cos q1 + l2 cos(q1 + q2), y = l1 sin q1 + l2 sin(q1 + q2), orientation Rz(q1 + q2)."""
    p = (L1 * np.cos(q1) + L2 * np.cos(q1 + q2), L1 * np.sin(q1) + L2 * np.sin(q1 + q2), 0.0)
    return homogeneous(rot_z(q1 + q2), p)


def test_planar_2r_names() -> None:
    robot = load("planar_2r.urdf")
    assert robot.joint_names == ("shoulder", "elbow")
    assert robot.root == "base"
    assert set(robot.link_names) == {"base", "link1", "link2", "tool"}


@pytest.mark.parametrize(
    ("q1", "q2", "tool_xyz"),
    [
        (0.0, 0.0, (1.5, 0.0, 0.0)),  # stretched along x
        (PI / 2, 0.0, (0.0, 1.5, 0.0)),  # stretched along y
        (0.0, PI / 2, (1.0, 0.5, 0.0)),  # elbow bent a right angle
        (PI_LIMIT, 0.0, (-1.5, 0.0, 0.0)),
        (PI / 2, -PI / 2, (0.5, 1.0, 0.0)),
        (0.0, PI_LIMIT, (0.5, 0.0, 0.0)),  # folded back onto itself
    ],
)
def test_planar_2r_textbook_values(q1: float, q2: float, tool_xyz: tuple[float, float, float]) -> None:
    Ts_base_link = load("planar_2r.urdf").fk(np.array([q1, q2]))
    assert_close(Ts_base_link["tool"][:3, 3], np.array(tool_xyz))
    assert_close(Ts_base_link["tool"][:3, :3], rot_z(q1 + q2))


def test_planar_2r_closed_form_at_random_configurations() -> None:
    robot = load("planar_2r.urdf")
    rng = np.random.default_rng(SEED)
    hand_picked = [(0.3, -1.1), (-2.5, 2.9), (1.0, 1.0), (PI_LIMIT, -PI_LIMIT)]
    for q1, q2 in [*hand_picked, *rng.uniform(-PI, PI, size=(N_RANDOM, 2))]:
        Ts_base_link = robot.fk(np.array([q1, q2]))
        assert_close(Ts_base_link["link1"], homogeneous(rot_z(q1)))
        assert_close(Ts_base_link["link2"], homogeneous(rot_z(q1 + q2), (L1 * np.cos(q1), L1 * np.sin(q1), 0.0)))
        assert_close(Ts_base_link["tool"], planar_2r_T_base_tool(q1, q2))


def test_planar_2r_dict_and_batch_inputs_match_closed_form() -> None:
    robot = load("planar_2r.urdf")
    qs = np.random.default_rng(SEED).uniform(-PI, PI, size=(N_RANDOM, 2))
    expected = np.stack([planar_2r_T_base_tool(q1, q2) for q1, q2 in qs])
    Ts_base_tool = robot.fk(qs)["tool"]
    assert Ts_base_tool.shape == (N_RANDOM, 4, 4)
    assert_close(Ts_base_tool, expected)
    q1, q2 = qs[0]
    assert_close(robot.fk({"elbow": q2, "shoulder": q1})["tool"], expected[0])


# --- lecture_chain: Savin, "3D linkages", eqs. (12)-(17) -----------------------------------

# Lecture notation. ^{T(i-1)} r_{O(i-1) O(i)} is the origin of joint i expressed in the parent
# frame (the URDF origin xyz), C_i the constant orientation offset (the URDF origin rpy), and
# the pin joints lie along x, so ^{T(i-1)} T_i = C_i R_x(phi_i).
LECTURE_R_O1 = np.array([0.0, 0.0, 0.3])  # ^W r_O1
LECTURE_R_O1O2 = np.array([0.0, 0.4, 0.1])  # ^T1 r_O1O2
LECTURE_R_O2O3 = np.array([0.0, 0.35, 0.0])  # ^T2 r_O2O3
LECTURE_R_O3K = np.array([0.0, 0.2, 0.0])  # ^T3 r_O3K, K the end-effector point (link "tool")
# joint3's rpy has pitch and yaw, so it also pins the order Rz(yaw) Ry(pitch) Rx(roll).
LECTURE_C = (rot_from_rpy(0.0, 0.0, 0.5), rot_from_rpy(0.2, 0.0, 0.0), rot_from_rpy(0.0, 0.3, -0.4))


def lecture_chain_by_hand(phi: np.ndarray) -> tuple[list[np.ndarray], list[np.ndarray], np.ndarray]:
    """Bases ^W T_1..3, origins ^W r_O1..3 and ^W r_K, following the lecture step by step."""
    # Eqs. (12)-(14): ^W T_(i+1) = ^W T_i ^Ti T_(i+1), with ^Ti T_(i+1) = C_(i+1) R_x(phi_(i+1)).
    W_T1 = LECTURE_C[0] @ rot_x(phi[0])
    W_T2 = W_T1 @ LECTURE_C[1] @ rot_x(phi[1])
    W_T3 = W_T2 @ LECTURE_C[2] @ rot_x(phi[2])
    # Eq. (15): ^W r_OiO(i+1) = ^W T_i ^Ti r_OiO(i+1).
    W_r_O1O2 = W_T1 @ LECTURE_R_O1O2
    W_r_O2O3 = W_T2 @ LECTURE_R_O2O3
    W_r_O3K = W_T3 @ LECTURE_R_O3K
    # Eq. (16): ^W r_K = ^W r_O1 + ^W r_O1O2 + ^W r_O2O3 + ^W r_O3K, and its partial sums.
    W_r_O2 = LECTURE_R_O1 + W_r_O1O2
    W_r_O3 = W_r_O2 + W_r_O2O3
    W_r_K = W_r_O3 + W_r_O3K
    return [W_T1, W_T2, W_T3], [LECTURE_R_O1, W_r_O2, W_r_O3], W_r_K


def test_lecture_chain_names() -> None:
    robot = load("lecture_chain.urdf")
    assert robot.joint_names == ("joint1", "joint2", "joint3")
    assert robot.root == "base"


def test_lecture_chain_matches_equation_16() -> None:
    robot = load("lecture_chain.urdf")
    rng = np.random.default_rng(SEED)
    hand_picked = [np.zeros(3), np.array([PI / 2, 0.0, 0.0]), np.array([0.4, -1.3, 2.2])]
    for phi in [*hand_picked, *rng.uniform(-PI, PI, size=(N_RANDOM, 3))]:
        W_T, W_r_O, W_r_K = lecture_chain_by_hand(phi)
        Ts_world_link = robot.fk(phi)
        for i, link in enumerate(("link1", "link2", "link3")):
            assert_close(Ts_world_link[link], homogeneous(W_T[i], W_r_O[i]))
        # The tool joint is fixed with no rotation, so K carries link3's basis ^W T_3.
        assert_close(Ts_world_link["tool"], homogeneous(W_T[2], W_r_K))


def test_lecture_chain_first_joint_turns_about_rotated_x() -> None:
    # Joint 1's x axis is the world x axis turned by C_1 = Rz(0.5): (cos 0.5, sin 0.5, 0).
    T_world_link1 = load("lecture_chain.urdf").fk(np.array([0.7, 0.0, 0.0]))["link1"]
    assert_close(T_world_link1[:3, 0], np.array([np.cos(0.5), np.sin(0.5), 0.0]))
    assert_close(T_world_link1[:3, 3], LECTURE_R_O1)


# --- ur5: the standard DH product ----------------------------------------------------------

# Universal Robots, "DH parameters for calculations of kinematics and dynamics", UR5 (CB3).
UR5_D = (0.089159, 0.0, 0.0, 0.10915, 0.09465, 0.0823)
UR5_A = (0.0, -0.425, -0.39225, 0.0, 0.0, 0.0)
UR5_ALPHA = (PI / 2, 0.0, 0.0, PI / 2, -PI / 2, 0.0)
UR5_JOINTS = ("shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint", "wrist_3_joint")
UR5_LINKS = ("shoulder_link", "upper_arm_link", "forearm_link", "wrist_1_link", "wrist_2_link", "wrist_3_link")


def translation(x: float, y: float, z: float) -> np.ndarray:
    return homogeneous(np.eye(3), (x, y, z))


def dh(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """Standard (distal) DH: A = Rz(theta) Tz(d) Tx(a) Rx(alpha)."""
    return homogeneous(rot_z(theta)) @ translation(0.0, 0.0, d) @ translation(a, 0.0, 0.0) @ homogeneous(rot_x(alpha))


def ur5_dh_frames(theta: np.ndarray) -> list[np.ndarray]:
    """DH frames 0..6: T_0 = I, T_i = A_1 ... A_i."""
    frames = [np.eye(4)]
    for i in range(6):
        frames.append(frames[-1] @ dh(theta[i], UR5_D[i], UR5_A[i], UR5_ALPHA[i]))
    return frames


def test_ur5_names() -> None:
    robot = load("ur5.urdf")
    assert robot.joint_names == UR5_JOINTS
    assert robot.root == "base_link"


def test_ur5_zero_configuration() -> None:
    # Hand derivation at theta = 0: A1 lifts by d1 and turns by Rx(pi/2), so z1 = -y_world;
    # a2 and a3 run along x; d4 runs along z3 = -y; Rx(pi/2) again makes z4 = -z, so d5 goes down;
    # Rx(-pi/2) makes z5 = -y, so d6 runs along -y. The net rotation is Rx(pi/2) Rx(pi/2) Rx(-pi/2).
    expected_xyz = np.array([-0.425 - 0.39225, -(0.10915 + 0.0823), 0.089159 - 0.09465])
    assert_close(expected_xyz, np.array([-0.81725, -0.19145, -0.005491]))
    Ts_base_link = load("ur5.urdf").fk(np.zeros(6))
    for link in ("wrist_3_link", "tool0"):
        assert_close(Ts_base_link[link][:3, 3], expected_xyz)
        assert_close(Ts_base_link[link][:3, :3], np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]]))


def test_ur5_upright_configuration() -> None:
    # theta = (0, -pi/2, 0, -pi/2, 0, 0) points the arm straight up: the shoulder lift turns x2 onto
    # -z_world, so a2 and a3 (both negative) climb; wrist 1 makes z4 = +z, so d5 climbs too; d4 and d6
    # both run along -y. Tool axes: x = -x_world, y = -z_world, z = -y_world.
    theta = np.array([0.0, -PI / 2, 0.0, -PI / 2, 0.0, 0.0])
    T_base_tool0 = load("ur5.urdf").fk(theta)["tool0"]
    assert_close(T_base_tool0[:3, 3], np.array([0.0, -0.19145, 0.089159 + 0.425 + 0.39225 + 0.09465]))
    assert_close(T_base_tool0[:3, :3], np.array([[-1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, -1.0, 0.0]]))


def test_ur5_matches_dh_product_at_random_configurations() -> None:
    robot = load("ur5.urdf")
    rng = np.random.default_rng(SEED)
    for theta in rng.uniform(-2 * PI, 2 * PI, size=(N_RANDOM, 6)):
        frames = ur5_dh_frames(theta)
        Ts_base_link = robot.fk(theta)
        assert_close(Ts_base_link["wrist_3_link"], frames[6])
        assert_close(Ts_base_link["tool0"], frames[6])  # a6 = 0, alpha6 = 0: tool0_joint is the identity
        # Every link frame is the previous DH frame turned and lifted by its own joint:
        # URDF link i = (A_1 ... A_(i-1)) Rz(theta_i) Tz(d_i), which checks each joint origin.
        for i, link in enumerate(UR5_LINKS):
            expected = frames[i] @ homogeneous(rot_z(theta[i])) @ translation(0.0, 0.0, UR5_D[i])
            assert_close(Ts_base_link[link], expected)


# --- quadruped: a branching tree -----------------------------------------------------------

QUADRUPED_HIPS = {"fl": (0.3, 0.15), "fr": (0.3, -0.15), "hl": (-0.3, 0.15), "hr": (-0.3, -0.15)}
THIGH, SHANK = 0.25, 0.25


def quadruped_foot_by_hand(leg: str, roll: float, pitch: float, knee: float) -> np.ndarray:
    """Foot position in the torso frame: hip + Rx(roll) Ry(pitch) [(0, 0, -thigh) + Ry(knee) (0, 0, -shank)]."""
    x, y = QUADRUPED_HIPS[leg]
    down_thigh, down_shank = np.array([0.0, 0.0, -THIGH]), np.array([0.0, 0.0, -SHANK])
    return np.array([x, y, 0.0]) + rot_x(roll) @ rot_y(pitch) @ (down_thigh + rot_y(knee) @ down_shank)


def test_quadruped_names() -> None:
    robot = load("quadruped.urdf")
    assert robot.joint_names == tuple(f"{leg}_{j}" for leg in QUADRUPED_HIPS for j in ("hip_roll", "hip_pitch", "knee"))
    assert robot.root == "torso"


def test_quadruped_feet_follow_their_own_leg_only() -> None:
    robot = load("quadruped.urdf")
    rng = np.random.default_rng(SEED)
    for q in rng.uniform(-0.8, 0.8, size=(N_RANDOM, 12)):
        Ts_torso_link = robot.fk(q)
        for k, leg in enumerate(QUADRUPED_HIPS):
            roll, pitch, knee = q[3 * k : 3 * k + 3]
            assert_close(Ts_torso_link[f"{leg}_foot"][:3, 3], quadruped_foot_by_hand(leg, roll, pitch, knee))
            assert_close(Ts_torso_link[f"{leg}_foot"][:3, :3], rot_x(roll) @ rot_y(pitch + knee))


def test_quadruped_zero_configuration_stands_straight() -> None:
    Ts_torso_link = load("quadruped.urdf").fk(np.zeros(12))
    for leg, (x, y) in QUADRUPED_HIPS.items():
        assert_close(Ts_torso_link[f"{leg}_foot"], translation(x, y, -0.5))


# --- gripper: mimic joints, including a mimic of a mimic ---------------------------------


def test_gripper_names_exclude_mimic_followers() -> None:
    robot = load("gripper.urdf")
    assert robot.joint_names == ("wrist", "left_finger_joint")
    assert robot.root == "mount"


def test_gripper_mimic_chain() -> None:
    robot = load("gripper.urdf")
    rng = np.random.default_rng(SEED)
    hand_picked = [(0.0, 0.0), (0.0, 0.04), (1.0, 0.01)]
    for wrist, left in [*hand_picked, *zip(rng.uniform(-PI, PI, N_RANDOM), rng.uniform(0.0, 0.04, N_RANDOM), strict=True)]:
        right = -1.0 * left + 0.0  # right_finger_joint mimics left_finger_joint
        thumb = 0.5 * right + 0.01  # thumb_joint mimics right_finger_joint: 0.5 * (-left) + 0.01
        T_mount_palm = translation(0.0, 0.0, 0.04) @ homogeneous(rot_z(wrist))
        Ts_mount_link = robot.fk(np.array([wrist, left]))
        assert_close(Ts_mount_link["palm"], T_mount_palm)
        assert_close(Ts_mount_link["left_finger"], T_mount_palm @ translation(0.0, 0.01 + left, 0.04))
        assert_close(Ts_mount_link["right_finger"], T_mount_palm @ translation(0.0, -0.01 + right, 0.04))
        assert_close(Ts_mount_link["thumb"], T_mount_palm @ translation(0.04 + thumb, 0.0, 0.02))
        # Stated as the brief says it: the right finger moves exactly opposite to the left one.
        T_palm_left = np.linalg.inv(Ts_mount_link["palm"]) @ Ts_mount_link["left_finger"]
        T_palm_right = np.linalg.inv(Ts_mount_link["palm"]) @ Ts_mount_link["right_finger"]
        assert_close(T_palm_right[1, 3] - (-0.01), -(T_palm_left[1, 3] - 0.01))


def test_gripper_thumb_slide_at_the_finger_limits() -> None:
    # Closed (left = 0): thumb = 0.01 m. Open (left = 0.04): thumb = 0.5 * (-0.04) + 0.01 = -0.01 m.
    robot = load("gripper.urdf")
    for left, thumb in ((0.0, 0.01), (0.04, -0.01)):
        T_mount_thumb = robot.fk({"wrist": 0.0, "left_finger_joint": left})["thumb"]
        assert_close(T_mount_thumb, translation(0.04 + thumb, 0.0, 0.06))  # palm at z = 0.04, thumb 0.02 above


# --- linear_axis: prismatic joints and a negative principal axis -------------------------


def linear_axis_tool_by_hand(x: float, z: float, yaw: float) -> np.ndarray:
    """rail -> carriage (x, 0, 0.05) -> column (0, 0, 0.1 + z) -> head (0, 0, 0.6) Rz(-yaw) -> tool (0.1, 0, 0.03)."""
    T_rail_head = translation(x, 0.0, 0.05 + 0.1 + z + 0.6) @ homogeneous(rot_z(-yaw))
    return T_rail_head @ translation(0.1, 0.0, 0.03)


def test_linear_axis_names() -> None:
    robot = load("linear_axis.urdf")
    assert robot.joint_names == ("x_axis", "z_axis", "head_yaw")
    assert robot.root == "rail"


def test_linear_axis_closed_form() -> None:
    robot = load("linear_axis.urdf")
    rng = np.random.default_rng(SEED)
    samples = np.column_stack([rng.uniform(0.0, 1.5, N_RANDOM), rng.uniform(0.0, 0.8, N_RANDOM), rng.uniform(-PI, PI, N_RANDOM)])
    for x, z, yaw in samples:
        Ts_rail_link = robot.fk(np.array([x, z, yaw]))
        assert_close(Ts_rail_link["carriage"], translation(x, 0.0, 0.05))
        assert_close(Ts_rail_link["column"], translation(x, 0.0, 0.15 + z))
        assert_close(Ts_rail_link["tool"], linear_axis_tool_by_hand(x, z, yaw))
        # With axis (0, 0, -1) the tool position is (x + 0.1 cos yaw, -0.1 sin yaw, 0.78 + z).
        assert_close(Ts_rail_link["tool"][:3, 3], np.array([x + 0.1 * np.cos(yaw), -0.1 * np.sin(yaw), 0.78 + z]))


def test_linear_axis_prismatic_motion_is_affine() -> None:
    robot = load("linear_axis.urdf")
    rng = np.random.default_rng(SEED)
    yaw = 0.9
    T_rail_tool_0 = robot.fk(np.array([0.0, 0.0, yaw]))["tool"]
    for x, z in zip(rng.uniform(0.0, 1.5, N_RANDOM), rng.uniform(0.0, 0.8, N_RANDOM), strict=True):
        T_rail_tool = robot.fk(np.array([x, z, yaw]))["tool"]
        assert_close(T_rail_tool[:3, :3], T_rail_tool_0[:3, :3])
        assert_close(T_rail_tool[:3, 3] - T_rail_tool_0[:3, 3], np.array([x, 0.0, z]))


@pytest.mark.parametrize("yaw", [PI / 2, -1.2, 0.3, 3.0])
def test_linear_axis_negative_axis_turns_the_other_way(yaw: float) -> None:
    R_column_head = load("linear_axis.urdf").fk(np.array([0.5, 0.2, yaw]))["head"][:3, :3]
    assert_close(R_column_head, rot_z(-yaw))
    assert_close(R_column_head, rot_z(yaw).T)


# --- floating_base: a floating joint and a non-principal axis ----------------------------

CAMERA_AXIS = np.array([0.0, 0.6, 0.8])


def floating_base_by_hand(arm: float, camera: float) -> dict[str, np.ndarray]:
    """Poses relative to world with the floating joint at identity."""
    return {
        "world": np.eye(4),
        "body": np.eye(4),
        "arm": homogeneous(rot_y(arm), (0.2, 0.0, 0.1)),
        "camera": homogeneous(rot_about_axis(CAMERA_AXIS, camera), (0.15, 0.0, 0.05)),
    }


def random_transform(rng: np.random.Generator) -> np.ndarray:
    return homogeneous(rot_from_rpy(*rng.uniform(-PI, PI, 3)), rng.uniform(-2.0, 2.0, 3))


def test_floating_base_names() -> None:
    robot = load("floating_base.urdf")
    assert robot.joint_names == ("arm_joint", "camera_tilt")
    assert robot.root == "world"


def test_floating_base_default_is_identity() -> None:
    robot = load("floating_base.urdf")
    q = np.array([0.4, -0.7])
    Ts_world_link = robot.fk(q)
    Ts_world_link_eye = robot.fk(q, floating={"base_joint": np.eye(4)})
    for link, expected in floating_base_by_hand(*q).items():
        assert_close(Ts_world_link[link], expected)
        assert_close(Ts_world_link_eye[link], expected)


def test_floating_base_moves_every_link_rigidly() -> None:
    robot = load("floating_base.urdf")
    rng = np.random.default_rng(SEED)
    for _ in range(N_RANDOM):
        q = rng.uniform(-1.0, 1.0, 2)
        T_world_body = random_transform(rng)
        Ts_world_link = robot.fk(q, floating={"base_joint": T_world_body})
        assert_close(Ts_world_link["world"], np.eye(4))
        for link, T_world_link_at_identity in floating_base_by_hand(*q).items():
            if link != "world":
                # T_world_link(T) = T @ T_world_link(identity): the base_joint origin is the identity.
                assert_close(Ts_world_link[link], T_world_body @ T_world_link_at_identity)


def test_floating_base_camera_turns_about_its_unit_axis() -> None:
    robot = load("floating_base.urdf")
    rng = np.random.default_rng(SEED)
    for camera in [0.0, 1.0, -1.0, *rng.uniform(-1.0, 1.0, N_RANDOM)]:
        R_body_camera = robot.fk(np.array([0.0, camera]))["camera"][:3, :3]
        assert_close(R_body_camera, rot_about_axis(CAMERA_AXIS, camera))
        assert_close(R_body_camera @ CAMERA_AXIS, CAMERA_AXIS)  # the axis itself does not move
    # A quarter turn about the axis takes x to the cross product axis x e_x = (0, 0.8, -0.6).
    R_quarter = robot.fk(np.array([0.0, PI / 2]))["camera"][:3, :3]
    assert_close(R_quarter[:, 0], np.array([0.0, 0.8, -0.6]))
