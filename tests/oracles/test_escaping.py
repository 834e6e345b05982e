"""Nothing a file names reaches a terminal or a CI log raw (issue 22, class 6).

One robot whose robot, link, joint, material and mesh names hold every class of character a
terminal or a CI log acts on (newline, CR, tab, C1 CSI U+009B, bidi overrides and isolates,
zero-width and BOM characters, GitHub's ``::error`` and legacy ``##[error]`` commands), robot files
and a batch CSV whose *file names* hold ESC and a newline, and a refused viewer request whose path
holds them: every subcommand and format is run through ``main()`` (or the server in process), and
no raw character of those classes reaches stdout, stderr or a log line in a human-readable format,
no line starts a workflow command kinfk did not mean, while JSON and SARIF keep the exact names.
"""

from __future__ import annotations

import json
import logging
import os
import re
import socket
import subprocess
import sys
import threading
from pathlib import Path
from urllib.parse import urlparse

import pytest

from kinfk.cli import main
from kinfk.errors import printable

from conftest import REPO, one_line

# what a terminal or a log viewer acts on, or hides: C0 (but the newline that ends a line), DEL,
# C1, soft hyphen, bidi marks, embeddings, overrides and isolates, zero-width and invisible format
# characters, BOM, interlinear annotations, lone surrogates, tag characters
RAW = re.compile(
    "[\x00-\x09\x0b-\x1f\x7f-\x9f\xad\u061c\u180e\u200b-\u200f\u2028-\u202e\u2060-\u206f"
    "\ufeff\ufff9-\ufffb\ud800-\udfff\U000e0000-\U000e007f]"
)
# a line GitHub's runner reads as a workflow command: `::` after leading white space, or the legacy
# `##[` anywhere in it (and Azure's ##vso[, TeamCity's ##teamcity[)
WORKFLOW_COMMAND = re.compile(r"^\s*::|##[A-Za-z]*\[", re.MULTILINE)
OUR_ANNOTATION = re.compile(r"^::(error|warning|notice) file=[^:\n]*(,line=\d+)?,title=[a-z0-9-]+::")

ROBOT = "bot\n::error file=r::robot\x9b31m"
BASE = "base\n::error file=a::x"
UP = "up\x9b31m\u202ekcatta\u2066"
TIP = "tip\t\r##[error]legacy\u200b\ufeff\x85"
ELBOW = "bras_épaule"  # normal Unicode: printed as it is
J1 = "j1\n::error file=j::joint\x9b2J"
J2 = "j2\u202e\u2069\u2028"
J3 = "肘"
MATERIAL = "mat\u202elairetam\r::warning::m"
MESH = "mesh\x9b2J\u202e\n::error::f.stl"
COLUMN = "::error file=c::col\x1b[2J\u202e"  # a batch CSV's column that is not a joint, copied first
CELL = "##[error]\x9b2J\u202eq\x1b]0;t\x07"  # a text cell of it
NAMES = (ROBOT, BASE, UP, TIP, J1, J2, MATERIAL, MESH)


def xml(text: str) -> str:
    """``text`` as an XML attribute value: every character outside printable ASCII a reference."""
    return "".join(c if " " <= c <= "~" and c not in "<>&\"'" else f"&#{ord(c)};" for c in text)


HOSTILE = f"""<?xml version="1.0"?>
<robot name="{xml(ROBOT)}">
  <link name="{xml(BASE)}">
    <visual><geometry><mesh filename="{xml(MESH)}"/></geometry></visual>
  </link>
  <link name="{xml(UP)}">
    <visual><geometry><box size="1 1 1"/></geometry><material name="{xml(MATERIAL)}"/></visual>
  </link>
  <link name="{xml(TIP)}"/>
  <link name="{xml(ELBOW)}"/>
  <joint name="{xml(J1)}" type="revolute">
    <parent link="{xml(BASE)}"/><child link="{xml(UP)}"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="{xml(J2)}" type="prismatic">
    <parent link="{xml(UP)}"/><child link="{xml(TIP)}"/>
    <axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="{xml(J3)}" type="continuous">
    <parent link="{xml(UP)}"/><child link="{xml(ELBOW)}"/><axis xyz="0 1 0"/>
  </joint>
</robot>
"""
PLAIN = """<robot name="plain"><link name="a"><visual><geometry><mesh filename="m.stl"/></geometry></visual></link><link name="b"/>
<joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
<limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>
"""
FILE_NAME = "r\x1b[2J\x1b]0;title\x07\n::error file=n::x\u202e\x9b.urdf"  # ESC, BEL, newline, bidi, C1
UNDECODABLE = os.fsdecode(b"bad\xff\x9b.urdf")  # bytes that are not UTF-8: lone surrogates in Python


