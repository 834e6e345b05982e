"""Choosing files: ``kinfk check DIR`` walks a folder (robot files only, hidden, virtualenv,
colcon and git-ignored folders skipped, links followed once, bounded), ``-`` reads URDF from stdin,
``--robots-only`` leaves out macro files named on the command line, ``--show-files`` lists, and the
pre-commit hook is declared as documented."""

from __future__ import annotations

import os
import pathlib
import re
import shutil
import subprocess
import sys

import pytest
import yaml

import kinfk.check.files
from kinfk.check.files import macro_file, robot_files
from kinfk.cli import main

from conftest import REPO, ROBOTS, one_line

XACRO_NS = 'xmlns:xacro="http://www.ros.org/wiki/xacro"'
GOOD = '<robot name="r">\n  <link name="a"/>\n</robot>\n'
WARN = '<robot name="r">\n  <link name="a"/>\n  <link name="b"/>\n  <joint name="j" type="floating"><parent link="a"/><child link="b"/></joint>\n</robot>\n'
XACRO_FILES = {
    "robot.urdf.xacro": f'<robot name="r" {XACRO_NS}>\n  <xacro:if value="true"><link name="a"/></xacro:if>\n</robot>\n',
    "calls.xacro": f'<robot name="r" {XACRO_NS}>\n  <xacro:include filename="macros.xacro"/>\n  <xacro:arm/>\n</robot>\n',
    "wrapper.xacro": f'<robot name="r" {XACRO_NS}>\n  <xacro:include filename="robot.urdf.xacro"/>\n</robot>\n',
    "broken.xacro": "<robot><link></robot>\n",  # not XML: checked, so the finding says why
    "macros.xacro": f'<robot {XACRO_NS}>\n  <xacro:include filename="materials.xacro"/>\n  <xacro:macro name="arm"><link name="a"/></xacro:macro>\n</robot>\n',
    "materials.xacro": f'<robot {XACRO_NS}>\n  <material name="blue"><color rgba="0 0 1 1"/></material>\n  <xacro:property name="x" value="1"/>\n</robot>\n',
    "moveit.srdf.xacro": f'<robot name="r" {XACRO_NS}>\n  <xacro:group/>\n</robot>\n',
    "launch.xacro": f"<launch {XACRO_NS}><node/></launch>\n",
}
ROBOT_XACROS = ["broken.xacro", "calls.xacro", "robot.urdf.xacro", "wrapper.xacro"]
MACRO_XACROS = ["launch.xacro", "macros.xacro", "materials.xacro", "moveit.srdf.xacro"]


def write(path: pathlib.Path, text: str = GOOD) -> pathlib.Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


def tree(root: pathlib.Path) -> None:
    """Robot files, files that are no robot, and folders a walk skips."""
    write(root / "b.urdf")
    write(root / "a.urdf")
    for name, text in XACRO_FILES.items():
        write(root / "x" / name, text)
    write(root / "notes.txt", "not a robot")
    write(root / "robot.urdf.bak")
    write(root / ".hidden" / "h.urdf")
    write(root / ".#a.urdf")  # an editor's lock file
    write(root / "venv" / "pyvenv.cfg", "home = /usr\n")
    write(root / "venv" / "lib" / "v.urdf")
    write(root / "conda" / "conda-meta" / "history", "")
    write(root / "conda" / "c.urdf")
    write(root / "node_modules" / "n.urdf")
    write(root / "sub" / "__pycache__" / "p.urdf")
    write(root / "ws" / "install" / "COLCON_IGNORE", "")
    write(root / "ws" / "install" / "share" / "i.urdf")
    write(root / "ws" / "src" / "pkg" / "urdf" / "s.urdf")
    write(root / "ws" / "src" / "old" / "CATKIN_IGNORE", "")
    write(root / "ws" / "src" / "old" / "o.urdf")


EXPECTED = ["a.urdf", "b.urdf", "ws/src/pkg/urdf/s.urdf", *(f"x/{n}" for n in ROBOT_XACROS)]


def relative(paths: tuple[str, ...], root: pathlib.Path) -> list[str]:
    return [pathlib.Path(p).relative_to(root).as_posix() for p in paths]


# --- the walk -----------------------------------------------------------------------------------
def test_a_walk_finds_robot_files_in_order_and_skips_the_rest(tmp_path: pathlib.Path) -> None:
    tree(tmp_path)
    walk = robot_files(str(tmp_path))
    assert relative(walk.files, tmp_path) == EXPECTED
    assert relative(walk.macro_files, tmp_path) == [f"x/{n}" for n in MACRO_XACROS]
    assert all(p.startswith(str(tmp_path)) for p in walk.files)


