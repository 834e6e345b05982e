"""Batch CSVs as logs and pandas write them (kinfk/data/csv_header.py, csv_rows.py, configs.py; kinfk/cli/output.py):
columns that are not joints copied through, ``--strict-columns``, typo columns refused, ``deg`` cells.

Every pose is compared with the same configurations given without the extra columns, or with
``robot.pose`` at values converted here (``math.radians``), never with numbers kinfk printed before.
"""

from __future__ import annotations

import csv
import functools
import io
import json
import math
from pathlib import Path

import numpy as np
import pytest

import kinfk
from kinfk.cli import main
from kinfk.data import configs as config_source

from conftest import ORACLE_TOL, ROBOTS, SEED, one_line, run_cli

UR5 = str(ROBOTS / "ur5.urdf")
PLANAR = str(ROBOTS / "planar_2r.urdf")
LINEAR = str(ROBOTS / "linear_axis.urdf")  # x_axis, z_axis prismatic; head_yaw revolute
GRIPPER = str(ROBOTS / "gripper.urdf")
N = 5
STAMPS = [1_700_000_000_123_456_789 + k for k in range(N)]  # nanoseconds: more digits than a float keeps


@functools.cache
def robot(path: str) -> kinfk.Robot:
    return kinfk.load(path)


def ur5_q() -> np.ndarray:
    return np.random.default_rng(SEED).uniform(-math.pi, math.pi, (N, 6))


def write(path: Path, header: list[str], rows: list[list[str]]) -> Path:
    path.write_text(",".join(header) + "\n" + "".join(",".join(row) + "\n" for row in rows))
    return path


def logged(tmp_path: Path, index: str = "") -> Path:
    """A pandas-style log: unnamed index column, a time stamp, the joints, a text column."""
    q = ur5_q()
    rows = [[str(k), str(STAMPS[k]), *(repr(float(v)) for v in q[k]), f"run {k}"] for k in range(N)]
    return write(tmp_path / "log.csv", [index, "time", *robot(UR5).joint_names, "note"], rows)


def plain(tmp_path: Path) -> Path:
    return write(tmp_path / "plain.csv", list(robot(UR5).joint_names), [[repr(float(v)) for v in row] for row in ur5_q()])


