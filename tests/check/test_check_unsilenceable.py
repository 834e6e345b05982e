"""A pull request's own files cannot silence what makes a robot file unreadable (issue 22, class 7),
and its per-file-ignores globs cannot hang ``kinfk check`` (class 4).

Written as the pull request would: a ``kinfk.toml`` beside the robots with ``select = []``, an
``ignore`` or a ``per-file-ignores`` naming the blocking rule, a bare ``<!-- kinfk: ignore -->``
before the broken element, and a glob built to make a backtracking matcher run for hours. Before
the fix, ``check --strict`` exited 0 on malformed XML beside ``select = []`` and on a zero axis
behind a bare comment (a file ``kinfk pose`` refuses).
"""

from __future__ import annotations

import os
import pathlib
import re
import subprocess
import sys
import textwrap

import pytest

import kinfk
from kinfk.cli import main
from kinfk.urdf.safexml import MAX_FILE_BYTES

from conftest import REPO, ZERO_AXIS_URDF, one_line

MALFORMED = "<robot name='r'><link name='a'></robot>\n"  # xml-invalid: blocks, and the file is not checked
DOCTYPE = '<?xml version="1.0"?>\n<!DOCTYPE robot [<!ENTITY a "b">]>\n<robot name="r"><link name="a"/></robot>\n'
# A zero axis (axis-zero: blocks loading, line 4) behind a bare comment, and a massless body that
# collides (mass-not-positive: a warning that does not block, line 8) behind a named one.
COMMENTED = """\
<robot name="r">
  <link name="a"/>
  <!-- kinfk: ignore -->
  <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 0"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>
  <link name="b">
    <inertial>
      <!-- kinfk: ignore[mass-not-positive] -->
      <mass value="0"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>
    </inertial>
    <collision><geometry><sphere radius="0.1"/></geometry></collision>
  </link>
</robot>
"""
PR_CONFIGS = {  # what a pull request can write beside its robots
    "select-nothing": "select = []\n",
    "select-other": 'select = ["joint-floating"]\n',
    "select-nothing-in-check-table": "[check]\nselect = []\n",
}
GLOB_TIMEOUT_S = 20  # only so that a regression cannot hang the suite; the match takes milliseconds


@pytest.fixture
def run(capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch, tmp_path: pathlib.Path):
    """``kinfk check ARGS`` in ``tmp_path`` -> (exit code, codes reported, stdout, stderr)."""
    monkeypatch.chdir(tmp_path)

    def check(*args: str) -> tuple[int, list[str], str, str]:
        code = main(["check", *args])
        captured = capsys.readouterr()
        lines = captured.out.splitlines()[:-1]  # the last is the summary
        return code, [line.split(": ", 1)[1].split()[1] for line in lines], captured.out, captured.err

    return check


def write(path: pathlib.Path, text: str) -> str:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return str(path)


# --- a pull request's kinfk.toml ----------------------------------------------------------------
@pytest.mark.parametrize("config", PR_CONFIGS.values(), ids=PR_CONFIGS.keys())
def test_a_config_that_selects_nothing_still_fails_malformed_xml(run, tmp_path: pathlib.Path, config: str) -> None:
    robot = write(tmp_path / "urdf" / "robot.urdf", MALFORMED)
    write(tmp_path / "urdf" / "kinfk.toml", config)
    for strict in ([], ["--strict"]):
        code, found, out, _ = run(*strict, robot)
        assert (code, found) == (1, ["xml-invalid"]), out
        assert "robot.urdf:1: error xml-invalid" in out


def test_a_config_that_selects_nothing_still_fails_a_blocking_error_but_drops_a_warning(run, tmp_path: pathlib.Path) -> None:
    robot = write(tmp_path / "robot.urdf", ZERO_AXIS_URDF.replace('xyz="0 0 0"', 'xyz="0 0 0" rpy="0 0 0" note="x"'))
    assert run(robot)[:2] == (1, ["joint-attribute-unknown", "axis-zero"])
    write(tmp_path / "kinfk.toml", "select = []\n")
    assert run("--strict", robot)[:2] == (1, ["axis-zero"])  # the non-blocking error goes, the blocking one stays


def test_a_doctype_and_a_file_too_large_are_reported_whatever_is_selected(run, tmp_path: pathlib.Path) -> None:
    doctype = write(tmp_path / "doctype.urdf", DOCTYPE)
    big = tmp_path / "big.urdf"
    with open(big, "wb") as handle:  # sparse: no disk is spent, and kinfk refuses it before reading
        handle.truncate(MAX_FILE_BYTES + 1)
    write(tmp_path / "kinfk.toml", "select = []\n")
    code, found, out, _ = run("--strict", doctype, str(big))
    assert (code, found) == (1, ["xml-doctype", "file-too-large"]), out
    assert run("--select", "joint-floating", doctype, str(big))[:2] == (1, ["xml-doctype", "file-too-large"])


