"""``$(find NAME)`` and ``package://NAME`` cannot open a folder above the robot's own tree (issue 22,
class 2): the package search's step "above the URDF" stops at the nearest folder holding ``.git``
or a ``package.xml`` (:func:`kinfk.urdf.packages.robot_tree`), never above it.

Written as an attacker would: a checkout nested in a folder whose name the robot file knows, a
secret planted in that folder, and the robot file asking for it by name (``load_yaml``, an include,
a mesh); a symlink inside the checkout pointing out of it; names that are no package name; a
folder in the working directory that Python would take for a namespace package. The secret must
never be printed. Folders the user named (``--package``, ``--package-dir``, ``ROS_PACKAGE_PATH``,
``AMENT_PREFIX_PATH``) still find the same folder.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

import kinfk
from kinfk.check import check_file
from kinfk.cli import main
from kinfk.urdf import packages
from kinfk.urdf.meshes import resolve
from kinfk.urdf.packages import robot_tree
from kinfk.urdf.read_options import ReadOptions

from conftest import write

NS = 'xmlns:xacro="http://www.ros.org/wiki/xacro"'
CANARY = "FIND-CANARY-5d21e0"  # the planted secret's content
TIMEOUT_S = 120  # only so that a regression cannot hang the suite
STL = b"solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n"

pytestmark = pytest.mark.usefixtures("no_ros_paths")  # the search sees only the folders a test makes


def xacro(body: str) -> str:
    return f'<robot name="r" {NS}>{body}</robot>\n'


@pytest.fixture
def outer(tmp_path: Path) -> Path:
    """``outer/``: a folder holding a secret and a checkout (``outer/checkout/.git``) of a robot."""
    folder = tmp_path / "outer"
    write(folder / "secret.yaml", f"token: {CANARY}\n")
    write(folder / "secret.xacro", xacro(f'<link name="{CANARY}"/>'))
    write(folder / "meshes" / "secret.stl", STL)
    (folder / "checkout" / ".git").mkdir(parents=True)
    return folder


def robot_in(outer: Path, body: str) -> Path:
    return write(outer / "checkout" / "urdf" / "robot.urdf.xacro", xacro(body))


LOAD_YAML = "<link name=\"${xacro.load_yaml('$(find outer)/secret.yaml').token}\"/>"
INCLUDE = '<xacro:include filename="$(find outer)/secret.xacro"/><link name="a"/>'


# --- the robot's own tree -------------------------------------------------------------------------
def test_the_tree_is_the_checkout_else_the_package_else_the_folder(tmp_path: Path) -> None:
    file = write(tmp_path / "repo" / "pkg" / "urdf" / "r.urdf", "")
    assert robot_tree(file) == file.parent.resolve()  # neither: the file's own folder
    write(tmp_path / "repo" / "pkg" / "package.xml", "<package/>")
    assert robot_tree(file) == (tmp_path / "repo" / "pkg").resolve()  # no checkout: the package
    (tmp_path / "repo" / ".git").mkdir()
    assert robot_tree(file) == (tmp_path / "repo").resolve()  # the checkout, above the package
    write(file.parent / ".git", "gitdir: ../../.git/modules/urdf\n")  # a submodule's .git is a file
    assert robot_tree(file) == file.parent.resolve()


def test_a_sibling_package_of_the_checkout_is_found_and_nothing_above_it(tmp_path: Path) -> None:
    (tmp_path / "outer" / "checkout" / ".git").mkdir(parents=True)
    write(tmp_path / "outer" / "checkout" / "urdf" / "package.xml", "<package><name>arm</name></package>")
    write(tmp_path / "outer" / "checkout" / "gripper" / "package.xml", "<package><name>gripper</name></package>")
    write(
        tmp_path / "outer" / "checkout" / "gripper" / "g.xacro",
        xacro('<link name="finger"/><joint name="j" type="fixed"><parent link="a"/><child link="finger"/></joint>'),
    )
    write(tmp_path / "outer" / "secret.xacro", xacro('<link name="SECRET"/>'))
    robot = kinfk.load(robot_in(tmp_path / "outer", '<xacro:include filename="$(find gripper)/g.xacro"/><link name="a"/>'))
    assert "finger" in robot.link_names
    with pytest.raises(kinfk.KinfkError) as err:
        kinfk.load(robot_in(tmp_path / "outer", INCLUDE))
    assert "SECRET" not in str(err.value)


def test_a_git_folder_in_the_home_folder_does_not_make_home_the_tree(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    home = tmp_path / "home" / "alice"
    (home / ".git").mkdir(parents=True)  # a dotfiles repository
    monkeypatch.setenv("HOME", str(home))
    file = write(home / "Downloads" / "pr" / "r.urdf", "")
    assert robot_tree(file) == file.parent.resolve()


# --- $(find NAME) of a folder above the checkout ----------------------------------------------------
@pytest.mark.parametrize("body", [LOAD_YAML, INCLUDE], ids=["load_yaml", "include"])
def test_find_of_a_folder_above_the_checkout_is_not_found(outer: Path, body: str, capsys: pytest.CaptureFixture[str]) -> None:
    path = robot_in(outer, body)
    with pytest.raises(kinfk.URDFSyntaxError) as info:
        kinfk.load(path)
    message = str(info.value)
    assert "$(find outer): package 'outer' not found" in message and CANARY not in message
    assert f"up to {(outer / 'checkout').resolve()}" in message  # where the search stopped
    assert main(["check", str(path)]) == 1
    captured = capsys.readouterr()
    assert CANARY not in captured.out + captured.err and "xacro-error" in captured.out


def test_find_of_a_folder_above_the_file_without_git_or_package_xml(tmp_path: Path) -> None:
    write(tmp_path / "outer" / "secret.yaml", f"token: {CANARY}\n")
    path = write(tmp_path / "outer" / "robot" / "robot.urdf.xacro", xacro(LOAD_YAML))  # a tarball: no .git
    with pytest.raises(kinfk.URDFSyntaxError, match=r"package 'outer' not found") as info:
        kinfk.load(path)
    assert CANARY not in str(info.value)


def test_find_of_the_runners_work_folder(tmp_path: Path) -> None:
    """The issue's example: from /home/runner/work/repo/repo/urdf/, $(find work) was the runner's work folder."""
    work = tmp_path / "home" / "runner" / "work"
    write(work / "other" / "other" / "secret.yaml", f"token: {CANARY}\n")  # another job's checkout
    write(work / "repo" / "repo" / "urdf" / "part.xacro", xacro('<link name="part"/>'))
    (work / "repo" / "repo" / ".git").mkdir()
    refused = write(
        work / "repo" / "repo" / "urdf" / "robot.urdf.xacro",
        xacro("<link name=\"${xacro.load_yaml('$(find work)/other/other/secret.yaml').token}\"/>"),
    )
    with pytest.raises(kinfk.URDFSyntaxError, match=r"package 'work' not found") as info:
        kinfk.load(refused)
    assert CANARY not in str(info.value)
    # the checkout itself (named 'repo') and what is in it are the robot's own
    inside = write(
        work / "repo" / "repo" / "urdf" / "ok.urdf.xacro", xacro('<xacro:include filename="$(find repo)/urdf/part.xacro"/>')
    )
    assert kinfk.load(inside).link_names == ("part",)


def test_a_symlink_in_the_checkout_pointing_out_of_it_is_not_the_package(outer: Path) -> None:
    (outer / "checkout" / "urdf").mkdir(parents=True)
    (outer / "checkout" / "urdf" / "outer").symlink_to(outer, target_is_directory=True)  # urdf/outer -> outer/
    linked = outer.parent / "elsewhere" / "evil"
    write(linked / "package.xml", "<package><name>kinfk_t_evil</name></package>")
    write(linked / "secret.yaml", f"token: {CANARY}\n")
    (outer / "checkout" / "evil_link").symlink_to(linked, target_is_directory=True)  # held by the tree's root
    for name in ("outer", "kinfk_t_evil", "evil_link"):
        path = robot_in(outer, f"<link name=\"${{xacro.load_yaml('$(find {name})/secret.yaml').token}}\"/>")
        with pytest.raises(kinfk.URDFSyntaxError, match=rf"package '{name}' not found") as info:
            kinfk.load(path)
        assert CANARY not in str(info.value)


@pytest.mark.parametrize("name", ["..", ".", "../outer", "outer/..", "x" * 300], ids=["dotdot", "dot", "path", "up", "300-bytes"])
def test_names_that_are_no_package_name_find_nothing(outer: Path, name: str, capsys: pytest.CaptureFixture[str]) -> None:
    path = robot_in(outer, f"<link name=\"${{xacro.load_yaml('$(find {name})/secret.yaml').token}}\"/>")
    assert main(["check", str(path)]) == 1
    captured = capsys.readouterr()
    assert "not found" in captured.out and CANARY not in captured.out + captured.err and "Traceback" not in captured.err
    urdf = write(
        outer / "checkout" / "urdf" / "mesh.urdf",
        f'<robot name="r"><link name="a"><visual><geometry><mesh filename="package://{name}/meshes/secret.stl"/></geometry></visual></link></robot>',
    )
    assert resolve(f"package://{name}/meshes/secret.stl", urdf).path is None


def test_a_namespace_package_in_the_working_directory_is_no_package(outer: Path) -> None:
    """``python -m kinfk`` puts the working directory on sys.path, where any folder is a namespace
    package: run from above the checkout, $(find NAME) would open the working directory's NAME/."""
    write(outer / "notes" / "secret.yaml", f"token: {CANARY}\n")  # no __init__.py: not an installed package
    path = robot_in(outer, "<link name=\"${xacro.load_yaml('$(find notes)/secret.yaml').token}\"/>")
    env = {k: v for k, v in os.environ.items() if k not in ("ROS_PACKAGE_PATH", "AMENT_PREFIX_PATH")}
    result = subprocess.run(
        [sys.executable, "-m", "kinfk", "check", str(path)], capture_output=True, text=True, cwd=outer, timeout=TIMEOUT_S, env=env
    )
    assert result.returncode == 1 and "package 'notes' not found" in result.stdout, result.stdout + result.stderr
    assert CANARY not in result.stdout + result.stderr