def test_paths_start_as_the_folder_was_given(tmp_path: pathlib.Path, monkeypatch: pytest.MonkeyPatch) -> None:
    write(tmp_path / "urdf" / "r.urdf")
    monkeypatch.chdir(tmp_path)
    assert robot_files("urdf").files == ("urdf/r.urdf",)
    assert robot_files("urdf/").files == ("urdf/r.urdf",)
    assert robot_files(".").files == ("urdf/r.urdf",)


def test_links_are_followed_once_and_loops_end(tmp_path: pathlib.Path) -> None:
    (tmp_path / ".git").mkdir()  # one checkout holds both: links out of it are not followed (test_check_files_links.py)
    write(tmp_path / "outside" / "o.urdf")
    write(tmp_path / "root" / "a" / "r.urdf")
    os.symlink(tmp_path / "root", tmp_path / "root" / "a" / "loop")  # a -> root -> a -> ...
    os.symlink(tmp_path / "outside", tmp_path / "root" / "linked")
    os.symlink(tmp_path / "root" / "a" / "r.urdf", tmp_path / "root" / "same.urdf")  # the same file again
    os.symlink(tmp_path / "nowhere.urdf", tmp_path / "root" / "dangling.urdf")
    assert relative(robot_files(str(tmp_path / "root")).files, tmp_path / "root") == ["a/r.urdf", "linked/o.urdf"]