def test_an_unexpandable_xacro_is_reported_whatever_is_selected(run, tmp_path: pathlib.Path) -> None:
    xacro = write(
        tmp_path / "robot.urdf.xacro",
        '<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro"><link name="${nope}"/></robot>',
    )
    write(tmp_path / "kinfk.toml", "select = []\n")
    assert run("--strict", xacro)[:2] == (1, ["xacro-error"])


@pytest.mark.parametrize(
    ("config", "key"),
    [
        ('ignore = ["xml-invalid"]\n', "ignore"),
        ('# a comment naming "xml-invalid" is not the line\nignore = [\n  "joint-floating",\n  "xml-invalid",\n]\n', "ignore"),
        ('[per-file-ignores]\n"**" = ["tree-cycle"]\n', 'per-file-ignores "**"'),
        ('[check]\nignore = ["xml-doctype"]\n', "[check] ignore"),
    ],
    ids=["ignore", "ignore-multiline", "per-file-ignores-blocking", "check-table"],
)
def test_a_config_ignoring_an_unsilenceable_rule_is_an_error_naming_file_and_line(
    run, tmp_path: pathlib.Path, config: str, key: str
) -> None:
    robot = write(tmp_path / "robot.urdf", MALFORMED)
    write(tmp_path / "kinfk.toml", config)
    code, found, _, err = run("--strict", robot)
    assert (code, found) == (2, [])
    line = next(
        i
        for i, text in enumerate(config.splitlines(), 1)
        if re.search(r'"(xml-invalid|tree-cycle|xml-doctype)"', text) and "#" not in text
    )
    assert one_line(err) and err.startswith(f"kinfk: kinfk.toml:{line}: {key}: "), err
    assert "it is always reported" in err


def test_a_kinematic_rule_can_be_ignored_only_where_it_does_not_block(run, tmp_path: pathlib.Path) -> None:
    """number-invalid blocks in a joint's origin and not in a visual's: ignoring it drops the second only."""
    text = ZERO_AXIS_URDF.replace('xyz="0 0 0"', 'xyz="0 0 1"').replace(
        '<link name="b"/>',
        '<link name="b"><visual><origin xyz="1 x 1"/><geometry><sphere radius="1"/></geometry></visual></link>',
    )
    text = text.replace("<parent link=", '<origin xyz="1 y 1"/><parent link=')
    robot = write(tmp_path / "robot.urdf", text)
    found = kinfk.check_file(robot)
    assert sorted((f.code, f.blocking) for f in found) == [("number-invalid", False), ("number-invalid", True)]
    code, codes, out, _ = run("--ignore", "number-invalid", robot)
    assert (code, codes) == (1, ["number-invalid"]) and "joint 'j'" in out
    write(tmp_path / "kinfk.toml", 'ignore = ["number-invalid"]\n')
    assert run(robot)[:2] == (1, ["number-invalid"])


# --- the command line ---------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("option", "code"),
    [("--ignore", "xml-invalid"), ("--ignore", "xml-doctype"), ("--ignore", "file-too-large"), ("--ignore", "xacro-error"),
     ("--ignore", "axis-zero"), ("--ignore", "joint-floating,tree-cycle")],
)  # fmt: skip
def test_ignoring_an_unsilenceable_rule_on_the_command_line_is_a_usage_error(
    run, tmp_path: pathlib.Path, option: str, code: str
) -> None:
    robot = write(tmp_path / "robot.urdf", MALFORMED)
    status, found, _, err = run(option, code, robot)
    assert (status, found) == (2, [])
    shown = code.split(",")[-1]
    assert one_line(err) and f"{option} {shown}: " in err and "it is always reported" in err, err


def test_select_keeps_the_findings_of_a_file_that_was_not_checked(run, tmp_path: pathlib.Path) -> None:
    robot = write(tmp_path / "robot.urdf", MALFORMED)
    assert run("--select", "joint-floating", "--strict", robot)[:2] == (1, ["xml-invalid"])


def test_a_real_process_fails_malformed_xml_beside_select_nothing(tmp_path: pathlib.Path) -> None:
    """As CI runs it: the pull request's folder holds its robot and its kinfk.toml."""
    write(tmp_path / "urdf" / "robot.urdf", MALFORMED)
    write(tmp_path / "urdf" / "kinfk.toml", "select = []\n")
    write(tmp_path / "urdf" / "arm.urdf", COMMENTED)
    result = subprocess.run(
        [sys.executable, "-m", "kinfk", "check", "--format", "github", "--strict", "urdf/"],
        capture_output=True, text=True, cwd=tmp_path, timeout=120, env=_env(),
    )  # fmt: skip
    assert result.returncode == 1, result
    assert "::error file=urdf/robot.urdf,line=1" in result.stdout and "xml-invalid" in result.stdout
    assert "::error file=urdf/arm.urdf,line=4" in result.stdout and "axis-zero" in result.stdout