def pose(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[str, str]:
    assert main(["pose", UR5, "--link", "tool0", *args]) == 0, capsys.readouterr().err
    captured = capsys.readouterr()
    return captured.out, captured.err


@pytest.mark.parametrize("index", ["", "Unnamed: 0"])
def test_csv_output_copies_the_other_columns_first(tmp_path: Path, capsys: pytest.CaptureFixture[str], index: str) -> None:
    out, err = pose(capsys, "--configs", str(logged(tmp_path, index)))
    shown = '""' if not index else index
    assert err == f"kinfk: columns of {tmp_path / 'log.csv'} that are not joints, copied to the output: {shown}, time, note" + (
        " (--strict-columns refuses them)\n"
    )
    rows = list(csv.reader(io.StringIO(out)))
    reference = list(csv.reader(io.StringIO(pose(capsys, "--configs", str(plain(tmp_path)))[0])))
    assert rows[0] == [index, "time", "note", *reference[0]]
    assert [row[:3] for row in rows[1:]] == [[str(k), str(STAMPS[k]), f"run {k}"] for k in range(N)]
    assert [row[3:] for row in rows[1:]] == reference[1:]  # the poses, to the last digit


def test_jsonl_output_has_the_other_columns_as_keys(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    target = tmp_path / "poses.jsonl"
    pose(capsys, "--configs", str(logged(tmp_path)), "-o", str(target))
    records = [json.loads(line) for line in target.read_text().splitlines()]
    assert [list(r) for r in records] == [["", "time", "note", "poses"]] * N
    assert [r["time"] for r in records] == STAMPS  # every digit: copied as written, not through a float
    assert [r[""] for r in records] == list(range(N)) and records[1]["note"] == "run 1"
    reference = [json.loads(line) for line in pose(capsys, "--configs", str(plain(tmp_path)), "--json")[0].splitlines()]
    assert [r["poses"] for r in records] == [r["poses"] for r in reference]


def test_npy_output_says_the_columns_are_not_copied(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    target = tmp_path / "poses.npy"
    _, err = pose(capsys, "--configs", str(logged(tmp_path)), "-o", str(target))
    assert f"not copied ({target} holds the matrices only)" in err
    expected = np.array([robot(UR5).pose("tool0", q) for q in ur5_q()])
    assert np.array_equal(np.load(target)[:, 0], expected)


def test_copied_text_is_quoted_and_defused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    configs = tmp_path / "qs.csv"
    configs.write_text('label,shoulder,elbow,t\n"a, b",0,0,-0.5\n=HYPERLINK(1),0,0,.5\n')
    out = io.StringIO(main(["pose", PLANAR, "--configs", str(configs)]) == 0 and capsys.readouterr().out)
    rows = list(csv.reader(out))
    assert [row[:2] for row in rows[1:]] == [["a, b", "-0.5"], ["'=HYPERLINK(1)", ".5"]]  # numbers stay numbers
    assert main(["pose", PLANAR, "--configs", str(configs), "--json"]) == 0
    records = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert [(r["label"], r["t"]) for r in records] == [("a, b", -0.5), ("=HYPERLINK(1)", 0.5)]


def test_strict_columns_refuses_them(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    configs = write(tmp_path / "qs.csv", ["shoulder", "time", "elbow"], [["0", "1", "0"]])
    assert main(["pose", PLANAR, "--configs", str(configs), "--strict-columns"]) == 2
    err = capsys.readouterr().err
    assert (
        one_line(err) and f"{configs}:1: header: robot 'planar_2r': unknown joint 'time'" in err and "(--strict-columns)" in err
    )
    assert main(["pose", PLANAR, "--configs", str(logged(tmp_path)), "--strict-columns"]) == 2
    assert "(--strict-columns: a column has no name)" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("header", "needle"),
    [
        (["time", "shoulder", "elbw"], "column 'elbw' is not a joint of robot 'planar_2r'; did you mean 'elbow'?"),
        (["time", "shoulder", "Elbow"], "did you mean 'elbow'?"),
        (["time", "shoulde", "elbow"], "did you mean 'shoulder'?"),
    ],
)
def test_a_column_close_to_a_missing_joint_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], header: list[str], needle: str
) -> None:
    configs = write(tmp_path / "qs.csv", header, [["0", "0", "0"]])
    assert main(["pose", PLANAR, "--configs", str(configs), "-o", str(tmp_path / "out.csv")]) == 2
    err = capsys.readouterr().err
    assert one_line(err) and needle in err and not (tmp_path / "out.csv").exists()


def test_a_column_close_to_a_joint_the_header_holds_is_copied(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    configs = write(tmp_path / "qs.csv", ["shoulder", "elbow", "elbow_velocity"], [["0", "0", "3"]])
    assert main(["pose", PLANAR, "--configs", str(configs)]) == 0
    assert capsys.readouterr().out.splitlines()[1].startswith("3,")


@pytest.mark.parametrize(
    ("path", "header", "needle"),
    [
        (
            GRIPPER,
            ["wrist", "left_finger_joint", "right_finger_joint"],
            "column 'right_finger_joint': joint 'right_finger_joint'",
        ),
        (PLANAR, ["shoulder", "elbow", "tool_joint"], "it is fixed"),
        (PLANAR, ["time", "t"], "no column of the header is a joint of robot 'planar_2r'"),
        (PLANAR, ["time", "shoulder", "time"], "column 'time' appears twice in the header (columns 1 and 3)"),
    ],
    ids=["mimic", "fixed", "no-joint", "twice"],
)
def test_other_headers_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], path: str, header: list[str], needle: str
) -> None:
    configs = write(tmp_path / "qs.csv", header, [["0"] * len(header)])
    assert main(["pose", path, "--configs", str(configs)]) == 2
    err = capsys.readouterr().err
    assert one_line(err) and needle in err, err