@pytest.mark.parametrize(
    ("limit", "value", "needle"), [("MAX_ENTRIES", 5, "more than 5 files"), ("MAX_DEPTH", 2, "more than 2 folders deep")]
)
def test_the_walk_is_bounded(
    tmp_path: pathlib.Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    limit: str,
    value: int,
    needle: str,
) -> None:
    tree(tmp_path)
    write(tmp_path / "d1" / "d2" / "d3" / "d4" / "deep.urdf")
    monkeypatch.setattr(kinfk.check.files, limit, value)
    assert main(["check", str(tmp_path)]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and one_line(captured.err) and needle in captured.err


@pytest.mark.skipif(shutil.which("git") is None, reason="git is not installed")
def test_what_git_ignores_is_skipped(tmp_path: pathlib.Path) -> None:
    def git(folder: pathlib.Path, *args: str) -> None:
        subprocess.run(["git", *args], cwd=folder, check=True, capture_output=True, timeout=30)

    git(tmp_path, "init", "-q")
    write(tmp_path / ".gitignore", "build/\n*.gen.urdf\n")
    write(tmp_path / "a.urdf")
    write(tmp_path / "a.gen.urdf")
    write(tmp_path / "build" / "b.urdf")
    write(tmp_path / "src" / "c.urdf")
    write(tmp_path / "src" / "c.gen.urdf")
    nested = tmp_path / "src" / "vendor"  # a repository of its own (vcs import, a submodule)
    write(nested / "v.urdf")
    write(nested / "out" / "generated.urdf")
    git(nested, "init", "-q")
    write(nested / ".gitignore", "out/\n")
    assert relative(robot_files(str(tmp_path)).files, tmp_path) == ["a.urdf", "src/c.urdf", "src/vendor/v.urdf"]
    assert relative(robot_files(str(tmp_path / "src")).files, tmp_path) == ["src/c.urdf", "src/vendor/v.urdf"]
    assert robot_files(str(tmp_path / "build")).files == (str(tmp_path / "build" / "b.urdf"),)  # named: walked


def test_macro_file() -> None:
    arm = REPO / "tests" / "xacro" / "kinfk_arm_description" / "urdf"
    assert macro_file(str(arm / "materials.xacro"))
    assert not macro_file(str(arm / "arm.urdf.xacro"))
    assert not macro_file(str(ROBOTS / "ur5.urdf"))  # a .urdf always counts
    assert not macro_file(str(arm / "nowhere.xacro"))  # missing: check says so


# --- kinfk check DIR ----------------------------------------------------------------------------
@pytest.fixture
def run(capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch, tmp_path: pathlib.Path):
    monkeypatch.chdir(tmp_path)

    def check(*args: str) -> tuple[int, str, str]:
        code = main(["check", *args])
        captured = capsys.readouterr()
        return code, captured.out, captured.err

    return check


def test_check_a_folder(run, tmp_path: pathlib.Path) -> None:
    tree(tmp_path)
    code, out, err = run(".")
    assert code == 1  # broken.xacro
    files = [line.split(":")[0] for line in out.splitlines()[:-1]]
    assert files == ["x/broken.xacro"]
    assert out.splitlines()[-1] == f"kinfk check: {len(EXPECTED)} files, 1 error, 0 warnings, 0 infos"
    assert err == ""
    code, out, _ = run("--show-files", ".")
    assert (code, out.splitlines()) == (0, EXPECTED)


def test_folders_and_files_mix_in_the_order_given(run, tmp_path: pathlib.Path) -> None:
    write(tmp_path / "d" / "b.urdf", WARN)
    write(tmp_path / "d" / "a.urdf")
    write(tmp_path / "z.urdf", WARN)
    code, out, _ = run("--show-files", "z.urdf", "d", "z.urdf")
    assert (code, out.splitlines()) == (0, ["z.urdf", "d/a.urdf", "d/b.urdf", "z.urdf"])
    code, out, _ = run("z.urdf", "d")
    assert code == 0
    assert [line.split(":")[0] for line in out.splitlines()[:-1]] == ["z.urdf", "d/b.urdf"]


def test_a_folder_without_robot_files(run, tmp_path: pathlib.Path) -> None:
    (tmp_path / "empty").mkdir()
    code, out, err = run("empty")
    assert (code, out) == (0, "kinfk check: 0 files, 0 errors, 0 warnings, 0 infos\n")
    assert one_line(err) and "no robot files in empty" in err
    write(tmp_path / "macros" / "m.xacro", XACRO_FILES["macros.xacro"])
    code, _, err = run("macros", str(ROBOTS / "ur5.urdf"))
    assert code == 0 and one_line(err) and "no robot files in macros (1 .xacro file of macros only)" in err


def test_robots_only_skips_named_macro_files(run, tmp_path: pathlib.Path) -> None:
    for name, text in XACRO_FILES.items():
        write(tmp_path / name, text)
    named = sorted(XACRO_FILES)
    code, out, _ = run("--robots-only", "--show-files", *named)
    assert (code, out.splitlines()) == (0, [n for n in named if n in ROBOT_XACROS])
    code, out, _ = run("materials.xacro")  # named without --robots-only: checked as before
    assert code == 1 and "no-links" in out


# --- stdin --------------------------------------------------------------------------------------
def stdin_check(*args: str, data: str | bytes, cwd: pathlib.Path = REPO) -> subprocess.CompletedProcess[bytes]:
    raw = data.encode() if isinstance(data, str) else data
    return subprocess.run([sys.executable, "-m", "kinfk", "check", *args], input=raw, capture_output=True, cwd=cwd, timeout=60)


def test_stdin(tmp_path: pathlib.Path) -> None:
    result = stdin_check("-", data=(ROBOTS / "ur5.urdf").read_bytes())
    assert (result.returncode, result.stdout, result.stderr) == (0, b"kinfk check: 1 file, 0 errors, 0 warnings, 0 infos\n", b"")
    result = stdin_check("-", str(ROBOTS / "floating_base.urdf"), data=WARN.replace('type="floating"', 'type="sideways"'))
    lines = result.stdout.decode().splitlines()
    assert result.returncode == 1
    assert lines[0].startswith("<stdin>:4: error joint-type-unknown joint 'j': ")
    assert lines[1].startswith(f"{ROBOTS / 'floating_base.urdf'}:82: info joint-floating")
    assert lines[-1] == "kinfk check: 2 files, 1 error, 0 warnings, 1 info"


def test_stdin_formats_and_suppression() -> None:
    result = stdin_check("--format", "github", "-", data=WARN)
    assert result.stdout.decode().startswith("::notice file=<stdin>,line=4,title=joint-floating::")
    text = WARN.replace("  <joint", "  <!-- kinfk: ignore[joint-floating] -->\n  <joint")
    assert stdin_check("-", data=text).stdout == b"kinfk check: 1 file, 0 errors, 0 warnings, 0 infos\n"


def test_stdin_meshes_resolve_from_the_working_directory(tmp_path: pathlib.Path) -> None:
    shutil.copy(REPO / "tests" / "check_cases" / "meshes" / "tri.stl", tmp_path / "part.stl")
    text = GOOD.replace('<link name="a"/>', '<link name="a"><visual><geometry><mesh filename="{}"/></geometry></visual></link>')
    assert stdin_check("-", data=text.format("part.stl"), cwd=tmp_path).returncode == 0
    result = stdin_check("-", data=text.format("nowhere.stl"), cwd=tmp_path)
    assert result.returncode == 0 and b"<stdin>:2: warning mesh-missing" in result.stdout


def test_stdin_filename(tmp_path: pathlib.Path) -> None:
    (tmp_path / "urdf").mkdir()
    (tmp_path / "pyproject.toml").write_text('[tool.kinfk.check.per-file-ignores]\n"urdf/*_sim.urdf" = ["joint-floating"]\n')
    result = stdin_check("-", "--stdin-filename", "urdf/arm.urdf", data=WARN, cwd=tmp_path)
    assert result.stdout.decode().startswith("urdf/arm.urdf:4: info joint-floating")
    result = stdin_check("-", "--stdin-filename", "urdf/arm_sim.urdf", data=WARN, cwd=tmp_path)
    assert result.stdout == b"kinfk check: 1 file, 0 errors, 0 warnings, 0 infos\n"


def test_stdin_too_large_is_refused(capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    import io

    import kinfk.cli.commands.check
    import kinfk.urdf.safexml

    for module in (kinfk.cli.commands.check, kinfk.urdf.safexml):
        monkeypatch.setattr(module, "MAX_FILE_BYTES", 64)
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(GOOD.encode() * 100)))
    assert main(["check", "-"]) == 1
    assert capsys.readouterr().out.startswith("<stdin>: error file-too-large file is 65 bytes")


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["-", "-"], "- (stdin) is given twice"),
        (["--xacro", "-"], "stdin is read as URDF"),
        (["--stdin-filename", "a.urdf", "robots/ur5.urdf"], "--stdin-filename names what - (stdin) reads"),
    ],
    ids=["twice", "xacro", "stdin-filename-without-stdin"],
)
def test_stdin_usage_errors(args: list[str], needle: str) -> None:
    result = stdin_check(*args, data=GOOD)
    assert result.returncode == 2 and result.stdout == b""
    assert one_line(result.stderr.decode()) and needle in result.stderr.decode()


