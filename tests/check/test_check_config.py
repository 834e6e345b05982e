"""Choosing rules: ``--select`` / ``--ignore``, ``[tool.kinfk.check]`` in pyproject.toml and
kinfk.toml (select, ignore, per-file-ignores, strict), which config file applies to which file,
and the one-line errors for bad codes and bad config files."""

from __future__ import annotations

import pathlib

import pytest

from kinfk.check.config import ConfigFinder, Settings, read_config
from kinfk.check.pathglob import Glob
from kinfk.cli import main

from conftest import one_line

# A warning (axis-not-unit, line 6) and an info (joint-floating, line 9): with --strict the first fails.
ROBOT = """\
<robot name="r">
  <link name="a"/>
  <link name="b"/>
  <joint name="j" type="revolute">
    <parent link="a"/><child link="b"/>
    <axis xyz="0 0 2"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="f" type="floating"><parent link="b"/><child link="c"/></joint>
  <link name="c"/>
</robot>
"""
BOTH = ["axis-not-unit", "joint-floating"]


@pytest.fixture
def run(capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch, tmp_path: pathlib.Path):
    """``kinfk check ARGS`` in ``tmp_path`` -> (exit code, codes reported in order, stderr)."""
    monkeypatch.chdir(tmp_path)

    def check(*args: str) -> tuple[int, list[str], str]:
        code = main(["check", *args])
        captured = capsys.readouterr()
        *lines, _summary = captured.out.splitlines() or [""]
        return code, [line.split(": ", 1)[1].split()[1] for line in lines], captured.err

    return check


def write(path: pathlib.Path, text: str) -> str:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return str(path)


# --- the command line ---------------------------------------------------------------------------
def test_select_and_ignore(run, tmp_path: pathlib.Path) -> None:
    robot = write(tmp_path / "r.urdf", ROBOT)
    assert run(robot)[:2] == (0, BOTH)
    assert run("--select", "joint-floating", robot)[:2] == (0, ["joint-floating"])
    assert run("--ignore", "joint-floating", robot)[:2] == (0, ["axis-not-unit"])
    assert run("--ignore", "joint-floating,axis-not-unit", robot)[:2] == (0, [])
    assert run("--ignore", "joint-floating", "--ignore", "axis-not-unit", robot)[:2] == (0, [])
    assert run("--select", "axis-not-unit,joint-floating", "--ignore", "axis-not-unit", robot)[:2] == (0, ["joint-floating"])
    assert run("--select", " axis-not-unit , ", robot)[:2] == (0, ["axis-not-unit"])  # spaces and a trailing comma


def test_strict_counts_only_what_is_reported(run, tmp_path: pathlib.Path) -> None:
    robot = write(tmp_path / "r.urdf", ROBOT)
    assert run("--strict", robot)[:2] == (1, BOTH)
    assert run("--strict", "--ignore", "axis-not-unit", robot)[:2] == (0, ["joint-floating"])
    assert run("--strict", "--select", "joint-floating", robot)[:2] == (0, ["joint-floating"])


def test_the_summary_counts_what_is_reported(run, tmp_path: pathlib.Path, capsys: pytest.CaptureFixture[str]) -> None:
    robot = write(tmp_path / "r.urdf", ROBOT)
    assert main(["check", "--ignore", "axis-not-unit", robot]) == 0
    assert capsys.readouterr().out.splitlines()[-1] == "kinfk check: 1 file, 0 errors, 0 warnings, 1 info"


def test_an_unreadable_file_is_reported_whatever_is_selected(run, tmp_path: pathlib.Path) -> None:
    robot = write(tmp_path / "r.urdf", ROBOT)
    assert run("--select", "axis-zero", robot, "missing.urdf")[:2] == (2, ["file-unreadable"])
    code, found, err = run("--ignore", "file-unreadable", robot)
    assert (code, found) == (2, []) and one_line(err) and "--ignore file-unreadable: a file that cannot be read" in err
    write(tmp_path / "kinfk.toml", 'ignore = ["file-unreadable"]\n')
    code, found, err = run(robot)
    assert (code, found) == (2, []) and one_line(err) and "kinfk.toml:1: ignore: file-unreadable: " in err  # and its line