# --- inline comments ----------------------------------------------------------------------------
@pytest.mark.parametrize("strict", [[], ["--strict"]], ids=["default", "strict"])
def test_a_bare_comment_does_not_silence_a_blocking_error(run, tmp_path: pathlib.Path, strict: list[str]) -> None:
    robot = write(tmp_path / "robot.urdf", COMMENTED)
    code, found, out, _ = run(*strict, robot)
    assert (code, found) == (1, ["suppression-unused", "axis-zero"]), out  # mass-not-positive: silenced
    assert "robot.urdf:4: error axis-zero" in out
    assert "no comment silences the finding at line 4 (axis-zero: it blocks loading" in out
    with pytest.raises(kinfk.InvalidRobotError):
        kinfk.load(robot)  # what check blocks, load refuses


def test_a_named_comment_for_a_blocking_rule_is_invalid(tmp_path: pathlib.Path) -> None:
    robot = write(tmp_path / "robot.urdf", COMMENTED.replace("<!-- kinfk: ignore -->", "<!-- kinfk: ignore[axis-zero] -->"))
    found = kinfk.check_file(robot)
    assert [(f.location.line, f.code) for f in found] == [(3, "suppression-invalid"), (4, "axis-zero")]
    assert "no comment silences 'axis-zero': it blocks loading" in found[0].message


def test_a_comment_cannot_silence_a_blocking_finding_of_a_kinematic_rule(tmp_path: pathlib.Path) -> None:
    """number-invalid in a joint's origin blocks; in a visual's it does not, and a comment silences it."""
    comment = "<!-- kinfk: ignore[number-invalid] -->"
    text = (
        ZERO_AXIS_URDF.replace('xyz="0 0 0"', 'xyz="0 0 1"')
        .replace('<joint name="j" type="revolute">\n', f'{comment}\n<joint name="j" type="revolute"><origin xyz="1 y 1"/>')
        .replace(
            '<link name="b"/>',
            f'<link name="b">\n{comment}\n<visual><origin xyz="1 x 1"/><geometry><sphere radius="1"/></geometry></visual></link>',
        )
    )
    robot = write(tmp_path / "robot.urdf", text)
    found = kinfk.check_file(robot)
    assert [(f.location.line, f.code, f.blocking) for f in found] == [
        (6, "suppression-unused", False),
        (7, "number-invalid", True),
    ]
    assert "no comment silences the finding at line 7 (number-invalid: it blocks loading" in found[0].message


def test_no_inline_reads_no_comment(run, tmp_path: pathlib.Path) -> None:
    """--no-inline: the pull request's comments silence nothing (and are not findings themselves)."""
    robot = write(tmp_path / "robot.urdf", COMMENTED.replace('xyz="0 0 0"', 'xyz="0 0 1"'))  # no blocking error left
    assert run("--strict", robot)[:2] == (0, ["suppression-unused"])  # an info: the bare comment silences nothing
    assert run("--strict", "--no-inline", robot)[:2] == (1, ["mass-not-positive"])  # no comment read, so none unused
    text = COMMENTED.replace('xyz="0 0 0"', 'xyz="0 0 1"').replace("  <!-- kinfk: ignore -->\n", "")
    write(tmp_path / "robot.urdf", text)
    assert run("--strict", robot)[:2] == (0, [])  # the warning is silenced by its comment
    assert run("--strict", "--no-inline", robot)[:2] == (1, ["mass-not-positive"])
    assert [f.code for f in kinfk.check_file(robot, inline=False)] == ["mass-not-positive"]
    stdin = subprocess.run(
        [sys.executable, "-m", "kinfk", "check", "--no-config", "--no-inline", "-"],
        input=text, capture_output=True, text=True, cwd=tmp_path, timeout=120, env=_env(),
    )  # fmt: skip
    assert stdin.returncode == 0 and "warning mass-not-positive" in stdin.stdout


def test_config_inline_false_turns_comments_off_and_nothing_turns_them_on(run, tmp_path: pathlib.Path) -> None:
    text = COMMENTED.replace('xyz="0 0 0"', 'xyz="0 0 1"').replace("  <!-- kinfk: ignore -->\n", "")
    robot = write(tmp_path / "urdf" / "robot.urdf", text)
    base = write(tmp_path / "base" / "kinfk.toml", "inline = false\n")  # the base branch's config
    write(tmp_path / "urdf" / "kinfk.toml", "inline = true\n")  # the pull request's
    assert run("--strict", robot)[:2] == (0, [])
    assert run("--strict", "--config", base, robot)[:2] == (1, ["mass-not-positive"])
    assert run("--strict", "--no-inline", robot)[:2] == (1, ["mass-not-positive"])  # inline = true does not undo it
    write(tmp_path / "urdf" / "kinfk.toml", 'inline = "no"\n')
    code, _, _, err = run(robot)
    assert code == 2 and one_line(err) and "kinfk.toml: inline: expected true or false" in err