@pytest.fixture
def files(tmp_path: Path) -> dict[str, Path]:
    (tmp_path / "hostile.urdf").write_text(HOSTILE, encoding="utf-8")
    named = tmp_path / "named"
    named.mkdir()
    (named / FILE_NAME).write_text(PLAIN)
    (named / UNDECODABLE).write_text(PLAIN)
    configs = tmp_path / "cfg\x1b[31m\u202e.csv"  # a batch CSV reads a line per row: no newline in a cell
    configs.write_text(f'"{COLUMN}",time,{J3}\n"{CELL}",0.5,0.25\n=HYPERLINK(1),1.5,0\n', encoding="utf-8")
    return {"robot": tmp_path / "hostile.urdf", "named": named, "configs": configs}


def run(capsys: pytest.CaptureFixture[str], *argv: object) -> tuple[int, str, str]:
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def assert_safe(text: str, annotations: bool = False) -> None:
    """No raw control, C1, bidi or invisible character; no workflow command kinfk did not write
    (with ``annotations``, every line is one of kinfk's own ``::error file=...::`` lines)."""
    raw = sorted({f"U+{ord(c):04X}" for c in RAW.findall(text)})
    assert not raw, f"raw {raw} in {text!r}"
    lines = text.splitlines()
    if annotations:
        assert all(OUR_ANNOTATION.match(line) for line in lines), text
        lines = [OUR_ANNOTATION.sub("", line) for line in lines]  # the message: nothing may start there
        assert not any("##[" in line or re.match(r"##[A-Za-z]*\[", line) for line in lines), text
        return
    commands = [m.group() for m in WORKFLOW_COMMAND.finditer(text)]
    assert not commands, f"workflow commands {commands} in {text!r}"


def shown(name: str) -> str:
    """How a name appears in text output: what kinfk.errors.printable makes of it."""
    return printable(name, limit=None)


# --- printable: the one function ------------------------------------------------------------------
@pytest.mark.parametrize(
    ("raw", "escaped"),
    [
        ("a\nb", "a\\nb"),
        ("a\rb\tc", "a\\rb\\tc"),
        ("\x1b[2J", "\\x1b[2J"),
        ("\x07\x7f", "\\x07\\x7f"),
        ("\x9b31m", "\\x9b31m"),  # C1 CSI
        ("\x85", "\\x85"),  # C1 next line
        ("ab\u202ecd", "ab\\u202ecd"),  # right-to-left override
        ("\u2066x\u2069", "\\u2066x\\u2069"),  # isolates
        ("\u200bx\u200f\u061c", "\\u200bx\\u200f\\u061c"),  # zero-width space, RLM, Arabic letter mark
        ("\ufeffx\xad", "\\ufeffx\\xad"),  # BOM, soft hyphen
        ("x\U000e0041", "x\\U000e0041"),  # a tag character (invisible text)
        ("x\u2028y", "x\\u2028y"),
        ("bad\udcff", "bad\\udcff"),  # an undecodable file name byte
        ("::error::x", "\\x3a:error::x"),  # a workflow command, were it to start a line
        ("\u3000 ::error::x", "\u3000 \\x3a:error::x"),  # GitHub trims white space first
        ("a::b", "a::b"),  # not at the start: no command
        ("x##[error]y", "x#\\x23[error]y"),  # GitHub's legacy form, found anywhere in a line
        ("x##vso[task.setvariable]y", "x#\\x23vso[task.setvariable]y"),
        ("bras_épaule 肘 Ελληνικά عربي 🤖", "bras_épaule 肘 Ελληνικά عربي 🤖"),  # normal Unicode unchanged
        ("C:\\robots\\arm.urdf #1 [a]", "C:\\robots\\arm.urdf #1 [a]"),
    ],
)
def test_printable_escapes_each_class(raw: str, escaped: str) -> None:
    assert printable(raw) == escaped
    assert printable(escaped) == escaped  # idempotent: a line escaped twice reads the same