# --- the pre-commit hook ------------------------------------------------------------------------
def test_the_pre_commit_hook() -> None:
    (hook,) = yaml.safe_load((REPO / ".pre-commit-hooks.yaml").read_text())
    assert hook["id"] == "kinfk-check" and hook["language"] == "python"
    assert hook["entry"] == "kinfk check --robots-only"
    files = re.compile(hook["files"])
    assert all(files.search(n) for n in ["robots/ur5.urdf", "a/robot.urdf.xacro", "a/arm.xacro"])
    assert not any(files.search(n) for n in ["a/robot.srdf", "README.md", "a.urdf.bak"])


def blocks(text: str, language: str) -> list[str]:
    return re.findall(rf"```{language}\n(.*?)```", text, re.DOTALL)


def test_the_workflow_and_hook_snippets_work(tmp_path: pathlib.Path) -> None:
    """docs/check.md's GitHub workflow (moved there from the README) and pre-commit snippets."""
    page = (REPO / "docs" / "check.md").read_text()
    docs = [yaml.safe_load(block) for block in blocks(page, "yaml")]
    (workflow,) = [d for d in docs if "jobs" in d]
    steps = workflow["jobs"]["kinfk"]["steps"]
    assert workflow["jobs"]["kinfk"]["permissions"]["security-events"] == "write"
    (upload,) = [s for s in steps if s.get("uses", "").startswith("github/codeql-action/upload-sarif@")]
    assert upload["with"]["sarif_file"] == "kinfk.sarif"
    runs = [s["run"] for s in steps if s.get("run", "").startswith("kinfk check")]
    assert [r.split()[2:4] for r in runs] == [["--format", "github"], ["--format", "sarif"]]
    for run in runs:  # on this repository's robots instead of urdf/
        args = run.split(">")[0].split()[2:]
        result = subprocess.run(
            [sys.executable, "-m", "kinfk", "check", *[a if a != "urdf/" else "robots/" for a in args]],
            capture_output=True, text=True, cwd=REPO, timeout=60,
        )  # fmt: skip
        assert result.returncode == ("--strict" in args), result.stderr  # gripper.urdf's mimic-portability warning
        if "github" in args:
            assert result.stdout.startswith("::notice file=robots/floating_base.urdf,line=82,title=joint-floating::")
        else:
            assert yaml.safe_load(result.stdout)["version"] == "2.1.0"  # JSON is YAML
    pre_commits = [d for d in docs if "repos" in d]  # the hook fetched by pre-commit, and a local one
    assert len(pre_commits) == 2
    for pre_commit in pre_commits:
        assert [h["id"] for h in pre_commit["repos"][0]["hooks"]] == ["kinfk-check"]
    (local,) = [d["repos"][0]["hooks"][0] for d in pre_commits if d["repos"][0]["repo"] == "local"]
    (hook,) = yaml.safe_load((REPO / ".pre-commit-hooks.yaml").read_text())
    assert (local["entry"], local["files"]) == (hook["entry"], hook["files"])  # the same files, the same run


@pytest.mark.parametrize("doc", ["README.md", "docs/check.md"])
def test_the_config_snippets_are_read(doc: str, tmp_path: pathlib.Path) -> None:
    from kinfk.check.config import read_config

    (snippet, *_) = blocks((REPO / doc).read_text(), "toml")
    (tmp_path / "pyproject.toml").write_text(snippet)
    settings = read_config(str(tmp_path / "pyproject.toml"))
    assert settings is not None and "mass-not-positive" in settings.ignore
