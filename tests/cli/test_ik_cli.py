"""``kinfk ik``: one target on the command line, batches of targets (--targets), through ``main([...])``
and a subprocess.

Values come from outside kinfk: the planar 2R arm's closed-form inverse kinematics (l1 = 1 m,
l2 = 0.5 m, robots/planar_2r.urdf's comment), pinocchio's forward kinematics for the q that ik
returns, and targets written here by hand. The printed ``kinfk pose`` line is checked by running it.
"""

from __future__ import annotations

import csv
import json
import math
import shlex
from pathlib import Path

import numpy as np
import pytest

from kinfk.cli import main

from conftest import PRINT_TOL, ROBOTS, SEED, one_line, pinocchio_poses, run_cli, write

PLANAR = str(ROBOTS / "planar_2r.urdf")
UR5 = str(ROBOTS / "ur5.urdf")
FLOATING = str(ROBOTS / "floating_base.urdf")
L1, L2 = 1.0, 0.5  # planar_2r's link lengths
UR5_JOINTS = ("shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint", "wrist_3_joint")
TOL = 1e-5  # kinfk ik's default tolerance, metres and radians
FINE = "1e-10"  # --tolerance where q is compared with a closed form
Q_TOL = 1e-6  # |q - closed form| at --tolerance FINE (the 2R arm's joint error is about the residual / 0.5 m)
N_TARGETS = 20


def closed_form_2r(x: float, y: float, elbow: int) -> tuple[float, float]:
    """(shoulder, elbow) putting planar_2r's tool at (x, y), elbow sign +1 or -1 (law of cosines)."""
    c2 = (x * x + y * y - L1 * L1 - L2 * L2) / (2 * L1 * L2)
    q2 = elbow * math.acos(c2)
    return math.atan2(y, x) - math.atan2(L2 * math.sin(q2), L1 + L2 * math.cos(q2)), q2


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def ik_json(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, dict, str]:  # type: ignore[type-arg]
    code, out, err = run(capsys, "ik", *argv, "--json")
    return code, json.loads(out), err


def rotation_angle(R_a: np.ndarray, R_b: np.ndarray) -> float:
    """The angle of R_a R_b^T, radians (from its trace)."""
    return float(np.arccos(np.clip((np.trace(R_a @ R_b.T) - 1.0) / 2.0, -1.0, 1.0)))


def quat_matrix(w: float, x: float, y: float, z: float) -> np.ndarray:
    """The rotation of a unit quaternion, written out here (Shuster 1993, eq. 159, for w x y z)."""
    return np.array(
        [
            [w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), w * w - x * x + y * y - z * z, 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), w * w - x * x - y * y + z * z],
        ]
    )


@pytest.mark.parametrize("elbow", [1, -1])
def test_the_seed_picks_the_2r_elbow_and_q_is_the_closed_form(capsys: pytest.CaptureFixture[str], elbow: int) -> None:
    code, doc, err = ik_json(
        capsys, PLANAR, "--link", "tool", "--xyz", "0.8", "0.6", "0", "--position-only",
        "-q", f"elbow={elbow * 90}deg", "--tolerance", FINE,
    )  # fmt: skip
    assert code == 0, err
    shoulder, q2 = closed_form_2r(0.8, 0.6, elbow)
    assert abs(doc["joints"]["shoulder"] - shoulder) < Q_TOL and abs(doc["joints"]["elbow"] - q2) < Q_TOL
    assert doc["success"] is True and doc["position_error"] <= 1e-10 and doc["rotation_error"] == 0.0
    assert "joints not in the seed start mid-limit: shoulder" in err