def test_printable_escapes_exactly_the_listed_characters() -> None:
    """Each character alone: escaped if it is in RAW (the newline too), kept otherwise, over the
    BMP, the emoji planes and the tags block (the listed set is also all str.isprintable refuses
    of it, which printable's quick path relies on)."""
    planes = [*range(0x10000), *range(0x1F000, 0x20000), *range(0xE0000, 0xE1000)]
    wrong = [f"U+{c:04X}" for c in planes if (printable(chr(c)) != chr(c)) != bool(RAW.match(chr(c)) or c == 10)]
    assert not wrong, wrong[:20]


def test_printable_limits_the_length_it_shows() -> None:
    assert printable("x" * 10, limit=4) == "xxxx...(6 more characters)"
    assert printable("x" * 10_000, limit=None) == "x" * 10_000


# --- every subcommand's human-readable output -----------------------------------------------------
# id -> exit code and argv; {robot} is the hostile robot, {configs} the batch CSV, {named} the folder
# of robot files with hostile file names, {tmp} their folder
COMMANDS: dict[str, tuple[int, list[str]]] = {
    "tree": (0, ["tree", "{robot}"]),
    "tree-dot": (0, ["tree", "{robot}", "--dot"]),
    "info": (0, ["info", "{robot}"]),
    "pose": (0, ["pose", "{robot}"]),
    "pose-matrix": (0, ["pose", "{robot}", "--all", "--matrix", "--relative-to", UP]),
    "pose-csv": (0, ["pose", "{robot}", "--all", "--csv"]),
    "pose-batch": (0, ["pose", "{robot}", "--configs", "{configs}"]),
    "pose-batch-out": (0, ["pose", "{robot}", "--configs", "{configs}", "--link", TIP, "-o", "{tmp}/out\x1b[1m.csv"]),
    "chain": (0, ["chain", "{robot}", "--to", TIP]),
    "chain-velocity": (0, ["chain", "{robot}", "--to", TIP, "-q", f"{J2}=0.5", "--matrix", "--velocity"]),
    "chain-from": (0, ["chain", "{robot}", "--from", TIP, "--to", ELBOW, "-q", f"{J3}=1"]),
    "jacobian": (0, ["jacobian", "{robot}", "--link", TIP]),
    "jacobian-batch": (0, ["jacobian", "{robot}", "--link", TIP, "--configs", "{configs}"]),
    "check": (0, ["check", "{robot}"]),
    "check-strict": (1, ["check", "{robot}", "--format", "text", "--strict"]),
    "check-folder": (0, ["check", "{named}"]),
    "check-show-files": (0, ["check", "{named}", "--show-files"]),
    "check-named-file": (0, ["check", f"{{named}}/{FILE_NAME}"]),
    "note-naming-the-file": (0, ["info", f"{{named}}/{FILE_NAME}", "arg:=1"]),
    "expand": (0, ["expand", "{robot}", "arg:=1", "-o", "{tmp}/expanded.urdf"]),
    "export": (0, ["export", "{robot}", "-o", "{tmp}/posed\x1b[2J.glb"]),  # the missing mesh: a warning
    "view-html": (0, ["view", "{robot}", "--html", "{tmp}/page.html"]),
    "unknown-joint": (2, ["pose", "{robot}", "-q", "nope=1"]),  # the valid names are listed
    "close-joint": (2, ["pose", "{robot}", "-q", "j1=1"]),
    "unknown-link-of-the-user": (2, ["pose", "{robot}", "--link", "\x1b[2Jzzz"]),  # the user's own text, escaped too
    "chain-unknown": (2, ["chain", "{robot}", "--to", "zzz"]),
    "jacobian-unknown": (2, ["jacobian", "{robot}", "--link", "zzz"]),
    "missing-file": (2, ["tree", "{named}/missing\x1b[2J\n::error::m.urdf"]),
}