def test_an_ignored_error_does_not_fail(run, tmp_path: pathlib.Path) -> None:
    """An error that does not block loading (a negative effort: the poses do not depend on it) can
    be ignored; a blocking one (axis-zero) cannot, see tests/check/test_check_unsilenceable.py."""
    robot = write(tmp_path / "r.urdf", ROBOT.replace('effort="1"', 'effort="-1"'))
    assert run(robot)[:2] == (1, ["axis-not-unit", "limit-negative", "joint-floating"])
    assert run("--ignore", "limit-negative", robot)[:2] == (0, BOTH)


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (
            ["--ignore", "mass-not-positve"],
            "--ignore mass-not-positve: unknown rule 'mass-not-positve'; did you mean 'mass-not-positive'",
        ),
        (["--select", "axis-not-unit,nope"], "--select nope: unknown rule 'nope'; kinfk check --rules lists them"),
        (["--ignore", ","], "--ignore ',': expected rule codes"),
        (["--config", "nowhere.toml"], "nowhere.toml: cannot be read"),
        (["--config", "x.toml", "--no-config"], "not allowed with argument"),
    ],
    ids=["ignore-misspelt", "select-unknown", "empty", "config-missing", "config-and-no-config"],
)
def test_bad_codes_are_usage_errors(run, tmp_path: pathlib.Path, args: list[str], needle: str) -> None:
    robot = write(tmp_path / "r.urdf", ROBOT)
    if "not allowed" in needle:
        with pytest.raises(SystemExit) as stop:
            run(*args, robot)
        assert stop.value.code == 2
        return
    code, found, err = run(*args, robot)
    assert (code, found) == (2, [])
    assert one_line(err) and needle in err, err


