"""``--configs`` habits (issue 25 item 4): a CSV whose first line is numbers says it has no header,
and (next) a folder of CSV files."""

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
