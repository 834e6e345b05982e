"""argparse's own errors (a missing --link, ``--point 0 0``, an unknown option, a bad choice) are one
line naming where help is, ``kinfk: error: MESSAGE; see kinfk CMD --help``, exit code 2 (issue 25
item 4), through ``main([...])`` and a real process."""

from __future__ import annotations

import pytest

from kinfk.cli import main

from conftest import ROBOTS, one_line, run_cli

UR5 = str(ROBOTS / "ur5.urdf")


@pytest.mark.parametrize(
    ("argv", "says"),
    [
        (["jacobian", UR5], "the following arguments are required: --link; see kinfk jacobian --help"),
        (
            ["jacobian", UR5, "--link", "tool0", "--point", "0", "0"],
            "argument --point: expected 3 arguments; see kinfk jacobian --help",
        ),
        (["chain", UR5], "the following arguments are required: --to; see kinfk chain --help"),
        (["pose", UR5, "--bogus"], "unrecognized arguments: --bogus; see kinfk pose --help"),
        (
            ["pose", UR5, "--quat", "abc"],
            "argument --quat: invalid choice: 'abc' (choose from 'wxyz', 'xyzw'); see kinfk pose --help",
        ),
        (["tree", UR5, "--max-indent", "two"], "argument --max-indent: "),
        (["poes", UR5], "argument COMMAND: invalid choice: 'poes' (choose from "),
        ([], "the following arguments are required: COMMAND; see kinfk --help"),
    ],
)
def test_an_argparse_error_is_one_line_naming_the_help(capsys: pytest.CaptureFixture[str], argv: list[str], says: str) -> None:
    with pytest.raises(SystemExit) as stop:
        main(argv)
    out, err = capsys.readouterr()
    assert (stop.value.code, out) == (2, "") and one_line(err), err
    assert err.startswith(f"kinfk: error: {says}") and "usage:" not in err, err
    assert err.endswith(f"; see kinfk {argv[0]} --help\n" if argv and argv[0] != "poes" else "; see kinfk --help\n"), err


def test_an_argparse_error_quoting_a_long_value_stays_short(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        main(["pose", UR5, "--quat", "x" * 100_000])
    err = capsys.readouterr().err
    assert one_line(err) and len(err) < 500 and err.endswith("; see kinfk pose --help\n"), err[-300:]


def test_an_argparse_error_through_a_real_process() -> None:
    result = run_cli("jacobian", "robots/ur5.urdf", "--link", "tool0", "--point", "0", "0")
    assert (result.returncode, result.stdout) == (2, "")
    assert result.stderr == "kinfk: error: argument --point: expected 3 arguments; see kinfk jacobian --help\n"
