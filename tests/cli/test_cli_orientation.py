"""``--quat wxyz|xyzw`` and ``--deg`` on output (kinfk/cli/options/orientation.py): every label says which.

Printed quaternions and angles are turned back into the printed matrix with formulas written here
(the quaternion's rotation matrix, URDF's R_z(yaw) R_y(pitch) R_x(roll)), not kinfk's.
"""

from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path

import numpy as np
import pytest

from kinfk.cli import main

from conftest import ORACLE_TOL, ROBOTS, SEED, run_cli

UR5 = str(ROBOTS / "ur5.urdf")
PLANAR = str(ROBOTS / "planar_2r.urdf")
LECTURE = str(ROBOTS / "lecture_chain.urdf")
Q_ARGS = [
    "-q",
    "shoulder_pan_joint=17deg",
    "-q",
    "shoulder_lift_joint=-63deg",
    "-q",
    "elbow_joint=40deg",
    "-q",
    "wrist_1_joint=166deg",
]
# (suffixed: degrees with or without --deg, so runs with and without it pose the same configuration)


def matrix_from_quat_xyzw(quat: list[float]) -> np.ndarray:
    x, y, z, w = quat
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def matrix_from_rpy(roll: float, pitch: float, yaw: float) -> np.ndarray:
    cr, sr, cp, sp, cy, sy = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch), math.cos(yaw), math.sin(yaw)
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


def pose_out(capsys: pytest.CaptureFixture[str], *args: str) -> str:
    assert main(["pose", UR5, *Q_ARGS, *args]) == 0, capsys.readouterr().err
    return capsys.readouterr().out


def test_json_keys_say_the_order_and_unit_and_rebuild_the_matrix(capsys: pytest.CaptureFixture[str]) -> None:
    record = json.loads(pose_out(capsys, "--json", "--quat", "xyzw", "--deg"))["poses"]["tool0"]
    assert set(record) == {"matrix", "xyz", "quat_xyzw", "rpy_deg"}
    R = np.array(record["matrix"])[:3, :3]
    assert record["quat_xyzw"][3] >= 0
    np.testing.assert_allclose(matrix_from_quat_xyzw(record["quat_xyzw"]), R, rtol=0, atol=ORACLE_TOL)
    np.testing.assert_allclose(matrix_from_rpy(*np.radians(record["rpy_deg"])), R, rtol=0, atol=ORACLE_TOL)


def test_default_json_is_as_before(capsys: pytest.CaptureFixture[str]) -> None:
    record = json.loads(pose_out(capsys, "--json"))["poses"]["tool0"]
    assert set(record) == {"matrix", "xyz", "quat_wxyz", "rpy"}
    np.testing.assert_allclose(matrix_from_rpy(*record["rpy"]), np.array(record["matrix"])[:3, :3], rtol=0, atol=ORACLE_TOL)


def test_text_labels_and_csv_header(capsys: pytest.CaptureFixture[str]) -> None:
    text = pose_out(capsys, "--quat", "xyzw", "--deg").splitlines()
    assert [line.split()[0] for line in text[1:]] == ["xyz", "quat_xyzw", "rpy_deg"]
    rows = list(csv.reader(io.StringIO(pose_out(capsys, "--csv", "--quat", "xyzw", "--deg"))))
    assert rows[0] == ["link", "x", "y", "z", "qx", "qy", "qz", "qw", "roll_deg", "pitch_deg", "yaw_deg"]
    default = list(csv.reader(io.StringIO(pose_out(capsys, "--csv"))))
    assert default[0] == ["link", "x", "y", "z", "qw", "qx", "qy", "qz", "roll", "pitch", "yaw"]
    wxyz, xyzw = [float(v) for v in default[1][4:8]], [float(v) for v in rows[1][4:8]]
    assert xyzw == wxyz[1:] + wxyz[:1]  # the same numbers, w moved last
    assert [float(v) for v in rows[1][8:]] == pytest.approx(np.degrees([float(v) for v in default[1][8:]]), abs=1e-9)


