"""One number grammar (issue 23, item 7): every path that reads a number from text refuses a 1 MB
hostile token in linear time, in one line, and all of them accept and refuse the same tricky words.

The paths: a URDF attribute (``kinfk check``, and the raw-text scan of a number list holding a TAB),
``<robot version>``, ``-q``, ``--floating``, ``--planar``, ``--point``, a batch CSV cell
(``pose --configs``), a copied CSV cell (a column that is not a joint, written to CSV and JSON
Lines), ``--time-budget``, ``--fps``, ``--port``, ``--max-indent``, the port of a viewer request's
Host header and the PID in a partial output's name. One child process (this file run as a script)
runs every path on every token and times each; the module's tests judge what it saw.

The bound, :data:`TOKEN_BOUND_S`, is generous on purpose: a linear scan of 1 MB stays far under it
on every path, while the backtracking pattern the CLI once had (``[0-9]+\\.?[0-9]*``) ran far past
it for 20 kB of digits ending in a letter and grows with the square (the figures, measured once:
docs/performance.md). Five seconds separates the two on a loaded
2-core CI machine without a false alarm; the child gives up on a token at :data:`ABANDON_S` (a
SIGALRM, which ``re`` heeds mid-match) so that old code fails in minutes, not hours.
"""

from __future__ import annotations

import contextlib
import csv
import importlib
import io
import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import pytest

from conftest import REPO

N = 10**6  # characters of a hostile token
TOKEN_BOUND_S = 5.0  # per token and path (see the module's docstring)
ABANDON_S = 2 * TOKEN_BOUND_S  # the child stops a token's run here, and skips the path's other tokens
CHILD_TIMEOUT_S = 600  # every path on every token, a bound against a hang (the child's time: docs/performance.md)

