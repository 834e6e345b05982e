"""``kinfk jacobian``: one configuration (-q) and batches (--configs), through ``main([...])`` and a subprocess.

Golden values are the planar 2R arm's closed form (robots/planar_2r.urdf: l1 = 1.0 m, l2 = 0.5 m,
both joints about +z): the tip's v = (-l1 s1 - l2 s12, l1 c1 + l2 c12) for the shoulder and
(-l2 s12, l2 c12) for the elbow, ω_z = 1 for both; in the tool's own axes (l1 s2, l1 c2 + l2) and
(0, l2). The manipulability and condition number are recomputed here with numpy's SVD of that J.
"""

from __future__ import annotations

import csv
import io
import json
import math
import re
import shlex
from pathlib import Path

import numpy as np
import pytest

import kinfk
from kinfk.cli import main
from kinfk.data import configs as config_source

from conftest import ORACLE_TOL, PRINT_TOL, REPO, ROBOTS, SEED, ZERO_AXIS_URDF, one_line, run_cli

PLANAR = str(ROBOTS / "planar_2r.urdf")
UR5 = str(ROBOTS / "ur5.urdf")
L1, L2 = 1.0, 0.5  # robots/planar_2r.urdf: the elbow's origin x and the tool joint's origin x
ROWS = ["vx", "vy", "vz", "wx", "wy", "wz"]
JSON_KEYS = {
    "robot", "link", "frame", "axes_of", "point", "joints", "joint_names", "rows", "matrix",
    "moving_joints", "manipulability", "condition",
}  # fmt: skip
OPTIONS = ("--link", "--frame", "--point", "--json", "--configs", "-o", "--strict-columns", "-q", "--deg", "--floating")
EXAMPLE_LINE = r"^(?:\s+|examples?: )(kinfk jacobian .*)$"
N_BATCH = 9
CHUNK = 4  # rows per chunk in the batch tests: N_BATCH is not a multiple of it


def closed_form(q1: float, q2: float, l2: float = L2, local: bool = False) -> np.ndarray:
    """The planar 2R arm's 6 x 2 J of the point at distance l2 along link2 (the tool for l2 = L2)."""
    J = np.zeros((6, 2))
    if local:
        J[0:2, 0] = (L1 * math.sin(q2), L1 * math.cos(q2) + l2)
        J[0:2, 1] = (0.0, l2)
    else:
        s1, c1, s12, c12 = math.sin(q1), math.cos(q1), math.sin(q1 + q2), math.cos(q1 + q2)
        J[0:2, 0] = (-L1 * s1 - l2 * s12, L1 * c1 + l2 * c12)
        J[0:2, 1] = (-l2 * s12, l2 * c12)
    J[5] = 1.0
    return J


def planar_q(n: int) -> np.ndarray:
    return np.random.default_rng(SEED).uniform(-math.pi, math.pi, size=(n, 2))


def q_args(q1: float, q2: float) -> list[str]:
    return ["-q", f"shoulder={float(q1)!r}", "-q", f"elbow={float(q2)!r}"]