def argv_of(files: dict[str, Path], key: str) -> list[str]:
    paths = {"robot": files["robot"], "configs": files["configs"], "named": files["named"], "tmp": files["robot"].parent}
    return [arg.format(**paths) for arg in COMMANDS[key][1]]


@pytest.mark.parametrize("key", COMMANDS)
def test_every_subcommand_escapes_what_the_file_names(
    key: str, files: dict[str, Path], capsys: pytest.CaptureFixture[str]
) -> None:
    code, out, err = run(capsys, *argv_of(files, key))
    assert code == COMMANDS[key][0], err
    assert "Traceback" not in err, err
    if code == 2:
        assert one_line(err), err
    assert_safe(out)
    assert_safe(err)


def test_each_name_is_shown_escaped(files: dict[str, Path], capsys: pytest.CaptureFixture[str]) -> None:
    seen = ""
    for key in ("tree", "info", "check", "pose-matrix", "export"):
        _, out, err = run(capsys, *argv_of(files, key))
        seen += out + err
    for name in (ROBOT, BASE, UP, TIP, J1, J2, MATERIAL, MESH):
        assert shown(name) in seen, name
    assert ELBOW in seen and J3 in seen  # ordinary Unicode names as they are


def test_valid_names_error_lists_every_name_escaped(files: dict[str, Path], capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = run(capsys, "pose", files["robot"], "--link", "zzz")
    assert code == 2 and one_line(err), err
    for name in (BASE, UP, TIP, ELBOW):
        assert shown(name) in err, (name, err)
    assert_safe(err)


def test_pose_csv_stays_one_row_per_link(files: dict[str, Path], capsys: pytest.CaptureFixture[str]) -> None:
    import csv
    import io

    code, out, _ = run(capsys, "pose", files["robot"], "--all", "--csv")
    assert code == 0
    rows = list(csv.reader(io.StringIO(out)))
    assert [row[0] for row in rows[1:]] == [shown(n) for n in (BASE, UP, TIP, ELBOW)]
    assert all(len(row) == len(rows[0]) for row in rows)


def test_batch_csv_copies_text_cells_escaped(files: dict[str, Path], capsys: pytest.CaptureFixture[str]) -> None:
    import csv
    import io

    code, out, _ = run(capsys, "pose", files["robot"], "--configs", files["configs"], "--link", TIP)
    assert code == 0
    rows = list(csv.reader(io.StringIO(out)))
    assert len(rows) == 3 and all(len(row) == len(rows[0]) for row in rows)
    assert rows[0][0] == shown(COLUMN)
    assert rows[1][:2] == [shown(CELL), "0.5"]
    assert rows[2][0] == "'=HYPERLINK(1)"  # a formula stays text, as before


def test_github_annotations_are_one_line_each(files: dict[str, Path], capsys: pytest.CaptureFixture[str]) -> None:
    for target in (files["robot"], files["named"]):
        _, out, _ = run(capsys, "check", target, "--format", "json")
        findings = json.loads(out)
        code, out, err = run(capsys, "check", target, "--format", "github")
        assert code in (0, 1), err
        assert_safe(out, annotations=True)
        assert_safe(err)
        assert len(out.splitlines()) == len(findings) > 0, out


# --- the machine formats keep the names exactly ---------------------------------------------------
def test_json_keeps_the_exact_names(files: dict[str, Path], capsys: pytest.CaptureFixture[str]) -> None:
    robot = files["robot"]
    _, out, _ = run(capsys, "info", robot, "--json")
    info = json.loads(out)
    assert (info["robot"], info["root"], info["joint_names"]) == (ROBOT, BASE, [J1, J2, J3])
    _, out, _ = run(capsys, "pose", robot, "--all", "--json")
    assert list(json.loads(out)["poses"]) == [BASE, UP, TIP, ELBOW]
    _, out, _ = run(capsys, "jacobian", robot, "--link", TIP, "--json")
    assert json.loads(out)["link"] == TIP
    _, out, _ = run(capsys, "pose", robot, "--configs", files["configs"], "--json")
    record = json.loads(out.splitlines()[0])
    assert record[COLUMN] == CELL
    _, out, _ = run(capsys, "check", robot, "--format", "json")
    text = " ".join(f["element"] + " " + f["message"] for f in json.loads(out))
    assert BASE in text and MESH in text and MATERIAL in text, text
    _, out, _ = run(capsys, "check", robot, "--format", "sarif")
    results = json.loads(out)["runs"][0]["results"]
    assert any(MESH in r["message"]["text"] for r in results)
    assert not RAW.search(out)  # json.dumps writes every such character as \\uXXXX


# --- the viewer -----------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "path",
    [
        b"/static/..%2f..%2f%1b[2J%1b]0;t%07x%e2%80%ae%c2%9b",  # decoded: ESC, BEL, RLO, CSI
        b"/static/%2e%2e/a%0a::error%20file=x::y",  # a decoded newline and a workflow command
        b"/static/../\xc2\x9b2J",  # raw bytes (tornado reads the request line as latin-1)
    ],
)
def test_viewer_log_lines_are_escaped(path: bytes, caplog: pytest.LogCaptureFixture) -> None:
    from kinfk.view.server import Server

    server = Server(host="127.0.0.1", port=0)
    try:
        port = urlparse(server.web_url).port
        assert port is not None
        with caplog.at_level(logging.INFO, logger="tornado"):
            with socket.create_connection(("127.0.0.1", port), timeout=10) as client:
                client.sendall(b"GET " + path + b" HTTP/1.1\r\nHost: 127.0.0.1:%d\r\n\r\n" % port)
                reply = client.recv(256)
    finally:
        server.close()
    assert reply.startswith(b"HTTP/1.1 403"), reply
    logged = [record.getMessage() for record in caplog.records if record.name.startswith("tornado")]
    assert logged, "the refused request is logged"
    for message in logged:
        assert_safe(message)
        assert "\n" not in message


