"""``kinfk check DIR`` follows no symbolic link out of the folder's tree (issue 22, class 3's
sibling): a pull request's ``urdf/x.urdf -> /home/runner/.ssh/id_rsa`` or a linked folder of the
runner's is neither read nor looked at, and the run says so on stderr, in the same words whether
the target exists or not. Links within the tree are followed as before."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from kinfk.check.files import robot_files
from kinfk.cli import main

SECRET = '<robot name="SECRET"><link name="SECRET_LINK"/></robot>\n'
ROBOT = '<robot name="ok"><link name="base"/></robot>\n'


def checkout(tmp_path: Path, *, target_exists: bool) -> Path:
    """outer/checkout/.git with urdf/ok.urdf, urdf/evil.urdf -> outer/private/secret.urdf, urdf/dir
    -> outer/private, and urdf/inside.urdf -> ../models/inside.urdf (inside the checkout)."""
    root = tmp_path / "outer" / "checkout"
    (root / ".git").mkdir(parents=True)
    (root / "urdf").mkdir()
    (root / "models").mkdir()
    (root / "urdf" / "ok.urdf").write_text(ROBOT)
    (root / "models" / "inside.urdf").write_text(ROBOT)
    private = tmp_path / "outer" / "private"
    if target_exists:
        private.mkdir()
        (private / "secret.urdf").write_text(SECRET)
    os.symlink(private / "secret.urdf", root / "urdf" / "evil.urdf")
    os.symlink(private, root / "urdf" / "dir")
    os.symlink(Path("..") / "models" / "inside.urdf", root / "urdf" / "inside.urdf")
    return root


def check(root: Path, capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, str, str]:
    cwd = os.getcwd()
    os.chdir(root)
    try:
        code = main(["check", *args, "urdf"])
    finally:
        os.chdir(cwd)
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize("target_exists", [True, False], ids=["target-exists", "target-missing"])
def test_a_link_out_of_the_checkout_is_not_read(target_exists: bool, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    root = checkout(tmp_path, target_exists=target_exists)
    code, out, err = check(root, capsys)
    assert code == 0 and "SECRET" not in out + err
    assert out.splitlines()[-1] == "kinfk check: 2 files, 0 errors, 0 warnings, 0 infos"  # ok.urdf and inside.urdf
    assert err.splitlines() == [
        "kinfk: check: urdf/dir: a symbolic link out of the folder's tree; not followed (name its target to check it)",
        "kinfk: check: urdf/evil.urdf: a symbolic link out of the folder's tree; not followed (name its target to check it)",
    ]


def test_what_is_said_does_not_depend_on_the_target(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    seen = [check(checkout(tmp_path / name, target_exists=name == "a"), capsys, "--show-files") for name in ("a", "b")]
    assert seen[0] == seen[1] and seen[0][1] == "urdf/inside.urdf\nurdf/ok.urdf\n"


def test_the_walk_lists_the_links_it_did_not_follow(tmp_path: Path) -> None:
    root = checkout(tmp_path, target_exists=True)
    walk = robot_files(str(root / "urdf"))
    assert [Path(f).name for f in walk.files] == ["inside.urdf", "ok.urdf"]
    assert [Path(f).name for f in walk.outside] == ["dir", "evil.urdf"]


def test_without_a_checkout_the_tree_is_the_folder_given(tmp_path: Path) -> None:
    (tmp_path / "robots").mkdir()
    (tmp_path / "elsewhere.urdf").write_text(ROBOT)
    os.symlink(tmp_path / "elsewhere.urdf", tmp_path / "robots" / "linked.urdf")
    walk = robot_files(str(tmp_path / "robots"))
    assert walk.files == () and [Path(f).name for f in walk.outside] == ["linked.urdf"]
