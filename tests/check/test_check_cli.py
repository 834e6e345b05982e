"""``kinfk check`` through ``main([...])`` and through a real subprocess: exit codes, the four
output formats, and hostile input that must give findings, never a traceback or a hang."""

from __future__ import annotations

import json
import pathlib
import re
import subprocess
import sys
from collections.abc import Callable

import pytest

from kinfk.catalogue import RULES, SEVERITIES
from kinfk.cli import main

from conftest import REPO, ROBOTS

Run = Callable[..., tuple[int, str, str]]

ROBOT_FILES = sorted(ROBOTS.glob("*.urdf"))
FLOATING = ROBOTS / "floating_base.urdf"  # the one shipped robot with a finding: info joint-floating
SUBPROCESS_TIMEOUT = 60  # seconds; a hang fails the test instead of blocking the suite
BIG_BYTES = 50 * 1024 * 1024
CHAIN_DEPTH = 5000
NESTING_DEPTH = 100_000
CANARY = "kinfk-check-canary-5d1e"  # content of a local file that must never surface in output
JSON_KEYS = {"file", "line", "code", "severity", "element", "message", "hint", "blocking"}
SARIF_LEVELS = {"error", "warning", "note"}
LIMIT = '<limit lower="-1" upper="1" effort="1" velocity="1"/>'

# file:line: severity CODE element: message; hint
LINE_RE = re.compile(
    r"^(?P<file>.+?):(?P<line>\d+): (?P<severity>error|warning|info) (?P<code>[a-z]+(?:-[a-z]+)*) "
    r"(?P<element>[^:]+): (?P<message>.+); (?P<hint>.+)$"
)
GITHUB_RE = re.compile(
    r"^::(?P<level>error|warning|notice) file=(?P<file>[^,:]+)(?:,line=(?P<line>\d+))?,title=(?P<code>[a-z-]+)::.+$"
)

# Hand-written bad files; the expected findings name the line of the element at fault.
UNDEFINED = """\
<robot name="undefined">
  <link name="a"/>
  <joint name="j" type="fixed">
    <parent link="a"/>
    <child link="nowhere"/>
  </joint>
</robot>
"""
UNDEFINED_FINDINGS = [(3, "error", "link-undefined", "joint 'j'")]
LIMITS = """\
<robot name="limits">
  <link name="a"/>
  <link name="b"/>
  <joint name="j" type="revolute">
    <parent link="a"/>
    <child link="b"/>
    <axis xyz="0 0 0"/>
    <limit lower="1" upper="-1" effort="1" velocity="1"/>
  </joint>
</robot>
"""
LIMITS_FINDINGS = [(7, "error", "axis-zero", "joint 'j'"), (8, "warning", "limit-inverted", "joint 'j'")]
WARN_ONLY = """\
<robot name="warn">
  <link name="a"/>
  <link name="b"/>
  <joint name="j" type="revolute">
    <parent link="a"/>
    <child link="b"/>
    <axis xyz="0 0 2"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
"""
WARN_FINDINGS = [(7, "warning", "axis-not-unit", "joint 'j'")]


def write(folder: pathlib.Path, name: str, text: str | bytes) -> str:
    path = folder / name
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text)
    return str(path)


def subprocess_check(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "kinfk", "check", *args], capture_output=True, text=True, cwd=REPO, timeout=SUBPROCESS_TIMEOUT
    )