def test_text_rpy_in_degrees_closed_form(capsys: pytest.CaptureFixture[str]) -> None:
    # planar_2r: both joints about z, so the tool's yaw is shoulder + elbow = 30 + 45 degrees.
    assert main(["pose", PLANAR, "-q", "shoulder=30", "-q", "elbow=45", "--deg"]) == 0
    rpy = next(line for line in capsys.readouterr().out.splitlines() if "rpy_deg" in line)
    assert [float(v) for v in rpy.split()[1:]] == pytest.approx([0.0, 0.0, 75.0], abs=1e-6)


@pytest.mark.parametrize("suffix", [".csv", ".jsonl"])
def test_batch_quaternion_order(tmp_path: Path, capsys: pytest.CaptureFixture[str], suffix: str) -> None:
    qs = np.random.default_rng(SEED).uniform(-math.pi, math.pi, (6, 6))
    configs = tmp_path / "qs.npy"
    np.save(configs, qs)
    outs = {}
    for order in ("wxyz", "xyzw"):
        outs[order] = tmp_path / f"{order}{suffix}"
        assert main(["pose", UR5, "--configs", str(configs), "--link", "tool0", "--quat", order, "-o", str(outs[order])]) == 0
    if suffix == ".csv":
        header = outs["xyzw"].read_text().splitlines()[0]
        assert header == "tool0.x,tool0.y,tool0.z,tool0.qx,tool0.qy,tool0.qz,tool0.qw"
        wxyz, xyzw = (np.loadtxt(outs[o], delimiter=",", skiprows=1) for o in ("wxyz", "xyzw"))
        assert np.array_equal(xyzw[:, 3:], wxyz[:, [4, 5, 6, 3]])
    else:
        records = [json.loads(line)["poses"]["tool0"] for line in outs["xyzw"].read_text().splitlines()]
        defaults = [json.loads(line)["poses"]["tool0"] for line in outs["wxyz"].read_text().splitlines()]
        assert [r["quat_xyzw"] for r in records] == [d["quat_wxyz"][1:] + d["quat_wxyz"][:1] for d in defaults]


def test_quat_with_npy_output_is_usage(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    configs = tmp_path / "qs.npy"
    np.save(configs, np.zeros((2, 6)))
    assert main(["pose", UR5, "--configs", str(configs), "--quat", "xyzw", "-o", str(tmp_path / "out.npy")]) == 2
    assert "holds 4x4 matrices, no quaternions" in capsys.readouterr().err


def test_chain_deg_prints_rpy_and_joint_values_in_degrees(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["chain", LECTURE, "--to", "link1", "--deg", "-q", "joint1=90"]) == 0
    out = capsys.readouterr().out
    assert "φ_1 = joint1 = 90 deg" in out
    step = next(line for line in out.splitlines() if line.strip().startswith("^W T_1"))
    roll, pitch, yaw = (float(v) for v in step.split("rpy_deg")[1].split())
    assert roll == pytest.approx(90.0, abs=1e-6) and pitch == pytest.approx(0.0, abs=1e-6)
    assert yaw == pytest.approx(math.degrees(0.5), abs=1e-6)  # C_1's yaw of 0.5 rad (lecture_chain.urdf)


def test_quat_and_deg_through_a_subprocess() -> None:
    result = run_cli("pose", PLANAR, "-q", "shoulder=90deg", "--quat", "xyzw", "--deg", "--json")
    assert result.returncode == 0, result.stderr
    record = json.loads(result.stdout)["poses"]["tool"]
    assert record["quat_xyzw"] == pytest.approx([0, 0, math.sqrt(0.5), math.sqrt(0.5)], abs=ORACLE_TOL)
    assert record["rpy_deg"] == pytest.approx([0, 0, 90], abs=1e-9)
    assert run_cli("pose", PLANAR, "--quat", "zyxw").returncode == 2
