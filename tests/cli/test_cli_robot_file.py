"""The robot FILE argument (kinfk/cli/options/robot_file.py): xacro arguments in xacro's own positional
form (``FILE NAME:=VALUE``) and ``-`` for stdin, through ``main([...])`` and a real subprocess.

The oracle is tests/xacro's arm written out by hand (arm_left_by_hand.urdf: ``prefix:=left_``).
"""

from __future__ import annotations

import io
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from mesh_writers import cube_triangles, stl_binary

import kinfk
from kinfk.cli import main

from conftest import ORACLE_TOL, REPO, ROBOTS, one_line, run_cli

ARM = str(REPO / "tests" / "xacro" / "kinfk_arm_description" / "urdf" / "arm.urdf.xacro")
LEFT_BY_HAND = REPO / "tests" / "xacro" / "arm_left_by_hand.urdf"
UR5 = str(ROBOTS / "ur5.urdf")


@pytest.mark.parametrize(
    "args",
    [
        ["pose", ARM, "prefix:=left_", "--link", "left_tool0"],  # right after FILE, as xacro takes them
        ["pose", ARM, "--link", "left_tool0", "prefix:=left_"],  # after an option
        ["pose", "--link", "left_tool0", ARM, "prefix:=left_", "tool:=true"],  # two, FILE last of the options
        ["tree", ARM, "prefix:=left_"],
        ["info", ARM, "prefix:=left_"],
        ["chain", ARM, "prefix:=left_", "--to", "left_tool0"],
    ],
    ids=["pose", "pose-after-option", "pose-two", "tree", "info", "chain"],
)
def test_positional_xacro_args_equal_xacro_arg(args: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    assert main(args) == 0, capsys.readouterr().err
    positional = capsys.readouterr()
    option_form = [a for a in args if ":=" not in a] + [f"--xacro-arg={a}" for a in args if ":=" in a]
    assert main(option_form) == 0
    assert positional == capsys.readouterr()
    assert "left_tool0" in positional.out


def test_positional_xacro_arg_poses_equal_the_hand_written_urdf(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["pose", ARM, "prefix:=left_", "--all", "--json"]) == 0
    by_hand = kinfk.load(LEFT_BY_HAND)
    for link, record in json.loads(capsys.readouterr().out)["poses"].items():
        np.testing.assert_allclose(record["matrix"], by_hand.fk(np.zeros(by_hand.dof))[link], rtol=0, atol=ORACLE_TOL)


def test_check_takes_positional_xacro_args_among_its_files(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", "--json", "--strict", ARM, "prefix:=left_", UR5]) == 0
    assert json.loads(capsys.readouterr().out) == []
    assert main(["check", ARM, "--strict", "prefx:=left_"]) == 2  # after an option too; a typo is refused
    assert "prefx" in capsys.readouterr().err


def test_an_argument_the_file_does_not_declare_is_refused(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["pose", ARM, "prefx:=left_"]) == 2
    err = capsys.readouterr().err
    assert one_line(err) and "did you mean 'prefix'?" in err


def test_xacro_args_to_a_urdf_file_are_said_to_be_unused(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["tree", UR5, "prefix:=left_"]) == 0
    assert "robots/ur5.urdf is read as URDF, not expanded with xacro: its xacro arguments are not used (prefix)" in (
        capsys.readouterr().err
    )


@pytest.mark.parametrize("item", ["left_", "./a:=b", "1x:=2"])
def test_other_extra_positionals_stay_unrecognised(item: str, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as stop:
        main(["tree", ARM, item])
    assert stop.value.code == 2
    assert f"unrecognized arguments: {item}" in capsys.readouterr().err


def test_positional_xacro_args_through_a_subprocess() -> None:
    result = run_cli("pose", ARM, "prefix:=left_", "--link", "left_tool0", "--json")
    assert result.returncode == 0, result.stderr
    matrix = np.array(json.loads(result.stdout)["poses"]["left_tool0"]["matrix"])
    np.testing.assert_allclose(matrix, kinfk.load(LEFT_BY_HAND).fk(np.zeros(3))["left_tool0"], rtol=0, atol=ORACLE_TOL)
    assert "NAME:=VALUE arguments after it set <xacro:arg> values" in " ".join(run_cli("tree", "--help").stdout.split())


# --- FILE - : stdin ---------------------------------------------------------------------------
class _Stdin(io.TextIOWrapper):
    def __init__(self, data: bytes, tty: bool = False) -> None:
        super().__init__(io.BytesIO(data))
        self._tty = tty

    def isatty(self) -> bool:
        return self._tty


def feed(monkeypatch: pytest.MonkeyPatch, data: bytes, tty: bool = False) -> None:
    monkeypatch.setattr(sys, "stdin", _Stdin(data, tty))


@pytest.mark.parametrize(
    "args",
    [
        ["pose", "-q", "elbow_joint=0.5", "--all", "--json"],
        ["tree"],
        ["chain", "--to", "tool0", "-q", "shoulder_lift_joint=-90deg"],
    ],
    ids=lambda args: args[0],
)
def test_stdin_prints_what_the_file_prints(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], args: list[str]
) -> None:
    command, *rest = args
    assert main([command, UR5, *rest]) == 0
    from_file = capsys.readouterr()
    feed(monkeypatch, Path(UR5).read_bytes())
    assert main([command, "-", *rest]) == 0
    assert capsys.readouterr() == from_file


def test_info_names_stdin(monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    feed(monkeypatch, Path(UR5).read_bytes())
    assert main(["info", "-", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["file"] == "<stdin>"
    feed(monkeypatch, (ROBOTS / "gripper.urdf").read_bytes())  # one warning, which check lists given the same URDF
    assert main(["info", "-"]) == 0
    assert "findings  1 warning (kinfk check - lists them, given the same URDF)" in capsys.readouterr().out.splitlines()


def test_messages_name_stdin(monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    feed(monkeypatch, b'<robot name="r">\n<link name="a"/>\n<joint name="j" type="revolute">\n</robot>\n')
    assert main(["pose", "-"]) == 1
    err = capsys.readouterr().err
    assert one_line(err) and err.startswith("kinfk: <stdin>:")


def test_stdin_over_the_size_limit_is_refused(monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    from kinfk.urdf import safexml

    monkeypatch.setattr(safexml, "MAX_FILE_BYTES", 100)  # read_stdin reads at most one byte more
    feed(monkeypatch, Path(UR5).read_bytes())
    assert main(["tree", "-"]) == 1
    err = capsys.readouterr().err
    assert one_line(err) and "<stdin>" in err and "file is 101 bytes" in err and "at most 100" in err
    assert sys.stdin.buffer.read() != b""  # the rest was never read


def test_a_terminal_is_not_waited_on(monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    feed(monkeypatch, b"", tty=True)
    assert main(["tree", "-"]) == 2
    err = capsys.readouterr().err
    assert one_line(err) and "stdin is a terminal; pipe a robot into it" in err


def test_view_watch_of_stdin_is_usage(monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    feed(monkeypatch, Path(UR5).read_bytes())
    assert main(["view", "-", "--watch"]) == 2
    assert "stdin (-) is read once" in capsys.readouterr().err


def test_xacro_on_stdin_with_xacro_and_positional_args(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.chdir(Path(ARM).parent)  # its includes and $(find) are found from the working directory
    feed(monkeypatch, Path(ARM).read_bytes())
    assert main(["pose", "-", "--xacro", "prefix:=left_", "--all", "--json"]) == 0
    by_hand = kinfk.load(LEFT_BY_HAND)
    for link, record in json.loads(capsys.readouterr().out)["poses"].items():
        np.testing.assert_allclose(record["matrix"], by_hand.fk(np.zeros(by_hand.dof))[link], rtol=0, atol=ORACLE_TOL)


def test_xacro_on_stdin_without_xacro_is_read_as_urdf(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.chdir(Path(ARM).parent)
    feed(monkeypatch, Path(ARM).read_bytes())
    assert main(["tree", "-", "prefix:=left_"]) == 1
    err = capsys.readouterr().err
    assert one_line(err) and err.startswith("kinfk: <stdin>:") and "xacro element in URDF" in err and "pass --xacro" in err


MESH_URDF = """<robot name="m"><link name="a"><visual><geometry><mesh filename="meshes/cube.stl"/></geometry></visual></link></robot>
"""


def test_relative_meshes_of_stdin_resolve_from_the_working_directory(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "meshes").mkdir()
    stl_binary(tmp_path / "meshes" / "cube.stl", cube_triangles())
    (tmp_path / "elsewhere").mkdir()
    pages = {}
    for cwd in (tmp_path, tmp_path / "elsewhere"):
        monkeypatch.chdir(cwd)
        feed(monkeypatch, MESH_URDF.encode())
        assert main(["view", "-", "--html", str(tmp_path / "page.html")]) == 0
        pages[cwd] = capsys.readouterr().err
    assert "not found" not in pages[tmp_path]
    assert "mesh 'meshes/cube.stl' not found" in pages[tmp_path / "elsewhere"]


def test_stdin_through_a_subprocess() -> None:
    command = [sys.executable, "-m", "kinfk", "pose", "-", "-q", "shoulder=90deg", "-q", "elbow=0", "--json"]
    result = subprocess.run(
        command, input=Path(ROBOTS / "planar_2r.urdf").read_text(), capture_output=True, text=True, timeout=60
    )
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)["poses"]["tool"]["xyz"] == pytest.approx([0.0, 1.5, 0.0], abs=ORACLE_TOL)
    xacro_in = subprocess.run(
        [sys.executable, "-m", "kinfk", "tree", "-", "--xacro", "prefix:=left_"],
        input=Path(ARM).read_text(), capture_output=True, text=True, timeout=60, cwd=Path(ARM).parent,
    )  # fmt: skip
    assert xacro_in.returncode == 0, xacro_in.stderr
    assert "left_tool0" in xacro_in.stdout