@pytest.fixture(params=["main", "subprocess"])
def check(request: pytest.FixtureRequest, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> Run:
    """``kinfk check ARGS`` -> (exit code, stdout, stderr), in process or as a real command; both in REPO."""
    monkeypatch.chdir(REPO)  # relative robot paths mean the same in both

    def in_process(*args: str) -> tuple[int, str, str]:
        code = main(["check", *args])
        captured = capsys.readouterr()
        return code, captured.out, captured.err

    def as_command(*args: str) -> tuple[int, str, str]:
        result = subprocess_check(*args)
        return result.returncode, result.stdout, result.stderr

    return in_process if request.param == "main" else as_command


def findings_of(out: str) -> list[tuple[str, int, str, str, str]]:
    """Parse text output: every line but the last is a finding; the last is the summary."""
    *lines, last = out.splitlines()
    assert last.startswith("kinfk check: ")
    parsed = []
    for line in lines:
        match = LINE_RE.match(line)
        assert match, line
        parsed.append((match["file"], int(match["line"]), match["severity"], match["code"], match["element"]))
    return parsed


def expected(path: str, rows: list[tuple[int, str, str, str]]) -> list[tuple[str, int, str, str, str]]:
    return [(path, *row) for row in rows]


# --- exit codes and text output -----------------------------------------------------------------
def test_shipped_robots_pass(check: Run) -> None:
    code, out, err = check(*(str(p.relative_to(REPO)) for p in ROBOT_FILES))
    assert code == 0, out + err
    assert out.splitlines()[-1].startswith(f"kinfk check: {len(ROBOT_FILES)} files, 0 errors, 1 warning, ")
    findings = findings_of(out)
    assert ("robots/floating_base.urdf", 82, "info", "joint-floating", "joint 'base_joint'") in findings
    assert ("robots/gripper.urdf", 155, "warning", "mimic-portability", "joint 'thumb_joint'") in findings  # a mimic of a mimic
    assert {severity for _, _, severity, _, _ in findings} == {"info", "warning"}
    assert err == ""


def test_every_finding_of_every_file_is_reported(check: Run, tmp_path: pathlib.Path) -> None:
    undefined = write(tmp_path, "undefined.urdf", UNDEFINED)
    limits = write(tmp_path, "limits.urdf", LIMITS)
    warn = write(tmp_path, "warn.urdf", WARN_ONLY)
    code, out, err = check(undefined, str(ROBOTS / "ur5.urdf"), limits, warn)
    assert code == 1
    assert findings_of(out) == (
        expected(undefined, UNDEFINED_FINDINGS) + expected(limits, LIMITS_FINDINGS) + expected(warn, WARN_FINDINGS)
    )
    assert out.splitlines()[-1] == "kinfk check: 4 files, 2 errors, 2 warnings, 0 infos"
    assert err == ""


def test_warnings_fail_only_with_strict(check: Run, tmp_path: pathlib.Path) -> None:
    warn = write(tmp_path, "warn.urdf", WARN_ONLY)
    code, out, _ = check(warn)
    assert code == 0
    assert findings_of(out) == expected(warn, WARN_FINDINGS)
    code, out, _ = check("--strict", warn)
    assert code == 1
    assert findings_of(out) == expected(warn, WARN_FINDINGS)
    assert check("--strict", str(ROBOTS / "ur5.urdf"))[0] == 0


def test_missing_file_exits_2_and_says_so(check: Run, tmp_path: pathlib.Path) -> None:
    missing = str(tmp_path / "no_such_robot.urdf")
    undefined = write(tmp_path, "undefined.urdf", UNDEFINED)
    code, out, err = check(undefined, missing, str(ROBOTS / "ur5.urdf"))
    assert code == 2
    assert out.splitlines() == [
        f"{undefined}:3: error link-undefined joint 'j': child link 'nowhere' is not defined; expected the name of a <link>",
        f"{missing}: error file-unreadable no such file",
        "kinfk check: 3 files, 2 errors, 0 warnings, 0 infos",
    ]
    assert err == ""


@pytest.mark.parametrize(
    ("args", "needle"),
    [(["--package", "my_robot", str(ROBOTS / "ur5.urdf")], "expected NAME=PATH"), ([], "no FILE given")],
    ids=["package-without-equals", "no-file"],
)
def test_usage_errors_exit_2_with_one_line(check: Run, args: list[str], needle: str) -> None:
    code, out, err = check(*args)
    assert code == 2
    assert out == ""
    assert err.count("\n") == 1 and needle in err and "Traceback" not in err


def test_rules_lists_the_catalogue(check: Run) -> None:
    code, out, _ = check("--rules")
    assert code == 0
    listed = {line.split()[0]: line.split()[1] for line in out.splitlines()}
    assert listed == {code: rule.severity for code, rule in RULES.items()}
    blocking = {line.split()[0] for line in out.splitlines() if line.split()[2] == "blocks"}
    assert blocking == {code for code, rule in RULES.items() if rule.blocks != "no"}


# --- machine formats ----------------------------------------------------------------------------
@pytest.mark.parametrize("flag", [["--json"], ["--format", "json"]], ids=["--json", "--format-json"])
def test_json(check: Run, tmp_path: pathlib.Path, flag: list[str]) -> None:
    undefined = write(tmp_path, "undefined.urdf", UNDEFINED)
    warn = write(tmp_path, "warn.urdf", WARN_ONLY)
    missing = str(tmp_path / "missing.urdf")
    code, out, err = check(*flag, undefined, warn, str(FLOATING), missing)
    assert code == 2
    records = json.loads(out)  # the whole of stdout: the summary is elsewhere
    assert isinstance(records, list)
    assert all(set(r) == JSON_KEYS for r in records)
    assert all(isinstance(r["line"], int) and r["severity"] in SEVERITIES and r["code"] in RULES for r in records)
    assert [(r["file"], r["line"], r["severity"], r["code"], r["element"]) for r in records] == [
        *expected(undefined, UNDEFINED_FINDINGS),
        *expected(warn, WARN_FINDINGS),
        (str(FLOATING), 82, "info", "joint-floating", "joint 'base_joint'"),
        (missing, 0, "error", "file-unreadable", ""),
    ]
    assert records[0]["message"] == "child link 'nowhere' is not defined"
    assert records[0]["hint"] == "expected the name of a <link>"
    assert [r["blocking"] for r in records] == [True, False, False, True]  # an undefined link blocks loading
    assert err.splitlines() == ["kinfk check: 4 files, 2 errors, 1 warning, 1 info"]


def test_json_without_findings_is_an_empty_list(check: Run) -> None:
    code, out, err = check("--json", str(ROBOTS / "ur5.urdf"))
    assert (code, json.loads(out)) == (0, [])
    assert err.splitlines() == ["kinfk check: 1 file, 0 errors, 0 warnings, 0 infos"]


def unescape_property(text: str) -> str:
    return text.replace("%3A", ":").replace("%2C", ",").replace("%0D", "\r").replace("%0A", "\n").replace("%25", "%")


def test_github_annotations(check: Run, tmp_path: pathlib.Path) -> None:
    odd = write(tmp_path, "arm,v2:final%.urdf", UNDEFINED)  # ',' ':' '%' must be escaped in a property
    warn = write(tmp_path, "warn.urdf", WARN_ONLY)
    missing = str(tmp_path / "missing.urdf")
    code, out, err = check("--format", "github", odd, warn, str(FLOATING), missing)
    assert code == 2
    lines = out.splitlines()
    matches = [GITHUB_RE.match(line) for line in lines]
    assert all(matches), lines
    got = [(unescape_property(m["file"]), m["line"], m["level"], m["code"]) for m in matches if m]
    assert got == [
        (odd, "3", "error", "link-undefined"),
        (warn, "7", "warning", "axis-not-unit"),
        (str(FLOATING), "82", "notice", "joint-floating"),
        (missing, None, "error", "file-unreadable"),
    ]
    assert "arm%2Cv2%3Afinal%25.urdf" in lines[0]
    assert lines[0].endswith("::joint 'j': child link 'nowhere' is not defined; expected the name of a <link>")
    assert err.splitlines() == ["kinfk check: 4 files, 2 errors, 1 warning, 1 info"]


def assert_sarif_structure(log: dict, records: list[dict]) -> None:
    """The parts of SARIF 2.1.0 code-scanning relies on, checked against the JSON findings of the same files."""
    assert log["version"] == "2.1.0"
    assert log["$schema"].endswith("sarif-2.1.0.json")
    (run,) = log["runs"]
    driver = run["tool"]["driver"]
    assert driver["name"] == "kinfk"
    assert isinstance(driver["version"], str) and driver["version"]
    ids = [rule["id"] for rule in driver["rules"]]
    assert len(ids) == len(set(ids))
    assert set(ids) <= set(RULES)
    for rule in driver["rules"]:
        assert rule["shortDescription"]["text"]
        assert rule["defaultConfiguration"]["level"] in SARIF_LEVELS
    results = run["results"]
    assert len(results) == len(records)
    for result, record in zip(results, records, strict=True):
        assert result["ruleId"] == record["code"] and result["ruleId"] in ids
        assert driver["rules"][result["ruleIndex"]]["id"] == result["ruleId"]
        assert result["level"] in SARIF_LEVELS
        assert result["level"] == {"info": "note"}.get(record["severity"], record["severity"])
        assert result["message"]["text"]
        physical = result["locations"][0]["physicalLocation"]
        assert physical["artifactLocation"]["uri"]
        if record["line"]:
            assert physical["region"]["startLine"] == record["line"] >= 1
        else:
            assert "region" not in physical


def test_sarif(check: Run, tmp_path: pathlib.Path) -> None:
    files = [
        write(tmp_path, "undefined.urdf", UNDEFINED),
        write(tmp_path, "limits.urdf", LIMITS),
        write(tmp_path, "warn.urdf", WARN_ONLY),
        str(FLOATING),
        str(tmp_path / "missing.urdf"),
    ]
    code, out, err = check("--format", "sarif", *files)
    assert code == 2
    records = json.loads(check("--json", *files)[1])
    assert len(records) == 6
    assert_sarif_structure(json.loads(out), records)
    assert err.splitlines() == ["kinfk check: 5 files, 3 errors, 2 warnings, 1 info"]


def test_sarif_relative_path_stays_relative(check: Run) -> None:
    code, out, _ = check("--format", "sarif", "robots/floating_base.urdf")
    assert code == 0
    (result,) = json.loads(out)["runs"][0]["results"]
    assert result["locations"][0]["physicalLocation"]["artifactLocation"]["uri"] == "robots/floating_base.urdf"


def test_sarif_uri_is_percent_encoded(capsys: pytest.CaptureFixture[str], tmp_path: pathlib.Path) -> None:
    path = write(tmp_path, "my robot.urdf", UNDEFINED)
    assert main(["check", "--format", "sarif", path]) == 1
    uri = json.loads(capsys.readouterr().out)["runs"][0]["results"][0]["locations"][0]["physicalLocation"]["artifactLocation"][
        "uri"
    ]
    assert uri == pathlib.Path(path).as_uri()


def test_check_does_not_import_trimesh_or_meshcat(tmp_path: pathlib.Path) -> None:
    stl = tmp_path / "part.stl"
    stl.write_text("solid p\nendsolid p\n")
    robot = write(
        tmp_path,
        "meshy.urdf",
        f'<robot name="m"><link name="a"><visual><geometry><mesh filename="{stl.as_uri()}"/></geometry></visual>'
        '<collision><geometry><mesh filename="missing.stl"/></geometry></collision></link></robot>\n',
    )
    code = (
        "import json, sys\n"
        "from kinfk.cli import main\n"
        f"exit_code = main(['check', {robot!r}, *{[str(p) for p in ROBOT_FILES]!r}])\n"
        "print(json.dumps([exit_code, [m for m in ('trimesh', 'meshcat') if m in sys.modules]]))\n"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO, timeout=SUBPROCESS_TIMEOUT)
    assert result.returncode == 0, result.stderr
    assert "mesh-missing" in result.stdout  # the mesh checks did run
    assert json.loads(result.stdout.splitlines()[-1]) == [0, []]


# --- never crash, never hang --------------------------------------------------------------------
def billion_laughs() -> str:
    entities = ['<!ENTITY lol0 "lol">'] + [f'<!ENTITY lol{i} "{f"&lol{i - 1};" * 10}">' for i in range(1, 10)]
    return (
        '<?xml version="1.0"?>\n<!DOCTYPE robot [\n'
        + "\n".join(entities)
        + '\n]>\n<robot name="&lol9;"><link name="a">&lol9;</link></robot>\n'
    )


def xxe(canary: pathlib.Path) -> str:
    return (
        f'<?xml version="1.0"?>\n<!DOCTYPE robot [<!ENTITY leak SYSTEM "{canary.as_uri()}">]>\n'
        '<robot name="r"><link name="a">&leak;</link></robot>\n'
    )


def links(*names: str) -> str:
    return "".join(f'<link name="{n}"/>\n' for n in names)


def joint(name: str, parent: str, child: str, *inner: str, jtype: str = "fixed") -> str:
    return f'<joint name="{name}" type="{jtype}"><parent link="{parent}"/><child link="{child}"/>{"".join(inner)}</joint>\n'


LINK_CYCLE = (
    f'<robot name="r">\n{links("a", "b", "c")}{joint("ab", "a", "b")}{joint("bc", "b", "c")}{joint("ca", "c", "a")}</robot>\n'
)
MIMIC_CYCLE = (
    f'<robot name="r">\n{links("a", "b", "c")}'
    + joint("j1", "a", "b", LIMIT, '<mimic joint="j2"/>', jtype="revolute")
    + joint("j2", "b", "c", LIMIT, '<mimic joint="j1"/>', jtype="revolute")
    + "</robot>\n"
)
HOSTILE = {
    "billion-laughs": (lambda folder: billion_laughs(), {"xml-doctype"}),
    "xxe": (lambda folder: xxe(folder / "canary.txt"), {"xml-doctype"}),
    "binary-garbage": (lambda folder: bytes(range(256)) * 64, {"xml-invalid"}),
    "empty": (lambda folder: b"", {"xml-invalid"}),
    "mimic-cycle": (lambda folder: MIMIC_CYCLE, {"mimic-cycle"}),
    "link-cycle": (lambda folder: LINK_CYCLE, {"tree-cycle"}),
}


def assert_refused(out: str, codes: set[str]) -> None:
    """Text output of a refused file: finding lines (``file[:line]: error CODE ...``) and the summary."""
    *lines, summary = out.splitlines()
    assert lines and summary.startswith("kinfk check: 1 file, ") and " 0 errors" not in summary
    found = {line.split(": ", 1)[1].split()[1] for line in lines}
    assert found & codes, lines
    assert all(line.split(": ", 1)[1].startswith(("error ", "warning ", "info ")) for line in lines), lines


@pytest.mark.parametrize("case", list(HOSTILE))
def test_hostile_file_gives_findings(capsys: pytest.CaptureFixture[str], tmp_path: pathlib.Path, case: str) -> None:
    (tmp_path / "canary.txt").write_text(CANARY)
    build, codes = HOSTILE[case]
    path = write(tmp_path, f"{case}.urdf", build(tmp_path))
    assert main(["check", path]) == 1
    captured = capsys.readouterr()
    assert_refused(captured.out, codes)
    assert captured.err == ""
    assert CANARY not in captured.out


def deep_nesting() -> str:
    return '<robot name="r"><link name="a"/>' + "<x>" * NESTING_DEPTH + "</x>" * NESTING_DEPTH + "</robot>\n"


def chain(depth: int) -> str:
    body = links(*(f"l{i}" for i in range(depth + 1)))
    body += "".join(joint(f"j{i}", f"l{i}", f"l{i + 1}", '<axis xyz="0 0 1"/>', LIMIT, jtype="revolute") for i in range(depth))
    return f'<robot name="chain">\n{body}</robot>\n'


def commented_robot(comment_bytes: int, comments: int) -> str:
    """planar-ish two-link robot padded to about ``comment_bytes * comments`` bytes of comments."""
    padding = f"<!-- {'x' * comment_bytes} -->\n" * comments
    return f'<robot name="big">\n{padding}{links("a", "b")}{joint("j", "a", "b")}</robot>\n'


def test_deep_nesting_is_refused(tmp_path: pathlib.Path) -> None:
    result = subprocess_check(write(tmp_path, "deep.urdf", deep_nesting()))
    assert (result.returncode, result.stderr) == (1, "")
    assert_refused(result.stdout, {"xml-invalid"})


def test_deep_chain_is_checked(tmp_path: pathlib.Path) -> None:
    result = subprocess_check(write(tmp_path, "chain.urdf", chain(CHAIN_DEPTH)))
    assert (result.returncode, result.stdout, result.stderr) == (0, "kinfk check: 1 file, 0 errors, 0 warnings, 0 infos\n", "")


def test_50_mb_robot_is_checked(tmp_path: pathlib.Path) -> None:
    path = write(tmp_path, "big.urdf", commented_robot(1024 * 1024, BIG_BYTES // (1024 * 1024)))
    assert pathlib.Path(path).stat().st_size > BIG_BYTES
    result = subprocess_check(path)
    assert (result.returncode, result.stdout, result.stderr) == (0, "kinfk check: 1 file, 0 errors, 0 warnings, 0 infos\n", "")


def test_50_mb_comment_is_refused_in_one_line(tmp_path: pathlib.Path) -> None:
    # One comment over libxml2's 10 MB per-node limit (kinfk keeps huge_tree off on purpose):
    # the file is refused with one finding, not a crash.
    path = write(tmp_path, "big.urdf", commented_robot(BIG_BYTES, 1))
    result = subprocess_check(path)
    assert (result.returncode, result.stderr) == (1, "")
    assert len(result.stdout.splitlines()) == 2
    assert_refused(result.stdout, {"xml-invalid"})