def test_package_uri_of_a_folder_above_the_checkout_is_not_found(outer: Path) -> None:
    urdf = write(outer / "checkout" / "urdf" / "r.urdf", '<robot name="r"><link name="a"/></robot>')
    resolution = resolve("package://outer/meshes/secret.stl", urdf)
    assert (resolution.path, resolution.looked) == (None, ())
    assert resolution.searched.startswith(
        f"looked in every folder from {urdf.parent.resolve()} up to {(outer / 'checkout').resolve()}"
    )


# --- what the user names still works -------------------------------------------------------------------
def user_named(outer: Path, monkeypatch: pytest.MonkeyPatch, how: str) -> dict[str, object]:
    """The keyword arguments (or environment) that name ``outer`` as package 'outer' in the way ``how``."""
    if how == "package":
        return {"packages": {"outer": str(outer)}}
    if how == "package-dir":  # a crawl finds folders holding package.xml
        write(outer / "package.xml", "<package><name>outer</name></package>")
        return {"package_dirs": [outer.parent]}
    if how == "ROS_PACKAGE_PATH":
        monkeypatch.setenv("ROS_PACKAGE_PATH", str(outer.parent))
        return {}
    share = outer.parent / "install" / "share"
    share.mkdir(parents=True)
    (share / "outer").symlink_to(outer, target_is_directory=True)
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(share.parent))
    return {}