def test_a_stack_of_comments_is_read_once(tmp_path: pathlib.Path) -> None:
    """Each comment used to walk past every comment after it to find its element: N^2 for a stack."""
    stack = "<!-- kinfk: ignore[mass-not-positive] -->\n" * 30_000  # 1.3 MB
    text = COMMENTED.replace("  <!-- kinfk: ignore -->\n", "").replace("      <!-- kinfk: ignore[mass-not-positive] -->\n", stack)
    path = write(tmp_path / "robot.urdf", text)
    result = _python(f"import kinfk; print(len(kinfk.check_file({path!r})))", timeout=GLOB_TIMEOUT_S * 3)
    assert result.stdout.split() == ["1"]  # axis-zero; every comment silenced its mass-not-positive


# --- per-file-ignores globs ---------------------------------------------------------------------
GREEDY_GLOB = "*a" * 100 + "*b"  # 201 characters: every '*' a choice for a backtracking matcher
LONG_NAME = "a" * 10_000  # no 'b': a backtracking matcher tries every way to place the stars


def test_a_backtracking_glob_on_a_long_name_finishes_in_a_real_process(tmp_path: pathlib.Path) -> None:
    write(
        tmp_path / "kinfk.toml",
        f'[per-file-ignores]\n"{GREEDY_GLOB}" = ["mass-not-positive"]\n"{LONG_NAME[:200]}*" = ["joint-floating"]\n',
    )
    result = subprocess.run(
        [sys.executable, "-m", "kinfk", "check", "--stdin-filename", LONG_NAME, "-"],
        input=ZERO_AXIS_URDF.replace('xyz="0 0 0"', 'xyz="0 0 1"').replace('type="revolute"', 'type="floating"'),
        capture_output=True, text=True, cwd=tmp_path, timeout=GLOB_TIMEOUT_S, env=_env(),
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert "joint-floating" not in result.stdout  # the second glob matched the long name
    assert result.stdout.endswith("1 file, 0 errors, 0 warnings, 0 infos\n"), result.stdout


def test_the_old_regex_translation_does_not_finish(tmp_path: pathlib.Path) -> None:
    """What the glob was before: fnmatch-style regex, '*' as '[^/]*'. Three stars on the long name
    already take hours (cubic; the measured time is in docs/performance.md); killed after a few seconds."""
    script = f"import re; re.compile({'[^/]*a' * 3 + '[^/]*b(?:/.*)?'!r}).fullmatch('a' * 10_000); print('done')"
    with pytest.raises(subprocess.TimeoutExpired):
        subprocess.run([sys.executable, "-c", script], capture_output=True, timeout=5)


def test_globs_are_bounded(run, tmp_path: pathlib.Path) -> None:
    robot = write(tmp_path / "robot.urdf", ZERO_AXIS_URDF.replace('xyz="0 0 0"', 'xyz="0 0 1"'))
    write(tmp_path / "kinfk.toml", f'[per-file-ignores]\n"{"*a" * 200}" = ["joint-floating"]\n')
    code, _, _, err = run(robot)
    assert code == 2 and one_line(err) and "a glob of 400 characters; at most 256" in err
    write(tmp_path / "kinfk.toml", "[per-file-ignores]\n" + "".join(f'"g{i}" = ["joint-floating"]\n' for i in range(300)))
    code, _, _, err = run(robot)
    assert code == 2 and one_line(err) and "300 globs; at most 256" in err
    write(tmp_path / "kinfk.toml", '[per-file-ignores]\n"r[z-a].urdf" = ["joint-floating"]\n')
    code, _, _, err = run(robot)
    assert code == 2 and one_line(err) and "the range z-a runs backwards" in err  # it was an re.error traceback
    with open(tmp_path / "kinfk.toml", "wb") as handle:
        handle.write(b"#" * (2 << 20))
    code, _, _, err = run(robot)
    assert code == 2 and one_line(err) and "kinfk.toml: over 1 MiB" in err


# --- helpers ------------------------------------------------------------------------------------
def _env() -> dict[str, str]:
    """The environment of a child process that imports this checkout's kinfk."""
    return {**os.environ, "PYTHONPATH": str(pathlib.Path(kinfk.__file__).resolve().parents[1])}


def _python(script: str, timeout: float) -> subprocess.CompletedProcess[str]:
    result = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(script)], capture_output=True, text=True, cwd=REPO, timeout=timeout, env=_env()
    )
    assert result.returncode == 0, result.stderr
    return result
