"""``kinfk check DIR`` skips what git ignores without running git (issue 22, class 1).

A checked folder holding ``HEAD``, ``objects/``, ``refs/`` and a ``config`` naming commands
(``core.fsmonitor`` and friends), or a vendored subfolder with such a ``.git``, made the walk's
``git ls-files`` run a command. Now the walk reads ``.gitignore`` files itself: the canary tests
run kinfk on both layouts, and the semantics tests compare the files walked with what a real git
lists on repositories these tests make themselves (git as an oracle, with a config of their own).
"""

from __future__ import annotations

import os
import pathlib
import random
import shutil
import subprocess
import sys

import pytest

import kinfk.check.files
from kinfk.check.files import robot_files
from kinfk.cli import main

from conftest import REPO, SEED, one_line

ROBOT = '<robot name="r">\n  <link name="a"/>\n</robot>\n'
HOOKS = ("pre-commit", "post-checkout", "post-index-change", "pre-push", "fsmonitor-watchman", "reference-transaction")
needs_git = pytest.mark.skipif(shutil.which("git") is None, reason="the oracle is git")


# --- a checked folder must not choose what git runs ---------------------------------------------
def plant_repository(gitdir: pathlib.Path, worktree: pathlib.Path, canary: pathlib.Path) -> None:
    """What git takes for a repository, configured to run a script that writes ``canary``."""
    script = gitdir.parent / f"{gitdir.name}-payload.sh"
    script.write_text(f"#!/bin/sh\necho ran >> '{canary}'\n")
    script.chmod(0o755)
    (gitdir / "objects" / "info").mkdir(parents=True, exist_ok=True)
    (gitdir / "refs" / "heads").mkdir(parents=True, exist_ok=True)
    (gitdir / "hooks").mkdir(exist_ok=True)
    for hook in HOOKS:
        shutil.copy(script, gitdir / "hooks" / hook)
    (gitdir / "HEAD").write_text("ref: refs/heads/main\n")
    (gitdir / "config").write_text(
        "[core]\n\trepositoryformatversion = 0\n\tbare = false\n"
        f"\tworktree = {worktree}\n"
        f"\tfsmonitor = {script}\n\tpager = {script}\n\tsshCommand = {script}\n"
        f"\thooksPath = {gitdir / 'hooks'}\n\teditor = {script}\n\taskPass = {script}\n"
        f'[diff]\n\texternal = {script}\n[credential]\n\thelper = "!{script}"\n'
        f'[filter "x"]\n\tclean = {script}\n\tprocess = {script}\n'
    )


def check_everywhere(folder: pathlib.Path, capsys: pytest.CaptureFixture[str]) -> list[str]:
    """``kinfk check`` of ``folder`` through main() and a real process, with and without
    ``--show-files``; the files each listing shows."""
    shown = []
    for args in (["check", str(folder)], ["check", "--show-files", str(folder)]):
        assert main(args) == 0
        shown.append(capsys.readouterr().out)
        result = subprocess.run(
            [sys.executable, "-m", "kinfk", *args], capture_output=True, text=True, timeout=120, cwd=folder.parent
        )
        assert (result.returncode, result.stderr) == (0, "")
        assert result.stdout == shown[-1]
    return shown[1].splitlines()


def test_a_checked_folder_that_looks_like_a_repository_runs_nothing(
    tmp_path: pathlib.Path, capsys: pytest.CaptureFixture[str]
) -> None:
    urdf = tmp_path / "checkout" / "urdf"  # the four files a pull request adds beside its robot
    urdf.mkdir(parents=True)
    canary = tmp_path / "canary"
    plant_repository(urdf, urdf, canary)
    (urdf / "robot.urdf").write_text(ROBOT)
    assert check_everywhere(urdf, capsys) == [str(urdf / "robot.urdf")]
    assert not canary.exists()


@pytest.mark.parametrize("layout", ["git-folder", "git-file"])
def test_a_vendored_repository_below_runs_nothing(
    tmp_path: pathlib.Path, capsys: pytest.CaptureFixture[str], layout: str
) -> None:
    urdf = tmp_path / "checkout" / "urdf"
    vendor = urdf / "vendor"  # a tarball's or a submodule's own .git
    vendor.mkdir(parents=True)
    canary = tmp_path / "canary"
    if layout == "git-folder":
        plant_repository(vendor / ".git", vendor, canary)
    else:  # .git a file naming the git folder, as a submodule's does
        plant_repository(urdf / "modules", vendor, canary)
        (vendor / ".git").write_text(f"gitdir: {urdf / 'modules'}\n")
    (vendor / ".gitignore").write_text("generated/\n")
    (vendor / "generated").mkdir()
    (vendor / "generated" / "g.urdf").write_text(ROBOT)
    (vendor / "v.urdf").write_text(ROBOT)
    (urdf / "robot.urdf").write_text(ROBOT)
    assert check_everywhere(urdf, capsys) == [str(urdf / "robot.urdf"), str(vendor / "v.urdf")]
    assert not canary.exists()