def test_an_orientation_chooses_the_branch_the_seed_does_not(capsys: pytest.CaptureFixture[str]) -> None:
    """The tool's yaw is shoulder + elbow: asking for the elbow-down yaw from an elbow-up seed (the
    whole vector form of -q, --deg) must give elbow-down."""
    shoulder, q2 = closed_form_2r(0.3, 1.1, -1)
    yaw_deg = math.degrees(shoulder + q2)
    code, doc, err = ik_json(
        capsys, PLANAR, "--link", "tool", "--xyz", "0.3", "1.1", "0", "--rpy", "0", "0", repr(yaw_deg), "--deg",
        "-q", "0,90", "--tolerance", FINE,
    )  # fmt: skip
    assert code == 0, err
    assert abs(doc["joints"]["shoulder"] - shoulder) < Q_TOL and abs(doc["joints"]["elbow"] - q2) < Q_TOL
    assert "mid-limit" not in err  # every joint was given


def test_a_seed_outside_the_limits_is_a_warning_and_starts_at_the_limit(capsys: pytest.CaptureFixture[str]) -> None:
    code, doc, err = ik_json(capsys, PLANAR, "--link", "tool", "--xyz", "0.8", "0.6", "0", "--position-only", "--seed", "0,4")
    assert code == 0 and doc["success"] is True
    assert "kinfk: warning: elbow = 4 is outside its limits [-3.14159, 3.14159]; the seed starts at the limit" in err


MIMIC_URDF = """<robot name="m"><link name="a"/><link name="b"/><link name="c"/>
<joint name="leader" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
<limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
<joint name="follower" type="revolute"><parent link="b"/><child link="c"/><origin xyz="1 0 0"/><axis xyz="0 0 1"/>
<mimic joint="leader" multiplier="2"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"""