# Hostile tokens: each a near-number that a backtracking or per-character-quadratic reader chokes on.
TOKENS = {
    "digits-x": "1" * N + "x",
    "digit-dots": "1." * (N // 2),
    "exponent-x": "1e" + "1" * N + "x",
    "digits-degx": "1" * N + "degx",
    "digits-spaces-de": "1" * N + " \t" * 10 + "de",
    "digits-DEG": "1" * N + "DEG",
    "dots": "." * N,
    "signs": "+-" * (N // 2),
    "infinit": "infinit" * (N // 7),
    "infinity-y": "infinity" + "y" * N,
    "blanks": " \t" * (N // 4) + "1" + " \t" * (N // 4) + "x",
    "number-list-x": "1 " * (N // 2) + "x",
    "arabic-indic": "\u0661" * N,  # float() reads it as 1.11e999999
    "underscores": "1_" * (N // 2) + "1",  # float() reads it
}
CSV_UNSAFE = ("\r", "\n", ",", '"')  # a token holding these is not one CSV cell


def _robot(folder: Path) -> Path:
    """A slider (prismatic j along x) with a tool link, a floating and a planar joint."""
    path = folder / "robot.urdf"
    path.write_text(
        """<?xml version="1.0"?>
<robot name="r">
  <link name="base"/>
  <link name="slider"/>
  <link name="tool"/>
  <link name="body"/>
  <link name="cart"/>
  <joint name="j" type="prismatic">
    <parent link="base"/><child link="slider"/><axis xyz="1 0 0"/>
    <limit lower="-1e6" upper="1e6" effort="1" velocity="1"/>
  </joint>
  <joint name="t" type="fixed"><parent link="slider"/><child link="tool"/></joint>
  <joint name="f" type="floating"><parent link="base"/><child link="body"/></joint>
  <joint name="p" type="planar"><parent link="base"/><child link="cart"/><axis xyz="0 0 1"/></joint>
</robot>
"""
    )
    return path


def _slider(folder: Path, origin: str = "0 0 0") -> Path:
    """The slider alone (no free joints, so no notes on stderr), the tool at ``origin``."""
    path = folder / "slider.urdf"
    path.write_text(
        f"""<?xml version="1.0"?>
<robot name="r">
  <link name="base"/>
  <link name="slider"/>
  <link name="tool"/>
  <joint name="j" type="prismatic">
    <parent link="base"/><child link="slider"/><axis xyz="1 0 0"/>
    <limit lower="-1e6" upper="1e6" effort="1" velocity="1"/>
  </joint>
  <joint name="t" type="fixed"><parent link="slider"/><child link="tool"/><origin xyz="{origin}"/></joint>
</robot>
"""
    )
    return path


# --- the child: every path, every token ---------------------------------------------------------


def _main(argv: list[str]) -> tuple[int, str, str]:
    """kinfk.cli.main(argv) -> (exit code, stdout, stderr); argparse's SystemExit is its code."""
    from kinfk.cli import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(argv)
        except SystemExit as stop:
            code = stop.code if isinstance(stop.code, int) else 2
    return code, out.getvalue(), err.getvalue()


def _xml(token: str) -> str:
    return token.replace("&", "&amp;").replace("<", "&lt;").replace('"', "&quot;")


def _check(path: Path) -> dict:
    code, out, err = _main(["check", "--no-config", "--format", "json", str(path)])
    findings = [[f["code"], f["line"], f["element"]] for f in json.loads(out)] if out else []
    return {"code": code, "err": err[-500:], "findings": findings}


def _urdf_attribute(folder: Path, token: str) -> dict:
    path = folder / "attribute.urdf"
    path.write_text(_slider(folder).read_text().replace('lower="-1e6"', f'lower="{_xml(token)}"'))
    return _check(path)


def _urdf_list(folder: Path, token: str) -> dict:
    """A number list with a TAB in it: the raw-text scan (kinfk.urdf.safexml) reads it whole."""
    path = folder / "list.urdf"
    path.write_text(_slider(folder, f"0\t0 {_xml(token)}").read_text())
    return _check(path)


def _robot_version(folder: Path, token: str) -> dict:
    path = folder / "version.urdf"
    path.write_text(_slider(folder).read_text().replace('<robot name="r">', f'<robot name="r" version="1.{_xml(token)}">'))
    return _check(path)


def _option(argv: Callable[[Path, str], list[str]]) -> Callable[[Path, str], dict]:
    def run(folder: Path, token: str) -> dict:
        code, _, err = _main(argv(folder, token))
        return {"code": code, "err": err}

    return run


def _csv_cell(folder: Path, token: str) -> dict:
    table = folder / "cells.csv"
    table.write_text(f"j\n0.5\n{token}\n")
    code, _, err = _main(["pose", str(_slider(folder)), "--configs", str(table), "--link", "tool", "-o", str(folder / "out.csv")])
    return {"code": code, "err": err}


def _copied_expected(token: str) -> dict[str, str]:
    """What a copied cell becomes, derived from the README's words: the blanks around a cell are
    not part of it; CSV shows a control character as its Python escape (a TAB as backslash-t) and
    puts a ' before text that starts like a spreadsheet formula (= + - @); JSON Lines holds text as
    a string, exactly."""
    text = token.strip(" \t\r\n")
    shown = text.replace("\t", "\\t")
    return {".csv": "'" + shown if shown.startswith(("=", "+", "-", "@")) else shown, ".jsonl": text}


def _copied_cell(folder: Path, token: str) -> dict:
    """A column that is not a joint is copied as it is: to CSV (a spreadsheet-safe text) and JSON Lines."""
    table = folder / "copied.csv"
    table.write_text(f"j,note\n0.5,{token}\n")
    csv.field_size_limit(2 * N)  # to read the output back
    copied, expected = {}, _copied_expected(token)
    for suffix in (".csv", ".jsonl"):
        out = folder / f"copied_out{suffix}"
        code, _, err = _main(["pose", str(_slider(folder)), "--configs", str(table), "--link", "tool", "-o", str(out)])
        note = None
        if code == 0:
            text = out.read_text()
            note = json.loads(text)["note"] if suffix == ".jsonl" else next(csv.DictReader(io.StringIO(text)))["note"]
        copied[suffix] = {"code": code, "err": err[-300:], "as_expected": note == expected[suffix], "head": str(note)[:80]}
    return copied


def _host_header(folder: Path, token: str) -> dict:
    from kinfk.view.server import host_allowed

    try:
        return {"allowed": host_allowed(f"127.0.0.1:{token}", "127.0.0.1", 7000), "error": ""}
    except Exception as err:  # what the viewer's request handler would have met
        return {"allowed": None, "error": f"{type(err).__name__}: {str(err)[:200]}"}


PATHS: dict[str, Callable[[Path, str], dict]] = {
    "urdf-attribute": _urdf_attribute,
    "urdf-list-raw-scan": _urdf_list,
    "robot-version": _robot_version,
    "-q": _option(lambda d, t: ["pose", str(_slider(d)), "-q", f"j={t}"]),
    "--floating": _option(lambda d, t: ["pose", str(_robot(d)), "--floating", f"f=0,0,{t},0,0,0"]),
    "--planar": _option(lambda d, t: ["pose", str(_robot(d)), "--planar", f"p=0,{t},0"]),
    "--point": _option(lambda d, t: ["jacobian", str(_slider(d)), "--link", "tool", "--point", "0", t, "0"]),
    "--time-budget": _option(lambda d, t: ["check", "--no-config", "--time-budget", t, str(_slider(d))]),
    "--fps": _option(lambda d, t: ["view", str(_slider(d)), "--html", str(d / "page.html"), "--fps", t]),
    "--port": _option(lambda d, t: ["view", str(_slider(d)), "--port", t]),
    "--max-indent": _option(lambda d, t: ["tree", str(_slider(d)), "--max-indent", t]),
    "csv-cell": _csv_cell,
    "copied-cell": _copied_cell,
    "host-header": _host_header,
}
CSV_PATHS = ("csv-cell", "copied-cell")
CSV_UNSAFE = ("\r", "\n", ",", '"')  # a token holding these is not one CSV cell


class _TooSlow(BaseException):
    """Raised by SIGALRM in the child: no handler of kinfk's catches a BaseException of its own."""


def _too_slow(signum: int, frame: object) -> None:
    raise _TooSlow


def _child(folder: Path) -> None:
    """Run every path on every token (a CSV path skips the tokens that are not one cell); print
    {path: {token: {"seconds": s, ...what the path saw}}} as JSON. A token that runs past
    :data:`ABANDON_S` is stopped ({"too_slow": true}) and the path's other tokens are skipped."""
    importlib.import_module("kinfk.cli")  # imported before the clock starts: meshcat and zmq take seconds
    importlib.import_module("kinfk.view.server")

    signal.signal(signal.SIGALRM, _too_slow)
    results: dict[str, dict[str, dict]] = {}
    for path, read in PATHS.items():
        results[path] = {}
        for name, token in TOKENS.items():
            if path in CSV_PATHS and any(c in token for c in CSV_UNSAFE):
                continue
            if any(seen.get("too_slow") or seen.get("skipped") for seen in results[path].values()):
                results[path][name] = {"skipped": True}
                continue
            start = time.perf_counter()
            signal.setitimer(signal.ITIMER_REAL, ABANDON_S)
            try:
                seen = read(folder, token)
            except _TooSlow:
                seen = {"too_slow": True}
            finally:
                signal.setitimer(signal.ITIMER_REAL, 0)
            results[path][name] = {"seconds": time.perf_counter() - start, **seen}
    print(json.dumps(results))


@pytest.fixture(scope="module")
def seen(tmp_path_factory: pytest.TempPathFactory) -> dict[str, dict[str, dict]]:
    """What every path did with every token, from one child process."""
    folder = tmp_path_factory.mktemp("hostile")
    try:
        # The child runs this file as a script: its folder is on sys.path, conftest's (tests/) is not.
        path = os.pathsep.join(p for p in (str(REPO / "tests"), os.environ.get("PYTHONPATH", "")) if p)
        done = subprocess.run(
            [sys.executable, __file__, str(folder)],
            capture_output=True,
            text=True,
            timeout=CHILD_TIMEOUT_S,
            cwd=REPO,
            env={**os.environ, "PYTHONPATH": path},
        )
    except subprocess.TimeoutExpired:
        pytest.fail(f"every path on {len(TOKENS)} tokens of {N} characters took over {CHILD_TIMEOUT_S} s")
    assert done.returncode == 0, done.stderr[-2000:]
    return {"folder": str(folder), **json.loads(done.stdout)}


def _timed(results: dict[str, dict], bound: float = TOKEN_BOUND_S) -> dict[str, dict]:
    """The path's results, each token run to its end within ``bound`` seconds."""
    for name, seen in results.items():
        assert not seen.get("too_slow") and not seen.get("skipped"), (name, f"stopped after {ABANDON_S} s", seen)
        assert seen["seconds"] < bound, (name, seen["seconds"])
    return results


# --- the tests ----------------------------------------------------------------------------------


def _one_line(err: str) -> bool:
    """A refusal as the CLI writes one: one short line, no traceback (a quoted value is cut short)."""
    return err.count("\n") == 1 and err.startswith("kinfk: ") and "Traceback" not in err and len(err) < 500


def _argparse_refusal(err: str, option: str) -> bool:
    """argparse's refusal of a value: its usage lines, then one short error line naming the option."""
    last = err.rstrip("\n").split("\n")[-1]
    return "Traceback" not in err and f"error: argument {option}: " in last and len(last) < 500


URDF_CODES = {"number-invalid", "number-too-long"}  # past 1,000 characters, the length is the finding
OPTIONS = ["-q", "--floating", "--planar", "--point", "--port"]
ARGPARSE_OPTIONS = ["--time-budget", "--fps", "--max-indent"]


@pytest.mark.parametrize("path", ["urdf-attribute", "urdf-list-raw-scan", "robot-version"])
def test_a_urdf_number_refuses_a_hostile_token_in_linear_time(path: str, seen: dict) -> None:
    line, element, codes = {
        "urdf-attribute": (8, "joint 'j'", URDF_CODES),
        "urdf-list-raw-scan": (10, "joint 't'", URDF_CODES),
        "robot-version": (2, "<robot>", {"robot-version"}),
    }[path]
    for name, result in _timed(seen[path]).items():
        assert result["code"] == 1 and "Traceback" not in result["err"], (name, result["err"])
        ((code, at, what),) = result["findings"]  # one finding: this number, where it is
        assert code in codes and (at, what) == (line, element), (name, result["findings"])


@pytest.mark.parametrize("option", OPTIONS)
def test_an_option_refuses_a_hostile_token_in_one_line_in_linear_time(option: str, seen: dict) -> None:
    for name, result in _timed(seen[option]).items():
        err = result["err"]
        assert result["code"] == 2 and _one_line(err), (name, len(err), err[:300], err[-300:])
        assert err.startswith(f"kinfk: {option} "), (name, err[:300])


@pytest.mark.parametrize("option", ARGPARSE_OPTIONS)
def test_an_option_type_refuses_a_hostile_token_in_linear_time(option: str, seen: dict) -> None:
    for name, result in _timed(seen[option]).items():
        assert result["code"] == 2 and _argparse_refusal(result["err"], option), (name, result["err"][-300:])


def test_a_csv_cell_refuses_a_hostile_token_naming_file_and_line(seen: dict) -> None:
    results = _timed(seen["csv-cell"])
    assert len(results) == sum(not any(c in t for c in CSV_UNSAFE) for t in TOKENS.values()) > 10
    for name, result in results.items():
        err = result["err"]
        assert result["code"] == 2 and _one_line(err), (name, err[:300])
        assert err.startswith(f"kinfk: {Path(seen['folder']) / 'cells.csv'}:3: "), (name, err[:300])


def test_a_copied_cell_is_copied_as_text_in_linear_time(seen: dict) -> None:
    for name, result in _timed(seen["copied-cell"], 2 * TOKEN_BOUND_S).items():  # two runs: CSV and JSON Lines
        for suffix in (".csv", ".jsonl"):
            copied = result[suffix]
            assert copied["code"] == 0 and copied["as_expected"], (name, suffix, copied)


def test_a_host_header_port_of_a_million_digits_is_another_host(seen: dict) -> None:
    for name, result in _timed(seen["host-header"]).items():
        assert (result["allowed"], result["error"]) == (False, ""), name


def test_a_host_header_of_ascii_digits_past_int_s_limit_is_refused_not_raised() -> None:
    from kinfk.view.server import host_allowed

    assert host_allowed("127.0.0.1:7000", "127.0.0.1", 7000)
    assert host_allowed("[::1]:7000", "::1", 7000)
    assert not host_allowed("127.0.0.1:" + "7" * 5000, "127.0.0.1", 7000)  # int() refuses 4,301 digits
    assert not host_allowed("127.0.0.1:" + "0" * 4996 + "7000", "127.0.0.1", 7000)  # no browser pads a port
    assert not host_allowed("127.0.0.1:7_000", "127.0.0.1", 7000)  # int() reads 7000
    assert not host_allowed("127.0.0.1:\u0667\u0660\u0660\u0660", "127.0.0.1", 7000)  # Arabic-Indic 7000


@pytest.mark.parametrize(
    "pid",
    [
        "9" * 230,  # about as long as a file name allows (255 bytes); int() took it, os.kill raised OverflowError
        str(2**31),  # one past pid_t: os.kill raised OverflowError, a traceback
        "\u0663",  # Arabic-Indic 3: str.isdigit() took it, int() read 3
        "+1",
    ],
)
def test_a_partial_output_whose_name_holds_no_pid_of_ours_is_left(pid: str, tmp_path: Path) -> None:
    """``OUT.kinfk-partial-PID`` is removed only for a PID of this machine that is gone: a name whose
    PID no process can have (past pid_t, not ASCII digits) is not kinfk's and stays."""
    table = tmp_path / "q.csv"
    table.write_text("j\n0.5\n")
    stray = tmp_path / f"out.csv.kinfk-partial-{pid}"
    stray.write_text("not ours")
    code, _, err = _main(
        ["pose", str(_slider(tmp_path)), "--configs", str(table), "--link", "tool", "-o", str(tmp_path / "out.csv")]
    )
    assert (code, "Traceback" in err) == (0, False), err[-500:]
    assert stray.read_text() == "not ours"
    assert next(csv.DictReader(io.StringIO((tmp_path / "out.csv").read_text())))["tool.x"] == "0.5"


# --- one grammar: the same words accepted and refused on every path ------------------------------

NOT_A_NUMBER, NOT_FINITE = "not a number", "not finite"
REFUSED, TEXT = "refused", "text"  # a path that does not say which; a copied cell kept as text
# The grammar of C's strtod (urdfdom) over ASCII: the value each word stands for, hand-read.
TRICKY: dict[str, float | str] = {
    "1e5": 1e5,
    ".5": 0.5,
    "5.": 5.0,
    "+.5e-3": 0.0005,
    " 1 ": 1.0,
    "-0": 0.0,
    "nan": NOT_FINITE,
    "inf": NOT_FINITE,
    "-Infinity": NOT_FINITE,
    "NaN": NOT_FINITE,
    "1e999": NOT_FINITE,  # a decimal of the grammar, too large for a double
    "1_0": NOT_A_NUMBER,  # float() reads 10
    "\u0661\u0660": NOT_A_NUMBER,  # Arabic-Indic 10: float() reads 10
    "\uff11\uff10": NOT_A_NUMBER,  # fullwidth 10: float() reads 10
    "\u0131nf": NOT_A_NUMBER,  # dotless i: re.IGNORECASE matched it, float() refuses it
    "\u0130nf": NOT_A_NUMBER,  # dotted capital I
    "\u00a01": NOT_A_NUMBER,  # a no-break space: float() strips it, XML does not
    "1\u2003": NOT_A_NUMBER,  # an em space
    "infinit": NOT_A_NUMBER,
    "1e": NOT_A_NUMBER,
    "e5": NOT_A_NUMBER,
    ".": NOT_A_NUMBER,
    "0x10": NOT_A_NUMBER,
    "1.5.": NOT_A_NUMBER,
    "+-1": NOT_A_NUMBER,
}


def _urdf_reads(word: str, folder: Path) -> float | str:
    """The tool's x when ``word`` is the first number of its <origin xyz>."""
    import kinfk

    try:
        robot = kinfk.load_string(_slider(folder, f"{_xml(word)} 0 0").read_text())
    except kinfk.InvalidRobotError as err:
        codes = {f.code for f in err.findings}
        assert codes in ({"number-invalid"}, {"number-not-finite"}), codes
        return NOT_A_NUMBER if codes == {"number-invalid"} else NOT_FINITE
    return float(robot.pose("tool", {"j": 0.0})[0, 3])


def _q_reads(word: str, folder: Path) -> float | str:
    code, out, err = _main(["pose", str(_slider(folder)), "-q", f"j={word}", "--link", "tool", "--json"])
    if code == 0:
        return float(json.loads(out)["poses"]["tool"]["xyz"][0])
    assert code == 2 and _one_line(err), err
    return NOT_A_NUMBER if "is not a number" in err else NOT_FINITE if "finite" in err else err


def _floating_reads(word: str, folder: Path) -> float | str:
    """The body's x when ``word`` is the x of its floating joint (whose origin is the identity)."""
    argv = ["pose", str(_robot(folder)), "-q", "j=0", "--planar", "p=0,0,0", "--floating", f"f={word},0,0,0,0,0"]
    code, out, err = _main([*argv, "--link", "body", "--json"])
    if code == 0:
        return float(json.loads(out)["poses"]["body"]["xyz"][0])
    assert code == 2 and _one_line(err) and err.startswith("kinfk: --floating "), err
    return REFUSED if "is not a finite number" in err else err


def _cell_reads(word: str, folder: Path) -> float | str:
    table = folder / "word.csv"
    table.write_bytes(f"j\n{word}\n".encode())
    code, out, err = _main(["pose", str(_slider(folder)), "--configs", str(table), "--link", "tool"])
    if code == 0:
        return float(next(csv.DictReader(io.StringIO(out)))["tool.x"])
    assert code == 2 and _one_line(err) and f"{table}:2: " in err, err
    return NOT_A_NUMBER if "is not a number" in err else NOT_FINITE if "infinite" in err else err


def _copied_reads(word: str, folder: Path) -> float | str:
    """A copied cell in JSON Lines: a finite number of the grammar is a JSON number, anything else text."""
    table = folder / "copied.csv"
    table.write_bytes(f"j,note\n0,{word}\n".encode())
    code, out, err = _main(["pose", str(_slider(folder)), "--configs", str(table), "--link", "tool", "--json"])
    assert code == 0, err
    note = json.loads(out)["note"]
    return TEXT if isinstance(note, str) else float(note)


@pytest.mark.parametrize("word", TRICKY)
def test_every_path_reads_a_word_alike(word: str, tmp_path: Path) -> None:
    expected = TRICKY[word]
    number = not isinstance(expected, str)
    read = {
        "urdf": _urdf_reads(word, tmp_path),
        "-q": _q_reads(word, tmp_path),
        "--floating": _floating_reads(word, tmp_path),
        "csv": _cell_reads(word, tmp_path),
        "copied": _copied_reads(word, tmp_path),
    }
    assert read == {
        "urdf": expected,
        "-q": expected,
        "--floating": expected if number else REFUSED,
        "csv": expected,
        "copied": expected if number else TEXT,
    }


if __name__ == "__main__":  # the child of the ``seen`` fixture
    _child(Path(sys.argv[1]))