# --- the same files as git --------------------------------------------------------------------
def git(folder: pathlib.Path, *args: str) -> bytes:
    """Run git on a repository a test made, with no config but the test's own."""
    home = folder / ".." / "git-home"
    env = {
        "PATH": os.environ["PATH"],
        "HOME": str(home),
        "XDG_CONFIG_HOME": str(home),
        "GIT_CONFIG_NOSYSTEM": "1",
        "GIT_CONFIG_GLOBAL": os.devnull,
    }
    result = subprocess.run(
        ["git", "-c", "core.fsmonitor=false", *args], cwd=folder, env=env, capture_output=True, check=True, timeout=60
    )
    return result.stdout


def git_robots(folder: pathlib.Path, prefix: str = "") -> list[str]:
    """The ``.urdf`` files git does not ignore below ``folder``, not hidden, entering each
    repository git lists as a folder of its own (it lists those without looking in)."""
    found = []
    for path in os.fsdecode(git(folder, "ls-files", "--others", "--exclude-standard", "-z")).split("\0"):
        if path.endswith("/") and (folder / path / ".git").exists():
            found += git_robots(folder / path, prefix + path)
        elif path.endswith(".urdf") and not any(part.startswith(".") for part in path.split("/")):
            found.append(prefix + path)
    return sorted(found)


def walked(folder: pathlib.Path, root: pathlib.Path) -> list[str]:
    return sorted(pathlib.Path(p).relative_to(root).as_posix() for p in robot_files(str(folder)).files)


def make(root: pathlib.Path, files: list[str], rules: dict[str, str]) -> None:
    for name in files:
        (root / name).parent.mkdir(parents=True, exist_ok=True)
        (root / name).write_text(ROBOT)
    for name, text in rules.items():
        (root / name).parent.mkdir(parents=True, exist_ok=True)
        (root / name).write_bytes(text.encode())


FILES = [
    "a.urdf", "a.gen.urdf", "keep.gen.urdf", "build/b.urdf", "build/keep/k.urdf", "src/build/c.urdf",
    "src/c.urdf", "src/out.urdf", "src/deep/out.urdf", "src/deep/x/out.urdf", "docs/d.urdf", "docs/api/d.urdf",
    "only/dir.urdf", "only/file.urdf/inside.urdf", "logs/l.urdf", "logs/2024/l.urdf", "cache/sub/c.urdf",
    "space .urdf", "hash#.urdf", "#hash.urdf", "!bang.urdf", "star*.urdf", "starX.urdf", "CR.urdf", "w/x/y.urdf",
    "w/x.urdf", "w/y.urdf", "w/z/y.urdf", "ex/e.urdf", "ex/f.urdf", "vendor/v.urdf", "vendor/out/o.urdf", "vendor/a.gen.urdf",
    "trailing.urdf",
]  # fmt: skip
RULES = {
    ".gitignore": "*.gen.urdf\n!keep.gen.urdf\n/build/\n!/build/keep/\nsrc/out.urdf\n**/x/out.urdf\n"
    "docs/*\n!docs/api/\nfile.urdf/\ndir.urdf/\nlogs/**/l.urdf\ncache/\n!cache/sub/\n"
    "space\\ .urdf\n\\#hash.urdf\n\\!bang.urdf\nstar\\*.urdf\n#a comment\n   \nCR.urdf\r\n"
    "trailing.urdf   \n",
    "w/.gitignore": "*\n!*/\n!x.urdf\n!z/\n",
    ".git/info/exclude": "ex/e.urdf\n*.gen.urdf\n",
    "vendor/.gitignore": "out/\n",  # a repository of its own: the outer rules stop at it
}


