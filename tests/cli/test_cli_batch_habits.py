"""``--configs`` habits (issue 25 item 4): a CSV whose first line is numbers says it has no header,
and a folder of CSV files says what it holds and what a folder is read as."""

from __future__ import annotations

from pathlib import Path

import pytest

from kinfk.cli import main

from conftest import ROBOTS, one_line

UR5 = str(ROBOTS / "ur5.urdf")
UR5_JOINTS = ("shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint", "wrist_3_joint")
VECTOR = "0,0.5,-1.2,0,0,0"


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_a_headerless_csv_says_it_has_no_header(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "log.csv"
    path.write_text(f"{VECTOR}\n0,0,0,0,0,0\n")
    code, out, err = run(capsys, "pose", UR5, "--configs", str(path), "--link", "tool0")
    assert (code, out) == (2, "") and one_line(err), err
    assert err == (
        f"kinfk: {path}:1: no header: line 1 is 6 numbers; a CSV of configurations starts with a line naming the joint"
        f" of each column, e.g. {','.join(UR5_JOINTS)} (the 6 joints of robot 'ur5', in order)\n"
    )


@pytest.mark.parametrize("extra", [[], ["-o", "out.parquet"], ["-o", "out/"], ["--deg"], ["--json"]])
def test_a_folder_of_csv_files_says_what_it_holds(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], extra: list[str]
) -> None:
    monkeypatch.chdir(tmp_path)
    logs = tmp_path / "logs"
    (logs / "day2").mkdir(parents=True)
    for name in ("b.csv", "a.csv", "day2/c.CSV", "notes.txt", ".hidden.csv"):
        (logs / name).write_text(f"{','.join(UR5_JOINTS)}\n{VECTOR}\n")
    code, out, err = run(capsys, "pose", UR5, "--configs", "logs", "--link", "tool0", *extra)
    assert (code, out) == (2, "") and one_line(err), err
    assert err == (
        "kinfk: --configs logs: a folder is read as a Parquet dataset (its *.parquet files, written to -o FOLDER),"
        " and it holds no Parquet files but 3 .csv files: give one file at a time, e.g. --configs logs/a.csv\n"
    )
    assert not (tmp_path / "out").exists() and not (tmp_path / "out.parquet").exists()


def test_a_folder_given_to_a_csv_only_option_says_what_it_holds(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "logs").mkdir()
    for name in ("a.csv", "b.npy"):
        (tmp_path / "logs" / name).write_text("")
    code, out, err = run(capsys, "jacobian", UR5, "--link", "tool0", "--configs", "logs")
    assert (code, out) == (2, "") and one_line(err), err
    assert (
        err
        == "kinfk: logs: is a folder, holding 1 .csv file and 1 .npy file; expected one .csv or .npy file of configurations, e.g. logs/a.csv\n"
    )