def test_a_seed_outside_the_mimic_narrowed_limits_starts_at_the_limit(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    """follower = 2 leader within [-1, 1] keeps leader in [-0.5, 0.5]: a seed of 1 (within leader's own
    limits) starts at 0.5. c's origin at leader 0.3 (follower 0.6): (cos 0.3, sin 0.3), turned 0.9."""
    urdf = write(tmp_path / "mimic.urdf", MIMIC_URDF)
    argv = ["--link", "c", "--xyz", repr(math.cos(0.3)), repr(math.sin(0.3)), "0", "--rpy", "0", "0", "0.9", "-q", "leader=1"]
    code, doc, err = ik_json(capsys, str(urdf), *argv, "--tolerance", FINE)
    assert code == 0, err
    assert abs(doc["joints"]["leader"] - 0.3) < Q_TOL
    assert "warning: leader = 1 is outside its limits [-0.5, 0.5] (narrowed by its mimic followers' limits)" in err
    code, out, err = run(capsys, "ik", str(urdf), *argv, "--strict-limits")
    assert code == 2 and out == "" and one_line(err) and "(--strict-limits)" in err


def test_text_output_prints_q_in_degrees_and_the_residuals(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run(
        capsys, "ik", PLANAR, "--link", "tool", "--xyz", "0.8", "0.6", "0", "--position-only", "-q", "elbow=1",
        "--deg", "--tolerance", FINE,
    )  # fmt: skip
    assert code == 0, err
    lines = out.splitlines()
    assert lines[0] == "tool  (in base): solved"
    printed = {line.split()[0]: (float(line.split()[1]), line.split()[2]) for line in lines[1:3]}
    shoulder, q2 = closed_form_2r(0.8, 0.6, 1)
    assert abs(printed["shoulder"][0] - math.degrees(shoulder)) < PRINT_TOL and printed["shoulder"][1] == "deg"
    assert abs(printed["elbow"][0] - math.degrees(q2)) < PRINT_TOL and printed["elbow"][1] == "deg"
    assert lines[3].startswith("position error ") and lines[3].endswith(" m")
    assert lines[4] == "rotation error  0 rad (position only)" and lines[5].startswith("iterations ")
    assert lines[6].startswith("verify: kinfk pose ")


def test_the_printed_pose_command_reaches_the_target(capsys: pytest.CaptureFixture[str]) -> None:
    """UR5 tool0 at x y z = 0.4 0.2 0.3, rpy = (180deg, 0, 0): R = diag(1, -1, -1). The verify
    line, run, prints that pose; pinocchio at the JSON's q agrees."""
    argv = ["ik", UR5, "--link", "tool0", "--xyz", "0.4", "0.2", "0.3", "--rpy", "180deg", "0", "0"]
    code, out, err = run(capsys, *argv)
    assert code == 0, err
    (line,) = [line for line in out.splitlines() if line.startswith("verify: ")]
    words = shlex.split(line.removeprefix("verify: "))
    assert words[:3] == ["kinfk", "pose", UR5] and "--link" in words
    code, pose_out, err = run(capsys, *words[1:], "--json")
    assert code == 0, err
    T = np.array(json.loads(pose_out)["poses"]["tool0"]["matrix"])
    target = np.diag([1.0, -1.0, -1.0, 1.0])
    target[:3, 3] = [0.4, 0.2, 0.3]
    assert np.linalg.norm(T[:3, 3] - target[:3, 3]) <= TOL and rotation_angle(T[:3, :3], target[:3, :3]) <= TOL
    code, doc, _ = ik_json(capsys, *argv[1:])
    (pin,) = pinocchio_poses(Path(UR5), UR5_JOINTS, ("tool0",), np.array([[doc["joints"][n] for n in UR5_JOINTS]]))
    assert np.linalg.norm(pin["tool0"][:3, 3] - target[:3, 3]) <= TOL
    assert rotation_angle(pin["tool0"][:3, :3], target[:3, :3]) <= TOL
    assert doc["pose_command"] == line.removeprefix("verify: ") and np.allclose(doc["target"], target, rtol=0, atol=1e-15)


def test_free_base_moves_the_floating_joint_and_the_verify_line_sets_it(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run(
        capsys, "ik", FLOATING, "--link", "arm", "--xyz", "1", "2", "3", "--quat", "0.6", "0", "0", "0.8", "--free-base"
    )  # fmt: skip
    assert code == 0, err
    (line,) = [line for line in out.splitlines() if line.startswith("verify: ")]
    words = shlex.split(line.removeprefix("verify: "))
    assert "--floating" in words
    code, pose_out, err = run(capsys, *words[1:], "--json")
    assert code == 0, err
    T = np.array(json.loads(pose_out)["poses"]["arm"]["matrix"])
    assert np.linalg.norm(T[:3, 3] - [1, 2, 3]) <= TOL and rotation_angle(T[:3, :3], quat_matrix(0.6, 0, 0, 0.8)) <= TOL


def test_unreachable_target_exits_4_with_the_closest_q(capsys: pytest.CaptureFixture[str]) -> None:
    """(2, 0) is beyond the arm's reach of 1.5 m: no q is closer than 0.5 m."""
    code, doc, err = ik_json(capsys, PLANAR, "--link", "tool", "--xyz", "2", "0", "0", "--position-only")
    assert code == 4 and doc["success"] is False and doc["position_error"] >= 0.5 - 1e-12
    assert one_line(err) and "the target was not solved" in err
    code, out, err = run(capsys, "ik", PLANAR, "--link", "tool", "--xyz", "2", "0", "0", "--position-only")
    assert code == 4 and out.startswith("tool  (in base): NOT solved\n")


def test_unsolved_rows_of_a_batch_are_named_and_exit_4(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    rows = [(0.8, 0.6, 0.0), (2.0, 0.0, 0.0), (0.0, 1.2, 0.0), (0.0, 0.0, 1.6)]  # 1: too far; 3: off the plane
    targets = write(tmp_path / "t.csv", "tool.x,tool.y,tool.z\n" + "".join(f"{x},{y},{z}\n" for x, y, z in rows))
    out = tmp_path / "q.csv"
    code, _, err = run(capsys, "ik", PLANAR, "--link", "tool", "--targets", str(targets), "--position-only", "-o", str(out))
    assert code == 4
    assert "kinfk: 2 of 4 targets not solved: rows 1, 3 (0-based data rows; success is false there)" in err.splitlines()
    table = list(csv.DictReader(out.open()))
    assert [r["success"] for r in table] == ["true", "false", "true", "false"]
    assert list(table[0]) == ["shoulder", "elbow", "success", "position_error", "rotation_error", "iterations"]
    for row, (x, y, _) in zip(table, rows, strict=True):
        if row["success"] == "true":  # the closed form's point, from either elbow
            q1, q2 = float(row["shoulder"]), float(row["elbow"])
            reached = (L1 * math.cos(q1) + L2 * math.cos(q1 + q2), L1 * math.sin(q1) + L2 * math.sin(q1 + q2))
            assert math.dist(reached, (x, y)) <= TOL and abs(math.dist(reached, (x, y)) - float(row["position_error"])) < 1e-9


def ur5_configs(tmp_path: Path) -> tuple[Path, np.ndarray]:
    """N_TARGETS seeded configurations within the UR5's limits, in a CSV with a time column."""
    q = np.random.default_rng(SEED).uniform(-math.pi, math.pi, size=(N_TARGETS, 6))
    lines = ["time," + ",".join(UR5_JOINTS)] + [f"{0.1 * k:.1f}," + ",".join(map(repr, row)) for k, row in enumerate(q.tolist())]
    return write(tmp_path / "q.csv", "\n".join(lines) + "\n"), q


def assert_reached(q: np.ndarray, targets: np.ndarray, success: np.ndarray) -> None:
    """pinocchio's tool0 at each solved q is its target (N, 4, 4) within the tolerance."""
    assert success.all(), np.flatnonzero(~success)  # random configurations are reachable: all must be solved
    for pin, target in zip(pinocchio_poses(Path(UR5), UR5_JOINTS, ("tool0",), q), targets, strict=True):
        assert np.linalg.norm(pin["tool0"][:3, 3] - target[:3, 3]) <= TOL
        assert rotation_angle(pin["tool0"][:3, :3], target[:3, :3]) <= TOL + 1e-9


def test_a_pose_csv_round_trips_through_ik(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    configs, _ = ur5_configs(tmp_path)
    poses, solved = tmp_path / "poses.csv", tmp_path / "solved.csv"
    assert main(["pose", UR5, "--configs", str(configs), "--link", "tool0", "--quat", "xyzw", "-o", str(poses)]) == 0
    code, _, err = run(capsys, "ik", UR5, "--link", "tool0", "--targets", str(poses), "-o", str(solved))
    assert code == 0, err
    table = list(csv.DictReader(solved.open()))
    assert list(table[0]) == ["time", *UR5_JOINTS, "success", "position_error", "rotation_error", "iterations"]
    assert [r["time"] for r in table] == [f"{0.1 * k:.1f}" for k in range(N_TARGETS)]  # copied as written
    targets = []
    for row in csv.DictReader(poses.open()):
        T = np.eye(4)
        T[:3, 3] = [float(row[f"tool0.{c}"]) for c in "xyz"]
        T[:3, :3] = quat_matrix(*(float(row[f"tool0.q{c}"]) for c in "wxyz"))
        targets.append(T)
    q = np.array([[float(r[n]) for n in UR5_JOINTS] for r in table])
    assert_reached(q, np.array(targets), np.array([r["success"] == "true" for r in table]))


@pytest.mark.parametrize("matrix", [False, True])
def test_a_pose_parquet_round_trips_through_ik(capsys: pytest.CaptureFixture[str], tmp_path: Path, matrix: bool) -> None:
    pa, pq = pytest.importorskip("pyarrow"), pytest.importorskip("pyarrow.parquet")
    _, q = ur5_configs(tmp_path)
    episodes = pa.array([k // 5 for k in range(N_TARGETS)], pa.int32())
    pq.write_table(pa.table({"episode": episodes, **{n: q[:, k] for k, n in enumerate(UR5_JOINTS)}}), tmp_path / "q.parquet")
    poses, solved = tmp_path / "poses.parquet", tmp_path / "solved.parquet"
    flags = ["--matrix"] if matrix else []
    assert main(["pose", UR5, "--configs", str(tmp_path / "q.parquet"), "--link", "tool0", *flags, "-o", str(poses)]) == 0
    code, _, err = run(capsys, "ik", UR5, "--link", "tool0", "--targets", str(poses), "-o", str(solved))
    assert code == 0, err
    table = pq.read_table(solved)
    assert table.schema.names == ["episode", *UR5_JOINTS, "success", "position_error", "rotation_error", "iterations"]
    assert table.schema.field("episode").type == pa.int32() and table.column("episode").to_pylist() == episodes.to_pylist()
    assert table.schema.field("elbow_joint").metadata == {b"unit": b"rad"} and table.schema.field("success").type == pa.bool_()
    # the targets, from the joint values by pinocchio (not from the pose file kinfk wrote)
    targets = np.array([p["tool0"] for p in pinocchio_poses(Path(UR5), UR5_JOINTS, ("tool0",), q)])
    solved_q = np.stack([table.column(n).to_numpy() for n in UR5_JOINTS], axis=1)
    assert_reached(solved_q, targets, table.column("success").to_numpy(zero_copy_only=False))


def test_a_pose_npy_round_trips_through_ik(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    _, q = ur5_configs(tmp_path)
    np.save(tmp_path / "q.npy", q)
    poses, solved = tmp_path / "poses.npy", tmp_path / "solved.npy"
    assert main(["pose", UR5, "--configs", str(tmp_path / "q.npy"), "--link", "tool0", "-o", str(poses)]) == 0
    code, _, err = run(capsys, "ik", UR5, "--link", "tool0", "--targets", str(poses), "-o", str(solved))
    assert code == 0, err
    solved_q = np.load(solved)
    assert solved_q.shape == (N_TARGETS, 6)
    targets = np.array([p["tool0"] for p in pinocchio_poses(Path(UR5), UR5_JOINTS, ("tool0",), q)])
    assert_reached(solved_q, targets, np.ones(N_TARGETS, dtype=bool))
    code, out, err = run(capsys, "ik", UR5, "--link", "tool0", "--targets", str(poses))  # CSV on stdout
    assert code == 0, err
    table = list(csv.DictReader(out.splitlines()))
    assert list(table[0]) == [*UR5_JOINTS, *("success", "position_error", "rotation_error", "iterations")]
    assert np.array_equal([[float(r[n]) for n in UR5_JOINTS] for r in table], solved_q)  # the same solve, printed


BAD = {
    "unknown link": (["--link", "tol", "--xyz", "1", "0", "0", "--position-only"], "tool"),
    "non-rigid matrix": (["--link", "tool", "--matrix", "2", "0", "0", "1", "0", "1", "0", "0", "0", "0", "1", "0", "0", "0", "0", "1"], "not a rigid transform"),
    "NaN": (["--link", "tool", "--xyz", "nan", "0", "0", "--position-only"], "'nan' is not a finite number"),
    "not a unit quaternion": (["--link", "tool", "--xyz", "1", "0", "0", "--quat", "1", "2", "3", "4"], "expected a unit quaternion"),
    "no orientation": (["--link", "tool", "--xyz", "1", "0", "0"], "--position-only"),
    "rotation with position only": (["--link", "tool", "--xyz", "1", "0", "0", "--rpy", "0", "0", "0", "--position-only"], "drop one"),
    "bad tolerance": (["--link", "tool", "--xyz", "1", "0", "0", "--position-only", "--tolerance", "0"], "--tolerance 0"),
    "-o without --targets": (["--link", "tool", "--xyz", "1", "0", "0", "--position-only", "-o", "x.csv"], "-o needs --targets"),
    "missing targets": (["--link", "tool", "--targets", "missing.csv"], "missing.csv: no such file"),
    "seed outside limits": (
        ["--link", "tool", "--xyz", "1", "0", "0", "--position-only", "-q", "elbow=4", "--strict-limits"],
        "elbow = 4 is outside its limits [-3.14159, 3.14159] (--strict-limits)",
    ),
    "unknown seed joint": (["--link", "tool", "--xyz", "1", "0", "0", "--position-only", "-q", "elbw=1"], "elbow"),
}  # fmt: skip


@pytest.mark.parametrize("case", list(BAD))
def test_bad_input_is_one_line_and_exit_2(capsys: pytest.CaptureFixture[str], case: str) -> None:
    argv, said = BAD[case]
    code, out, err = run(capsys, "ik", PLANAR, *argv)
    assert code == 2 and out == "" and one_line(err) and said in err, err


def test_bad_targets_files_are_exit_2_naming_the_row(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    nan = write(tmp_path / "nan.csv", "tool.x,tool.y,tool.z\n1,0,0\n0.5,nan,0\n")
    code, out, err = run(
        capsys, "ik", PLANAR, "--link", "tool", "--position-only", "--targets", str(nan), "-o", str(tmp_path / "q.csv")
    )
    assert code == 2 and out == "" and one_line(err) and f"{nan}: row 1 (0-based) holds a NaN" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["nan.csv"]  # nothing written, no partial file left
    other = write(tmp_path / "other.csv", "link1.x,link1.y,link1.z,link1.qw,link1.qx,link1.qy,link1.qz\n1,0,0,1,0,0,0\n")
    code, out, err = run(capsys, "ik", PLANAR, "--link", "tool", "--targets", str(other))
    assert code == 2 and out == "" and one_line(err) and "it has no column of tool (pose columns of link1)" in err
    missing_robot = tmp_path / "missing.urdf"
    code, out, err = run(capsys, "ik", str(missing_robot), "--link", "tool", "--xyz", "1", "0", "0", "--position-only")
    assert code == 2 and out == "" and one_line(err) and err.startswith(f"kinfk: {missing_robot}: no such file")


def test_names_are_escaped_in_text_and_exact_in_json(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    """A joint and link named with a right-to-left override (U+202E) print as its escape."""
    urdf = write(
        tmp_path / "bidi.urdf",
        '<robot name="r"><link name="a"/><link name="tip&#x202e;"/><joint name="slide&#x202e;" type="prismatic">'
        '<parent link="a"/><child link="tip&#x202e;"/><axis xyz="1 0 0"/>'
        '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>',
    )
    code, out, err = run(
        capsys, "ik", str(urdf), "--link", "tip\u202e", "--xyz", "0.25", "0", "0", "--position-only", "--tolerance", FINE
    )
    assert code == 0, err
    assert "\u202e" not in out and "tip\\u202e  (in a): solved" in out and "slide\\u202e   0.250000 m" in out
    code, doc, err = ik_json(capsys, str(urdf), "--link", "tip\u202e", "--xyz", "0.25", "0", "0", "--position-only")
    assert doc["link"] == "tip\u202e" and abs(doc["joints"]["slide\u202e"] - 0.25) <= TOL


def test_help_lists_exit_code_4(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        main(["ik", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "4 a target was not solved" in text and "2 bad usage" in text


def test_a_real_process_solves_and_prints_json() -> None:
    result = run_cli("ik", PLANAR, "--link", "tool", "--xyz", "0.8", "0.6", "0", "--position-only", "-q", "elbow=-1", "--json")
    assert result.returncode == 0, result.stderr
    doc = json.loads(result.stdout)
    shoulder, q2 = closed_form_2r(0.8, 0.6, -1)
    assert abs(doc["joints"]["shoulder"] - shoulder) < 1e-4 and abs(doc["joints"]["elbow"] - q2) < 1e-4