@needs_git
def test_the_walk_skips_exactly_what_git_ignores(tmp_path: pathlib.Path) -> None:
    root = tmp_path / "repo"
    root.mkdir()
    git(root, "init", "-q")
    (root / "vendor").mkdir()
    git(root / "vendor", "init", "-q")
    make(root, FILES, RULES)
    expected = git_robots(root)
    assert walked(root, root) == expected
    skipped = set(FILES) - set(expected)  # the test can fail: rules of each kind applied, or not
    assert {"a.gen.urdf", "build/b.urdf", "src/out.urdf", "src/deep/x/out.urdf", "docs/d.urdf", "logs/l.urdf"} <= skipped
    assert {"only/file.urdf/inside.urdf", "space .urdf", "#hash.urdf", "CR.urdf", "trailing.urdf", "ex/e.urdf"} <= skipped
    assert {"build/keep/k.urdf", "cache/sub/c.urdf"} <= skipped  # not re-included below an ignored folder
    assert {"w/y.urdf", "w/x/y.urdf", "vendor/out/o.urdf"} <= skipped
    assert {"keep.gen.urdf", "src/build/c.urdf", "docs/api/d.urdf", "only/dir.urdf", "w/x.urdf", "vendor/a.gen.urdf"} <= set(
        expected
    )
    for sub in ("src", "src/deep", "w", "w/x", "docs", "only", "vendor"):  # the top's rules reach a folder named
        assert walked(root / sub, root) == [p for p in expected if p.startswith(sub + "/")]
    assert walked(root / "build", root) == ["build/b.urdf", "build/keep/k.urdf"]  # named: walked, as before


def random_pattern(r: random.Random) -> str:
    """A gitignore line of the pieces git's rules combine; '**' only as a whole segment in an
    anchored pattern (git's code reads ``/a**/`` otherwise than gitignore(5) does, kinfk as the
    page says)."""
    atoms = ["a", "b", "ab", "*", "?", "[ab]", "[!a]", "[^b]", "[a-b]", "[z-a]", "[]a]", "[a-]", "[[:alpha:]]",
             "[[:foo:]]", "[a", "\\", "\\*", "\\a", "\\/", ".urdf", "*.urdf"]  # fmt: skip
    count = r.choice([1, 1, 1, 2, 2, 3])
    segments = [
        "**" if r.random() < 0.2 else "".join(r.choices(atoms + ["**"] * (count == 1), k=r.randint(1, 3))) for _ in range(count)
    ]
    line = ("/" if r.random() < 0.2 else "") + "/".join(segments) + ("/" if r.random() < 0.2 else "")
    return ("!" if r.random() < 0.25 else "") + line + r.choice(["", "", "", "  ", "\\ "])


def random_tree(r: random.Random, folder: pathlib.Path, depth: int = 0) -> None:
    for _ in range(r.randint(1, 4)):
        name = r.choice(["a", "b", "ab", "ba", "x", "aa", "a*b", "[a", "-"])
        if depth < 3 and r.random() < 0.45:
            (folder / name).mkdir(exist_ok=True)
            random_tree(r, folder / name, depth + 1)
        elif not (folder / f"{name}.urdf").is_dir():
            (folder / f"{name}.urdf").write_text(ROBOT)
    if r.random() < 0.6:
        end = "\r\n" if r.random() < 0.1 else "\n"
        (folder / ".gitignore").write_text(end.join(random_pattern(r) for _ in range(r.randint(1, 4))) + end)


@needs_git
@pytest.mark.parametrize("seed", [SEED, SEED + 1])
def test_random_rules_skip_what_git_ignores(tmp_path: pathlib.Path, seed: int) -> None:
    r = random.Random(seed)
    root = tmp_path / "repo"
    root.mkdir()
    git(root, "init", "-q")
    for i in range(80):  # 80 trees, one git run: rules of one tree do not reach another
        (root / f"t{i}").mkdir()
        random_tree(r, root / f"t{i}")
    (root / ".git" / "info" / "exclude").write_text("\n".join(random_pattern(r) for _ in range(3)) + "\n")
    expected = git_robots(root)
    assert walked(root, root) == expected
    assert 100 < len(expected) < len(list(root.rglob("*.urdf"))) - 100


# --- where rules come from, and what is not read ------------------------------------------------
def test_outside_a_work_tree_nothing_is_ignored(tmp_path: pathlib.Path) -> None:
    if any((p / ".git").exists() for p in tmp_path.parents):
        pytest.skip("the temporary folder is inside a git work tree")
    make(tmp_path, ["a.urdf", "b/b.urdf"], {".gitignore": "*.urdf\n"})
    assert walked(tmp_path, tmp_path) == ["a.urdf", "b/b.urdf"]
    (tmp_path / "b" / ".git").write_text("gitdir: ../.git/modules/b\n")  # a submodule's: a work tree's top
    assert walked(tmp_path, tmp_path) == ["a.urdf", "b/b.urdf"]
    (tmp_path / "b" / ".gitignore").write_text("*.urdf\n")
    assert walked(tmp_path, tmp_path) == ["a.urdf"]