def test_help_names_every_new_option(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        main(["check", "--help"])
    out = capsys.readouterr().out
    options = (
        "--select",
        "--ignore",
        "--no-inline",
        "--config",
        "--no-config",
        "--robots-only",
        "--show-files",
        "--stdin-filename",
    )
    for option in options:
        assert option in out, option
    assert "kinfk: ignore[CODE]" in out and "[tool.kinfk.check]" in out


# --- config files -------------------------------------------------------------------------------
def test_pyproject_table(run, tmp_path: pathlib.Path) -> None:
    robot = write(tmp_path / "urdf" / "r.urdf", ROBOT)
    write(
        tmp_path / "pyproject.toml", '[project]\nname = "x"\n\n[tool.kinfk.check]\nignore = ["joint-floating"]\nstrict = true\n'
    )
    assert run(robot)[:2] == (1, ["axis-not-unit"])  # strict from the file
    assert run("--ignore", "axis-not-unit", robot)[:2] == (0, [])  # --ignore adds to the file's
    assert run("--select", "joint-floating", robot)[:2] == (0, ["joint-floating"])  # --select replaces it
    assert run("--no-config", robot)[:2] == (0, BOTH)


@pytest.mark.parametrize(
    "text",
    ['select = ["axis-not-unit"]\n', '[check]\nselect = ["axis-not-unit"]\n'],
    ids=["top-level", "check-table"],
)
def test_kinfk_toml(run, tmp_path: pathlib.Path, text: str) -> None:
    robot = write(tmp_path / "r.urdf", ROBOT)
    write(tmp_path / "kinfk.toml", text)
    assert run(robot)[:2] == (0, ["axis-not-unit"])


def test_the_nearest_config_wins_and_kinfk_toml_before_pyproject(run, tmp_path: pathlib.Path) -> None:
    top = write(tmp_path / "r.urdf", ROBOT)
    deep = write(tmp_path / "a" / "b" / "r.urdf", ROBOT)
    write(tmp_path / "pyproject.toml", '[tool.kinfk.check]\nignore = ["joint-floating"]\n')
    write(tmp_path / "a" / "pyproject.toml", '[tool.kinfk.check]\nignore = ["axis-not-unit"]\n')
    write(tmp_path / "a" / "b" / "pyproject.toml", '[project]\nname = "no kinfk table: not a config"\n')
    assert run(top)[:2] == (0, ["axis-not-unit"])
    assert run(deep)[:2] == (0, ["joint-floating"])
    assert run(top, deep)[:2] == (0, ["axis-not-unit", "joint-floating"])  # each file its own
    write(tmp_path / "a" / "kinfk.toml", "ignore = []\n")  # beside a pyproject.toml: kinfk.toml is read
    assert run(deep)[:2] == (0, BOTH)


def test_a_file_without_config_above_takes_the_working_directorys(run, tmp_path: pathlib.Path, monkeypatch) -> None:
    project = tmp_path / "project"
    write(project / "kinfk.toml", 'ignore = ["joint-floating"]\n')
    outside = write(tmp_path / "elsewhere" / "r.urdf", ROBOT)
    monkeypatch.chdir(project)
    assert run(outside)[:2] == (0, ["axis-not-unit"])


def test_explicit_config_file(run, tmp_path: pathlib.Path) -> None:
    robot = write(tmp_path / "r.urdf", ROBOT)
    write(tmp_path / "kinfk.toml", 'ignore = ["joint-floating"]\n')
    other = write(tmp_path / "conf" / "lint.toml", 'select = ["joint-floating"]\n')
    assert run("--config", other, robot)[:2] == (0, ["joint-floating"])
    no_table = write(tmp_path / "conf" / "pyproject.toml", '[project]\nname = "x"\n')
    code, _, err = run("--config", no_table, robot)
    assert code == 2 and one_line(err) and "has no [tool.kinfk.check] table" in err


def test_per_file_ignores(run, tmp_path: pathlib.Path) -> None:
    legacy = write(tmp_path / "legacy" / "deep" / "old.urdf", ROBOT)
    sim = write(tmp_path / "urdf" / "arm_sim.urdf", ROBOT)
    plain = write(tmp_path / "urdf" / "arm.urdf", ROBOT)
    write(
        tmp_path / "pyproject.toml",
        '[tool.kinfk.check.per-file-ignores]\n"legacy/**" = ["axis-not-unit", "joint-floating"]\n"*_sim.urdf" = ["joint-floating"]\n',
    )
    assert run(legacy, sim, plain)[:2] == (0, ["axis-not-unit", *BOTH])
    write(tmp_path / "pyproject.toml", '[tool.kinfk.check.per-file-ignores]\n"urdf" = ["axis-not-unit"]\n')  # a folder
    assert run(legacy, sim, plain)[:2] == (0, [*BOTH, "joint-floating", "joint-floating"])


@pytest.mark.parametrize(
    ("name", "text", "needle"),
    [
        ("kinfk.toml", "ignore = [", "kinfk.toml: not valid TOML: "),
        ("kinfk.toml", 'ignore = "axis-not-unit"\n', 'kinfk.toml: ignore: expected a list of rule codes, e.g. ["mass-not-positive"]'),
        ("kinfk.toml", 'ignore = ["axis-not-unt"]\n', "kinfk.toml: ignore: unknown rule 'axis-not-unt'; did you mean 'axis-not-unit'"),
        ("kinfk.toml", "ignores = []\n", "kinfk.toml: ignores: unknown key; did you mean 'ignore'?"),
        ("kinfk.toml", "per_file_ignores = {}\n", "kinfk.toml: per_file_ignores: unknown key; did you mean 'per-file-ignores'?"),
        ("kinfk.toml", 'strict = "yes"\n', "kinfk.toml: strict: expected true or false"),
        ("kinfk.toml", "strict = true\n[check]\nstrict = true\n", "kinfk.toml: strict: unknown key; with a [check] table"),
        ("kinfk.toml", 'per-file-ignores = ["a"]\n', "kinfk.toml: per-file-ignores: expected a table"),
        ("kinfk.toml", '[per-file-ignores]\n"*.urdf" = ["nope"]\n', 'kinfk.toml: per-file-ignores "*.urdf": unknown rule \'nope\''),
        ("pyproject.toml", '[tool.kinfk.check]\nselct = ["axis-not-unit"]\n', "pyproject.toml: [tool.kinfk.check] selct: unknown key; did you mean 'select'?"),
        ("pyproject.toml", '[tool.kinfk.chek]\nselect = []\n', "pyproject.toml: [tool.kinfk]: unknown key 'chek'; kinfk reads [tool.kinfk.check]"),
        ("pyproject.toml", "[tool]\nkinfk = 1\n", "pyproject.toml: [tool.kinfk]: expected a table"),
        ("pyproject.toml", b"\xff\xfe".decode("latin-1"), "pyproject.toml: not valid TOML"),
    ],
    ids=["not-toml", "not-a-list", "unknown-code", "unknown-key", "underscores", "strict-not-bool", "mixed", "per-file-not-table",
         "per-file-unknown-code", "pyproject-unknown-key", "pyproject-misspelt-table", "pyproject-not-table", "not-utf8"],
)  # fmt: skip
def test_a_bad_config_file_is_one_line_naming_the_file_and_key(
    run, tmp_path: pathlib.Path, name: str, text: str, needle: str
) -> None:
    robot = write(tmp_path / "r.urdf", ROBOT)
    (tmp_path / name).write_bytes(text.encode("latin-1"))
    code, found, err = run(robot)
    assert (code, found) == (2, [])
    assert one_line(err) and err.startswith(f"kinfk: {needle}"), err
    assert run("--no-config", robot)[:2] == (0, BOTH)


# --- the library --------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("glob", "matches", "misses"),
    [
        ("*.urdf", ["a.urdf"], ["a/b.urdf", "a.urdf.xacro"]),
        ("urdf/*.urdf", ["urdf/a.urdf"], ["a.urdf", "urdf/x/a.urdf.xacro"]),
        ("**/x.urdf", ["x.urdf", "a/x.urdf", "a/b/x.urdf"], ["ax.urdf"]),
        ("legacy/**", ["legacy/a.urdf", "legacy/a/b.urdf"], ["legacy.urdf"]),
        ("legacy", ["legacy/a.urdf"], ["legacy2/a.urdf"]),
        ("r?.urdf", ["r1.urdf"], ["r12.urdf"]),
        ("r[!0-9].urdf", ["ra.urdf"], ["r1.urdf"]),
        ("./a+b.urdf", ["a+b.urdf"], ["aab.urdf"]),
    ],
)
def test_glob(glob: str, matches: list[str], misses: list[str]) -> None:
    compiled = Glob(glob)
    assert all(compiled.fullmatch(m) for m in matches), matches
    assert not any(compiled.fullmatch(m) for m in misses), misses


def test_a_glob_without_slash_matches_names_anywhere(tmp_path: pathlib.Path) -> None:
    settings = Settings(per_file_ignores=(("*_sim.urdf", frozenset({"joint-floating"})),), root=str(tmp_path))
    assert settings.ignored(str(tmp_path / "a" / "b" / "arm_sim.urdf")) == {"joint-floating"}
    assert settings.ignored("/elsewhere/arm_sim.urdf") == {"joint-floating"}  # outside the root: by name only
    assert settings.ignored(None) == frozenset()  # stdin without a name


def test_read_config_and_finder(tmp_path: pathlib.Path) -> None:
    write(tmp_path / "pyproject.toml", '[tool.kinfk.check]\nselect = ["axis-zero"]\n')
    settings = read_config(str(tmp_path / "pyproject.toml"))
    assert settings is not None and settings.select == {"axis-zero"} and settings.root == str(tmp_path)
    assert read_config(write(tmp_path / "x" / "pyproject.toml", "[tool.black]\n")) is None
    finder = ConfigFinder()
    assert finder.for_file(str(tmp_path / "x" / "y" / "r.urdf")) == settings
    assert ConfigFinder(isolated=True).for_file(str(tmp_path / "r.urdf")) == Settings()