def jacobian_json(capsys: pytest.CaptureFixture[str], *argv: str) -> dict:
    assert main(["jacobian", *argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def text_matrix(out: str) -> tuple[list[str], list[str], np.ndarray]:
    """(column labels, row labels, the 6 x dof numbers) of the text output."""
    lines = out.splitlines()
    columns = lines[1].split()
    rows = [line[:11].strip() for line in lines[2:8]]
    return columns, rows, np.array([[float(v) for v in line[11:].split()] for line in lines[2:8]])


def text_number(out: str, label: str) -> float:
    match = re.search(rf"^{label} +(\S+)  \(", out, re.MULTILINE)
    assert match, label
    return float(match.group(1))


# --- one configuration -----------------------------------------------------------------------------
@pytest.mark.parametrize("k", range(4))
def test_world_frame_equals_the_closed_form(k: int, capsys: pytest.CaptureFixture[str]) -> None:
    q1, q2 = planar_q(4)[k]
    document = jacobian_json(capsys, PLANAR, "--link", "tool", *q_args(q1, q2))
    np.testing.assert_allclose(document["matrix"], closed_form(q1, q2), rtol=0, atol=ORACLE_TOL)
    assert document["frame"] == "world" and document["axes_of"] == "base"


def test_text_output_labels_and_values(capsys: pytest.CaptureFixture[str]) -> None:
    q1, q2 = 0.3, -1.1
    assert main(["jacobian", PLANAR, "--link", "tool", *q_args(q1, q2)]) == 0
    captured = capsys.readouterr()
    assert captured.err == ""
    columns, rows, J = text_matrix(captured.out)
    assert columns == ["shoulder", "elbow"]
    assert rows == ["vx [m/s]", "vy [m/s]", "vz [m/s]", "wx [rad/s]", "wy [rad/s]", "wz [rad/s]"]
    np.testing.assert_allclose(J, closed_form(q1, q2), rtol=0, atol=PRINT_TOL)
    assert captured.out.splitlines()[0] == "J of tool: (v; ω) = J q̇, v of its origin, in world axes (those of base)"
    assert "sqrt(det(J^T J)) over the 2 joints that move tool" in captured.out


def test_local_frame_equals_the_closed_form(capsys: pytest.CaptureFixture[str]) -> None:
    for q1, q2 in planar_q(3):
        document = jacobian_json(capsys, PLANAR, "--link", "tool", *q_args(q1, q2), "--frame", "local")
        np.testing.assert_allclose(document["matrix"], closed_form(q1, q2, local=True), rtol=0, atol=ORACLE_TOL)
        assert document["frame"] == "local" and document["axes_of"] == "tool"


def test_point_along_the_link_lengthens_it(capsys: pytest.CaptureFixture[str]) -> None:
    q1, q2 = 0.7, 0.4
    document = jacobian_json(capsys, PLANAR, "--link", "tool", *q_args(q1, q2), "--point", "0.2", "0", "0")
    np.testing.assert_allclose(document["matrix"], closed_form(q1, q2, l2=L2 + 0.2), rtol=0, atol=ORACLE_TOL)
    assert document["point"] == [0.2, 0.0, 0.0]


def test_point_off_the_link_is_turned_by_the_arm(capsys: pytest.CaptureFixture[str]) -> None:
    q1, q2 = -0.9, 1.3
    document = jacobian_json(capsys, PLANAR, "--link", "link2", *q_args(q1, q2), "--point", "0", "-0.1", "0.3")
    # the point in the base: link2's origin (l1 c1, l1 s1) plus R_z(q1 + q2) (0, -0.1); its height does not
    # matter about z. v = z × (p - o) for each joint: (-(p - o)_y, (p - o)_x).
    o2 = np.array([L1 * math.cos(q1), L1 * math.sin(q1)])
    p = o2 + 0.1 * np.array([math.sin(q1 + q2), -math.cos(q1 + q2)])
    expected = np.zeros((6, 2))
    expected[0:2, 0] = (-p[1], p[0])
    expected[0:2, 1] = (-(p - o2)[1], (p - o2)[0])
    expected[5] = 1.0
    np.testing.assert_allclose(document["matrix"], expected, rtol=0, atol=ORACLE_TOL)


def test_json_schema(capsys: pytest.CaptureFixture[str]) -> None:
    document = jacobian_json(capsys, UR5, "--link", "tool0", "-q", "elbow_joint=1", "-q", "wrist_2_joint=0.5")
    assert set(document) == JSON_KEYS
    names = list(kinfk.load(UR5).joint_names)
    assert document["joint_names"] == names and document["moving_joints"] == names
    assert document["rows"] == ROWS and document["link"] == "tool0" and document["robot"] == "ur5"
    assert document["point"] == [0.0, 0.0, 0.0] and document["joints"]["elbow_joint"] == 1.0
    matrix = np.array(document["matrix"])
    assert matrix.shape == (6, len(names)) and np.isfinite(matrix).all()
    assert isinstance(document["manipulability"], float) and isinstance(document["condition"], float)


@pytest.mark.parametrize("k", range(3))
def test_manipulability_and_condition_equal_numpy_svd_of_the_closed_form(k: int, capsys: pytest.CaptureFixture[str]) -> None:
    q1, q2 = planar_q(3)[k]
    J = closed_form(q1, q2)
    sigma = np.linalg.svd(J, compute_uv=False)
    document = jacobian_json(capsys, PLANAR, "--link", "tool", *q_args(q1, q2))
    # dof = 2 < 6: sqrt(det(J^T J)), which is the product of the two singular values
    assert document["manipulability"] == pytest.approx(math.sqrt(np.linalg.det(J.T @ J)), rel=1e-12)
    assert document["manipulability"] == pytest.approx(float(np.prod(sigma)), rel=1e-12)
    assert document["condition"] == pytest.approx(float(sigma[0] / sigma[-1]), rel=1e-12)
    assert main(["jacobian", PLANAR, "--link", "tool", *q_args(q1, q2)]) == 0
    out = capsys.readouterr().out
    assert text_number(out, "manipulability") == pytest.approx(float(np.prod(sigma)), abs=PRINT_TOL)
    assert text_number(out, "condition") == pytest.approx(float(sigma[0] / sigma[-1]), abs=PRINT_TOL)


def test_stretched_ur5_is_singular(capsys: pytest.CaptureFixture[str]) -> None:
    # at q = 0 the UR5's upper arm and forearm are aligned (elbow_joint = 0): an elbow singularity
    document = jacobian_json(capsys, UR5, "--link", "tool0")
    assert document["condition"] is None and document["manipulability"] == 0.0  # JSON has no inf
    assert np.linalg.matrix_rank(np.array(document["matrix"])) < 6
    assert main(["jacobian", UR5, "--link", "tool0"]) == 0
    out = capsys.readouterr().out
    assert text_number(out, "condition") == math.inf and text_number(out, "manipulability") == 0.0
    assert "sqrt(det(J J^T)) over the 6 joints" in out


def test_a_limb_of_a_tree_is_measured_over_its_own_joints(capsys: pytest.CaptureFixture[str]) -> None:
    path = str(ROBOTS / "quadruped.urdf")
    q = ["-q", "fl_hip_roll=0.2", "-q", "fl_hip_pitch=-0.4", "-q", "fl_knee=0.9"]
    document = jacobian_json(capsys, path, "--link", "fl_foot", *q)
    assert document["moving_joints"] == ["fl_hip_roll", "fl_hip_pitch", "fl_knee"]
    J = np.array(document["matrix"])
    moving = [document["joint_names"].index(n) for n in document["moving_joints"]]
    assert not np.delete(J, moving, axis=1).any()  # the other legs' columns are zero
    sigma = np.linalg.svd(J[:, moving], compute_uv=False)
    assert document["manipulability"] == pytest.approx(float(np.prod(sigma)), rel=1e-12) and document["manipulability"] > 0


# --- batches ---------------------------------------------------------------------------------------
def write_batch(tmp_path: Path, q: np.ndarray) -> Path:
    path = tmp_path / "qs.csv"
    with path.open("w", newline="") as handle:
        rows = csv.writer(handle)
        rows.writerow(["time", "shoulder", "elbow"])
        rows.writerows([[f"{0.1 * k:.1f}", repr(float(a)), repr(float(b))] for k, (a, b) in enumerate(q)])
    return path


def single(capsys: pytest.CaptureFixture[str], q1: float, q2: float, *extra: str) -> dict:
    return jacobian_json(capsys, PLANAR, "--link", "tool", *q_args(q1, q2), *extra)


@pytest.mark.parametrize("suffix", [".csv", ".jsonl", ".npy", "stdout"])
def test_batch_equals_a_loop_of_single_runs(
    suffix: str, tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(config_source, "CHUNK_ROWS", CHUNK)
    q = planar_q(N_BATCH)
    out = tmp_path / f"out{suffix}"
    output = [] if suffix == "stdout" else ["-o", str(out)]
    argv = ["jacobian", PLANAR, "--link", "tool", "--frame", "local", "--configs", str(write_batch(tmp_path, q)), *output]
    assert main(argv) == 0
    printed = capsys.readouterr().out
    loop = [single(capsys, a, b, "--frame", "local") for a, b in q]
    names = [f"J.{row}.{joint}" for row in ROWS for joint in ("shoulder", "elbow")]
    if suffix in (".csv", "stdout"):
        rows = list(csv.DictReader(io.StringIO(out.read_text() if suffix == ".csv" else printed)))
        assert list(rows[0]) == ["time", *names, "manipulability", "condition"]
        for k, (row, one) in enumerate(zip(rows, loop, strict=True)):
            assert row["time"] == f"{0.1 * k:.1f}"
            assert [float(row[n]) for n in names] == np.array(one["matrix"]).reshape(-1).tolist()
            assert float(row["manipulability"]) == one["manipulability"] and float(row["condition"]) == one["condition"]
    elif suffix == ".jsonl":
        records = [json.loads(line) for line in out.read_text().splitlines()]
        assert [list(r) for r in records] == [["time", "matrix", "manipulability", "condition"]] * N_BATCH
        for record, one in zip(records, loop, strict=True):
            assert [record[key] for key in ("matrix", "manipulability", "condition")] == [
                one[key] for key in ("matrix", "manipulability", "condition")
            ]
    else:
        stack = np.load(out)
        assert stack.shape == (N_BATCH, 6, 2)
        assert stack.tolist() == [one["matrix"] for one in loop]
    for (a, b), one in zip(q, loop, strict=True):
        np.testing.assert_allclose(one["matrix"], closed_form(a, b, local=True), rtol=0, atol=ORACLE_TOL)


def test_batch_json_lines_on_stdout_and_clashing_column(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    q = planar_q(3)
    assert main(["jacobian", PLANAR, "--link", "tool", "--configs", str(write_batch(tmp_path, q)), "--json"]) == 0
    records = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    for record, (a, b) in zip(records, q, strict=True):
        np.testing.assert_allclose(record["matrix"], closed_form(a, b), rtol=0, atol=ORACLE_TOL)
    clash = tmp_path / "clash.csv"
    clash.write_text("matrix,shoulder,elbow\n1,0,0\n")
    assert main(["jacobian", PLANAR, "--link", "tool", "--configs", str(clash), "--json"]) == 2
    err = capsys.readouterr().err
    assert one_line(err.splitlines(keepends=True)[-1]) and "clash with the JSON Lines key 'matrix'" in err


# --- errors ----------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--link", "tol"], "unknown link 'tol'; did you mean 'tool'?"),
        (["--link", "tool", "--frame", "wrld"], "--frame wrld: expected world (the root's axes) or local (the link's axes)"),
        (["--link", "tool", "--point", "0", "x", "0"], "--point 0 x 0: 'x' is not a finite number"),
        (["--link", "tool", "--point", "0", "inf", "0"], "--point 0 inf 0: 'inf' is not a finite number"),
        (["--link", "tool", "--point", "0", "1deg", "0"], "--point 0 1deg 0: '1deg' is not a finite number"),
        (["--link", "tool", "-o", "out.csv"], "-o needs --configs"),
        (["--link", "tool", "-q", "elbw=1"], "unknown joint 'elbw'; did you mean 'elbow'?"),
    ],
    ids=["unknown-link", "bad-frame", "point-not-a-number", "point-inf", "point-degrees", "o-without-configs", "unknown-joint"],
)
def test_usage_errors_exit_2_with_one_line(extra: list[str], message: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["jacobian", PLANAR, *extra]) == 2
    captured = capsys.readouterr()
    assert one_line(captured.err) and message in captured.err and captured.out == ""


def test_configs_with_q_is_usage(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    configs = write_batch(tmp_path, planar_q(2))
    assert main(["jacobian", PLANAR, "--link", "tool", "--configs", str(configs), "-q", "elbow=1"]) == 2
    captured = capsys.readouterr()
    assert one_line(captured.err) and "--configs and -q cannot be combined" in captured.err


def test_bad_robot_exits_1(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "zero_axis.urdf"
    bad.write_text(ZERO_AXIS_URDF)
    assert main(["jacobian", str(bad), "--link", "b"]) == 1
    captured = capsys.readouterr()
    assert one_line(captured.err) and f"{bad}:5: joint 'j'" in captured.err and captured.out == ""


# --- help and a real process -----------------------------------------------------------------------
def test_help_lists_every_option_and_its_examples_run(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["jacobian", "--help"])
    assert exc.value.code == 0
    text = capsys.readouterr().out
    assert [option for option in OPTIONS if option not in text] == []
    assert "exit codes: 0 ok, 1 the robot file is bad, 2 bad usage" in " ".join(text.split())
    examples = [m.group(1) for m in re.finditer(EXAMPLE_LINE, text, re.MULTILINE)]
    assert len(examples) >= 3
    monkeypatch.chdir(REPO)
    for example in examples:
        assert main(shlex.split(example.split("#")[0])[1:]) == 0, example


def test_subprocess_json_equals_the_closed_form() -> None:
    q1, q2 = 1.2, -0.6
    result = run_cli("jacobian", PLANAR, "--link", "tool", *q_args(q1, q2), "--json")
    assert result.returncode == 0 and result.stderr == ""
    np.testing.assert_allclose(json.loads(result.stdout)["matrix"], closed_form(q1, q2), rtol=0, atol=ORACLE_TOL)
    failed = run_cli("jacobian", PLANAR, "--link", "tol")
    assert failed.returncode == 2 and one_line(failed.stderr) and failed.stdout == ""