def test_a_poses_column_cannot_go_to_json_lines(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    configs = write(tmp_path / "qs.csv", ["poses", "shoulder", "elbow"], [["1", "0", "0"]])
    assert main(["pose", PLANAR, "--configs", str(configs), "--json"]) == 2
    assert "would clash with the JSON Lines key 'poses'" in capsys.readouterr().err
    assert main(["pose", PLANAR, "--configs", str(configs)]) == 0  # CSV has no such key


def test_view_trajectory_with_a_time_column(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["view", UR5, "--trajectory", str(logged(tmp_path)), "--html", str(tmp_path / "page.html")]) == 0
    assert 'that are not joints, not used: "", time, note' in capsys.readouterr().err


# --- deg cells ------------------------------------------------------------------------------------
def test_deg_cells_equal_radians(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    degrees = [[30.0, -45.5], [90.0, 0.0], [179.0, 1e-3]]
    cells = [["30deg", " -45.5 deg "], ["90deg", "0"], [repr(math.radians(179.0)), "1e-3deg"]]  # mixed with radians
    configs = write(tmp_path / "qs.csv", ["shoulder", "elbow"], cells)
    target = tmp_path / "out.npy"
    assert main(["pose", PLANAR, "--configs", str(configs), "-o", str(target), "--link", "tool"]) == 0
    expected = [robot(PLANAR).pose("tool", [math.radians(a), math.radians(b)]) for a, b in degrees]
    np.testing.assert_allclose(np.load(target)[:, 0], expected, rtol=0, atol=ORACLE_TOL)


def test_deg_flag_reads_every_angle_as_degrees_and_leaves_metres(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    configs = write(tmp_path / "qs.csv", ["x_axis", "head_yaw", "z_axis"], [["0.25", "90", "0.1"], ["0.5", "45deg", "0"]])
    target = tmp_path / "out.npy"
    assert main(["pose", LINEAR, "--configs", str(configs), "--deg", "--all", "-o", str(target)]) == 0
    names = robot(LINEAR).joint_names
    rows = [
        {"x_axis": 0.25, "head_yaw": math.radians(90), "z_axis": 0.1},
        {"x_axis": 0.5, "head_yaw": math.radians(45), "z_axis": 0.0},
    ]
    expected = [robot(LINEAR).fk([row[n] for n in names]).array for row in rows]
    np.testing.assert_allclose(np.load(target), expected, rtol=0, atol=ORACLE_TOL)


def test_deg_flag_on_an_npy_batch(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    names = robot(LINEAR).joint_names
    given = np.array([[0.25 if n != "head_yaw" else 60.0 for n in names]])
    np.save(tmp_path / "qs.npy", given)
    target = tmp_path / "out.npy"
    assert main(["pose", LINEAR, "--configs", str(tmp_path / "qs.npy"), "--deg", "--all", "-o", str(target)]) == 0
    q = [math.radians(v) if n == "head_yaw" else v for n, v in zip(names, given[0], strict=True)]
    np.testing.assert_allclose(np.load(target)[0], robot(LINEAR).fk(q).array, rtol=0, atol=ORACLE_TOL)


@pytest.mark.parametrize(
    ("cell", "needle"),
    [
        ("0.1deg", "3: joint 'x_axis' is prismatic; give metres, not degrees"),
        ("90DEG", "3: '90DEG' is not a number"),
        ("90 degrees", "3: '90 degrees' is not a number"),
        ("deg", "3: 'deg' is not a number"),
        ("infdeg", "3: NaN or infinite joint value"),
    ],
)
def test_bad_deg_cells_name_their_line(tmp_path: Path, capsys: pytest.CaptureFixture[str], cell: str, needle: str) -> None:
    configs = write(tmp_path / "qs.csv", ["x_axis", "head_yaw", "z_axis"], [["0", "0", "0"], [cell, "0", "0"]])
    assert main(["pose", LINEAR, "--configs", str(configs)]) == 2
    err = capsys.readouterr().err
    assert one_line(err) and f"{configs}:{needle}" in err, err


def test_deg_cells_in_a_later_chunk(tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(config_source, "CHUNK_ROWS", 2)  # plain chunks, then one with deg cells, then plain
    rows = [["0", "0"], ["0.5", "0.25"], ["90deg", "45deg"], ["1", "2"], ["3", "4"]]
    configs = write(tmp_path / "qs.csv", ["shoulder", "elbow"], rows)
    target = tmp_path / "out.npy"
    assert main(["pose", PLANAR, "--configs", str(configs), "-o", str(target), "--link", "tool"]) == 0
    q = [[0, 0], [0.5, 0.25], [math.radians(90), math.radians(45)], [1, 2], [3, 4]]
    np.testing.assert_allclose(np.load(target)[:, 0], [robot(PLANAR).pose("tool", row) for row in q], rtol=0, atol=ORACLE_TOL)


def test_log_with_deg_cells_through_a_subprocess(tmp_path: Path) -> None:
    configs = write(
        tmp_path / "log.csv", ["", "time", "shoulder", "elbow"], [["0", "0.0", "90deg", "0"], ["1", "0.5", "0", "90deg"]]
    )
    result = run_cli("pose", PLANAR, "--configs", str(configs), "--quat", "xyzw")
    assert result.returncode == 0, result.stderr
    rows = list(csv.reader(io.StringIO(result.stdout)))
    assert rows[0][:2] == ["", "time"] and rows[0][2:] == [
        "tool.x",
        "tool.y",
        "tool.z",
        "tool.qx",
        "tool.qy",
        "tool.qz",
        "tool.qw",
    ]
    # l1 = 1, l2 = 0.5: shoulder 90 deg puts the tool at (0, 1.5); elbow 90 deg at (1, 0.5)
    assert [float(v) for v in rows[1][2:4]] == pytest.approx([0.0, 1.5], abs=ORACLE_TOL)
    assert [float(v) for v in rows[2][2:4]] == pytest.approx([1.0, 0.5], abs=ORACLE_TOL)
    assert 'copied to the output: "", time' in result.stderr


def test_one_joint_column_beside_others(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    configs = write(tmp_path / "qs.csv", ["time", "shoulder", "note"], [["0", "90deg", "a"], ["1", "0", "b"]])
    assert main(["pose", PLANAR, "--configs", str(configs), "--link", "tool"]) == 0
    rows = list(csv.reader(io.StringIO(capsys.readouterr().out)))
    assert [row[:2] for row in rows[1:]] == [["0", "a"], ["1", "b"]]
    assert [float(v) for v in rows[1][2:4]] == pytest.approx([0.0, 1.5], abs=ORACLE_TOL)  # shoulder at 90 deg, elbow at 0


def test_view_strict_columns(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    args = ["view", UR5, "--trajectory", str(logged(tmp_path, "Unnamed: 0")), "--html", str(tmp_path / "page.html")]
    assert main([*args, "--strict-columns"]) == 2
    err = capsys.readouterr().err
    assert one_line(err) and "unknown joint 'Unnamed: 0'" in err and not (tmp_path / "page.html").exists()