def test_rule_files_are_read_only_when_regular_and_small(tmp_path: pathlib.Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import kinfk.check.gitignore

    make(tmp_path, ["a/a.urdf", "b/b.urdf", "c/c.urdf", "d/d.urdf"], {"a/.gitignore": "*.urdf\n", "secret": "*.urdf\n"})
    (tmp_path / ".git").mkdir()
    os.symlink(tmp_path / "secret", tmp_path / "b" / ".gitignore")  # git does not follow it either
    os.mkfifo(tmp_path / "c" / ".gitignore")  # would hang a reader that opened it blocking
    (tmp_path / "d" / ".gitignore").write_text("*.urdf\n" + "#" * 100)
    monkeypatch.setattr(kinfk.check.gitignore, "MAX_RULE_FILE_BYTES", 100)
    assert walked(tmp_path, tmp_path) == ["b/b.urdf", "c/c.urdf", "d/d.urdf"]
    (tmp_path / ".git" / "info").mkdir()
    os.symlink(tmp_path / "secret", tmp_path / ".git" / "info" / "exclude")
    assert walked(tmp_path, tmp_path) == ["b/b.urdf", "c/c.urdf", "d/d.urdf"]


def test_a_link_is_not_a_folder_to_a_folders_only_pattern(tmp_path: pathlib.Path) -> None:
    make(tmp_path, ["real/r.urdf"], {".gitignore": "real/\nlink/\n"})
    (tmp_path / ".git").mkdir()
    os.symlink(tmp_path / "real", tmp_path / "link")  # git lists a link as a file: link/ spares it
    assert walked(tmp_path, tmp_path) == ["link/r.urdf"]
    (tmp_path / ".gitignore").write_text("real/\nlink\n")
    assert walked(tmp_path, tmp_path) == []


# --- bounded: costly patterns, many patterns ----------------------------------------------------
def test_patterns_that_backtrack_as_regular_expressions_cost_little(tmp_path: pathlib.Path) -> None:
    """Written as one regular expression, ``*a*a*a*a*a*a*b`` against 100 ``a`` backtracks for over a
    minute (pathspec 1.1, measured once: docs/performance.md); kinfk checks a folder of such names under a CPU cap."""
    (tmp_path / ".git").mkdir()
    stars = ["*a" * k + "*b" for k in range(2, 30)] + ["**/" + "*[ab]" * 20 + "*c/**/x", "*" + "?" * 60 + "c*"]
    (tmp_path / ".gitignore").write_text("\n".join(stars) + "\n")
    for i in range(40):
        folder = tmp_path / ("a" * 200 + str(i))
        folder.mkdir()
        (folder / ("a" * 240 + ".urdf")).write_text(ROBOT)
    code = (
        "import resource, sys; resource.setrlimit(resource.RLIMIT_CPU, (60, 60)); "
        "from kinfk.check.files import robot_files; print(len(robot_files(sys.argv[1]).files))"
    )
    result = subprocess.run([sys.executable, "-c", code, str(tmp_path)], capture_output=True, text=True, timeout=120, cwd=REPO)
    assert (result.returncode, result.stdout, result.stderr) == (0, "40\n", "")


@pytest.mark.parametrize(
    ("limit", "value", "needle"),
    [
        ("MAX_RULE_WORK", 10_000, "ignore patterns take more than 10000 steps"),
        ("MAX_ENTRIES", 500, "more than 500 files, folders and ignore patterns"),
    ],
)
def test_ignore_rules_count_toward_the_walks_limits(
    tmp_path: pathlib.Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    limit: str,
    value: int,
    needle: str,
) -> None:
    (tmp_path / ".git").mkdir()
    (tmp_path / ".gitignore").write_text("".join(f"*[ab]*{i}*.gen\n" for i in range(1000)))
    make(tmp_path, [f"d{i}/r.urdf" for i in range(20)], {})
    monkeypatch.setattr(kinfk.check.files, limit, value)
    assert main(["check", str(tmp_path)]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and one_line(captured.err) and needle in captured.err