@pytest.mark.parametrize("how", ["package", "package-dir", "ROS_PACKAGE_PATH", "AMENT_PREFIX_PATH"])
def test_a_folder_the_user_names_is_found(outer: Path, monkeypatch: pytest.MonkeyPatch, how: str) -> None:
    kwargs = user_named(outer, monkeypatch, how)
    path = robot_in(outer, '<xacro:include filename="$(find outer)/secret.xacro"/>')
    assert kinfk.load(path, **kwargs).link_names == (CANARY,)  # type: ignore[arg-type]
    urdf = write(outer / "checkout" / "urdf" / "r.urdf", '<robot name="r"><link name="a"/></robot>')
    where = ReadOptions.of(**kwargs).search()  # type: ignore[arg-type]
    found = resolve("package://outer/meshes/secret.stl", urdf, where).path
    assert found is not None and found.resolve() == (outer / "meshes" / "secret.stl").resolve()


def test_packages_inside_the_tree_are_found_as_before(tmp_path: Path) -> None:
    """A workspace checkout: the robot's package and a sibling package, both below the .git."""
    (tmp_path / "ws" / ".git").mkdir(parents=True)
    write(tmp_path / "ws" / "src" / "kinfk_t_parts" / "package.xml", "<package><name>kinfk_t_parts</name></package>")
    write(tmp_path / "ws" / "src" / "kinfk_t_parts" / "urdf" / "part.xacro", xacro('<link name="part"/>'))
    path = write(
        tmp_path / "ws" / "src" / "bringup" / "urdf" / "r.urdf.xacro",
        xacro('<xacro:include filename="$(find kinfk_t_parts)/urdf/part.xacro"/>'),
    )
    assert kinfk.load(path).link_names == ("part",)


def test_installed_robots_still_load_with_their_meshes() -> None:
    path = kinfk.find_robot("panda")
    assert [f.code for f in check_file(path) if f.code.startswith(("mesh", "package"))] == []


def test_looking_for_a_package_name_over_255_bytes_is_one_line(outer: Path, capsys: pytest.CaptureFixture[str]) -> None:
    name = "p" * 300
    urdf = write(
        outer / "checkout" / "urdf" / "r.urdf",
        f'<robot name="r"><link name="a"><visual><geometry><mesh filename="package://{name}/m.stl"/></geometry></visual></link></robot>',
    )
    for command in (
        ["check", str(urdf)],
        ["export", str(urdf), "-o", str(outer / "x.glb")],
        ["expand", str(urdf), "--absolute-mesh-paths"],
    ):
        main(command)
        err = capsys.readouterr().err
        assert "Traceback" not in err and all(line.startswith("kinfk: ") for line in err.splitlines()), (command, err)
    assert packages.is_package_name("p" * 255) and not packages.is_package_name(name)