def test_kinfk_view_prints_the_robot_name_escaped(files: dict[str, Path]) -> None:
    proc = subprocess.Popen(
        [sys.executable, "-m", "kinfk", "view", str(files["robot"]), "--port", "0"],
        cwd=REPO,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        encoding="utf-8",
    )
    timer = threading.Timer(60, proc.kill)  # a viewer that never prints fails the test, never hangs it
    timer.start()
    try:
        assert proc.stdout is not None
        line = proc.stdout.readline()
    finally:
        timer.cancel()
        proc.kill()
        _, err = proc.communicate(timeout=30)
    assert line.startswith(shown(ROBOT) + ": open http://127.0.0.1:"), (line, err)
    assert_safe(line)
    assert_safe(err)


def test_viewer_error_and_access_lines_are_escaped(caplog: pytest.LogCaptureFixture) -> None:
    """The two other lines tornado writes about a request: an uncaught exception (its traceback
    too) and, for a 5xx, the access log."""
    from unittest import mock

    import tornado.httputil

    from kinfk.view.server import _LoopbackApplication, _Page

    app = _LoopbackApplication([], "127.0.0.1")
    start = tornado.httputil.RequestStartLine("GET", "/static/\x9b2J\u202e", "HTTP/1.1")
    headers = tornado.httputil.HTTPHeaders({"Host": "127.0.0.1:7000"})
    request = tornado.httputil.HTTPServerRequest(start_line=start, headers=headers, connection=mock.Mock())
    handler = _Page(app, request)
    try:
        raise RuntimeError("bad \x1b]0;t\x07\n::error::x")
    except RuntimeError as err:
        with caplog.at_level(logging.INFO, logger="tornado"), caplog.at_level(logging.INFO, logger="tornado.access"):
            handler.log_exception(type(err), err, err.__traceback__)
            handler.set_status(500)
            app.log_request(handler)
    logged = [record.getMessage() for record in caplog.records]
    assert len(logged) == 2 and "RuntimeError" in logged[0] and logged[1].startswith("500 GET /static/\\x9b2J\\u202e")
    for message in logged:
        assert_safe(message)
