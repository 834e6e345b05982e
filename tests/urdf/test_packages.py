"""kinfk.urdf.packages: packages found by package.xml name and by folder name, ROS_PACKAGE_PATH and
``package_dirs`` crawled as rospack crawls, and "not found" messages that say where kinfk looked.

Every workspace is built in ``tmp_path`` (never with a package.xml directly in it: the search above a
file looks one folder down from every folder above it, which for ``tmp_path`` holds the other
tests' folders); ROS_PACKAGE_PATH and AMENT_PREFIX_PATH are cleared for each test.
"""

from __future__ import annotations

import json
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
from kinfk.urdf.packages import MAX_DEPTH, PackageSearch, crawl, manifest_name
from kinfk.urdf.read_options import ReadOptions

from conftest import REPO, ROBOTS, one_line, write

MESH = "meshes/m.stl"
STL = b"solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n"
CLONE_FOLDER = "Kinfk_T_ROS2_Description"  # a clone whose folder is not its package's name
CLONE = "kinfk_t_description"  # ... which package.xml gives
NESTED = "kinfk_t_nested"  # src/group/NESTED: below a folder that is no package
XACRO_PART = '<robot xmlns:xacro="http://www.ros.org/wiki/xacro"><xacro:property name="base" value="base"/></robot>\n'


pytestmark = pytest.mark.usefixtures("no_ros_paths")  # the search sees only the folders a test makes


def manifest(name: str) -> str:
    return f'<?xml version="1.0"?>\n<package format="3">\n  <name>{name}</name>\n  <version>1.0.0</version>\n</package>\n'


def package(folder: Path, name: str | None = None) -> Path:
    """A package at ``folder``: package.xml naming ``name`` (default: the folder's name), MESH in it."""
    write(folder / "package.xml", manifest(name or folder.name))
    write(folder / MESH, STL)
    return folder


def urdf(path: Path, *uris: str) -> Path:
    """A URDF at ``path`` with one link whose visuals are the meshes ``uris``."""
    visuals = "".join(f'<visual><geometry><mesh filename="{uri}"/></geometry></visual>' for uri in uris)
    return write(path, f'<robot name="r"><link name="a">{visuals}</link></robot>\n')


@pytest.fixture
def src(tmp_path: Path) -> Path:
    """A workspace's src/: a clone named unlike its package, a package below a plain folder, and
    what a crawl must skip: an ignored folder of each kind, a hidden folder, a package inside a
    package, and a symlink back to src itself."""
    root = tmp_path / "ws" / "src"
    package(root / CLONE_FOLDER, CLONE)
    package(root / "group" / NESTED)
    for marker in packages.IGNORE_MARKERS:
        package(root / f"ignored_{marker.lower()}" / f"kinfk_t_{marker.lower()}")
        write(root / f"ignored_{marker.lower()}" / marker, "")
    package(root / ".hidden" / "kinfk_t_hidden")
    package(root / CLONE_FOLDER / "test" / "kinfk_t_inner")  # below a package: not a package of its own
    (root / "loop").symlink_to(root, target_is_directory=True)
    return root


def found_names(root: Path) -> list[str]:
    return [name for p in crawl(root).packages for name in p.names]


# --- the crawl ---------------------------------------------------------------------------------------
def test_crawl_finds_packages_by_package_xml_and_folder_name_and_skips_what_rospack_skips(src: Path) -> None:
    result = crawl(src)
    assert result.complete
    assert [(p.path, p.name) for p in result.packages] == [(src / CLONE_FOLDER, CLONE), (src / "group" / NESTED, NESTED)]
    assert found_names(src) == [CLONE, CLONE_FOLDER, NESTED]  # the symlink loop adds nothing


def test_crawl_of_a_package_is_the_package(src: Path) -> None:
    assert [p.path for p in crawl(src / CLONE_FOLDER).packages] == [src / CLONE_FOLDER]


def test_crawl_goes_max_depth_folders_down(tmp_path: Path) -> None:
    root = tmp_path / "deep"
    at_limit = package(root.joinpath(*[f"d{k}" for k in range(MAX_DEPTH - 1)], "kinfk_t_at_limit"))
    package(root.joinpath(*[f"d{k}" for k in range(MAX_DEPTH)], "kinfk_t_too_deep"))
    assert [p.path for p in crawl(root).packages] == [at_limit]


def test_crawl_stops_after_max_folders_and_says_so(src: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(packages, "MAX_FOLDERS", 2)
    result = crawl(src)
    assert not result.complete
    assert "stopped after 2 folders" in str(result)


@pytest.mark.parametrize(
    "text",
    [
        '<?xml version="1.0"?>\n<!DOCTYPE package [<!ENTITY n "kinfk_t_entity">]>\n<package><name>&n;</name></package>\n',
        "<package><name>../../etc</name></package>",
        "<package><name></name></package>",
        "<robot><name>kinfk_t_not_a_package</name></robot>",
        "<package><name>unclosed</package>",
        f"<package><name>kinfk_t_big</name><description>{'x' * packages.MAX_MANIFEST_BYTES}</description></package>",
    ],
    ids=["doctype-entity", "path", "empty", "not-package", "not-xml", "too-large"],
)
def test_an_unreadable_package_xml_names_nothing_and_its_folder_still_does(tmp_path: Path, text: str) -> None:
    folder = tmp_path / "ws" / "kinfk_t_folder"
    write(folder / "package.xml", text)
    assert manifest_name(folder / "package.xml") is None
    assert found_names(folder.parent) == ["kinfk_t_folder"]


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs here")
def test_a_package_xml_that_is_a_fifo_is_not_opened(tmp_path: Path) -> None:
    folder = tmp_path / "ws" / "kinfk_t_fifo"
    folder.mkdir(parents=True)
    os.mkfifo(folder / "package.xml")  # open() would block for ever
    assert found_names(folder.parent) == ["kinfk_t_fifo"]


# --- package:// through the crawl and the package.xml name --------------------------------------------
@pytest.mark.parametrize("name", [CLONE, CLONE_FOLDER, NESTED])
def test_ros_package_path_entries_are_crawled(src: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, name: str) -> None:
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(src))
    robot = urdf(tmp_path / "robot" / "r.urdf")
    resolution = resolve(f"package://{name}/{MESH}", robot)
    assert resolution.path is not None and resolution.path.parent.parent.name in (CLONE_FOLDER, NESTED)


@pytest.mark.parametrize("name", ["kinfk_t_colcon_ignore", "kinfk_t_hidden", "kinfk_t_inner"])
def test_skipped_packages_do_not_resolve(src: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, name: str) -> None:
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(src))
    assert resolve(f"package://{name}/{MESH}", urdf(tmp_path / "robot" / "r.urdf")).path is None


def test_package_dirs_are_crawled_like_ros_package_path(src: Path, tmp_path: Path) -> None:
    robot = urdf(tmp_path / "robot" / "r.urdf")
    assert resolve(f"package://{CLONE}/{MESH}", robot).path is None
    resolution = resolve(f"package://{CLONE}/{MESH}", robot, PackageSearch(None, [src]))
    assert resolution.path == src / CLONE_FOLDER / MESH


def test_a_clone_above_the_urdf_is_found_by_its_package_xml_name(src: Path) -> None:
    robot = urdf(src / CLONE_FOLDER / "urdf" / "r.urdf")
    assert resolve(f"package://{CLONE}/{MESH}", robot).path == src / CLONE_FOLDER / MESH


def test_a_clone_next_to_the_urdfs_package_is_found_by_its_package_xml_name(src: Path) -> None:
    (src.parent / ".git").mkdir()  # a workspace checkout: its packages are the robot's tree (class 2 of issue 22)
    robot = urdf(src / "my_robot_bringup" / "urdf" / "r.urdf")  # the clone is a sibling of the URDF's package
    assert resolve(f"package://{CLONE}/{MESH}", robot).path == src / CLONE_FOLDER / MESH


def test_a_package_dir_comes_after_the_package_option(src: Path, tmp_path: Path) -> None:
    option = package(tmp_path / "option" / CLONE)
    search = PackageSearch({CLONE: str(option)}, [src])
    assert resolve(f"package://{CLONE}/{MESH}", urdf(tmp_path / "robot" / "r.urdf"), search).path == option / MESH


# --- the public entry points ------------------------------------------------------------------------
def test_check_file_and_the_cli_take_package_dirs(src: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    robot = urdf(tmp_path / "robot" / "r.urdf", f"package://{CLONE}/{MESH}", f"package://{NESTED}/{MESH}")
    assert [f.code for f in check_file(robot)] == ["package-unresolved", "package-unresolved"]
    assert check_file(robot, package_dirs=[src]) == []
    assert main(["check", "--json", "--package-dir", str(src), str(robot)]) == 0
    assert json.loads(capsys.readouterr().out) == []


def test_check_of_stdin_takes_package_dirs(src: Path, tmp_path: Path) -> None:
    text = urdf(tmp_path / "robot" / "r.urdf", f"package://{CLONE}/{MESH}").read_text()
    command = [sys.executable, "-m", "kinfk", "check", "--json", "-", "--package-dir", str(src)]
    result = subprocess.run(command, input=text, capture_output=True, text=True, cwd=REPO, timeout=60)
    assert (result.returncode, json.loads(result.stdout)) == (0, []), result.stderr


def test_xacro_find_through_package_dirs(src: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    write(src / CLONE_FOLDER / "urdf" / "part.xacro", XACRO_PART)
    top = write(
        tmp_path / "robot" / "r.urdf.xacro",
        '<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro">'
        f'<xacro:include filename="$(find {CLONE})/urdf/part.xacro"/><link name="${{base}}"/></robot>\n',
    )
    with pytest.raises(
        kinfk.URDFSyntaxError, match=rf"\$\(find {CLONE}\): package '{CLONE}' not found \(looked in every folder from"
    ):
        kinfk.load(top)
    assert kinfk.load(top, package_dirs=[src]).link_names == ("base",)
    assert kinfk.load(top, package_dirs=[str(src)]).link_names == ("base",)  # str and Path alike
    assert main(["tree", str(top), "--package-dir", str(src)]) == 0
    assert "base" in capsys.readouterr().out


def test_a_package_dir_that_is_no_folder_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    missing = tmp_path / "no_such_folder"
    with pytest.raises(kinfk.ArgumentError, match="no_such_folder: not a folder"):
        kinfk.load(ROBOTS / "planar_2r.urdf", package_dirs=[missing])
    with pytest.raises(kinfk.ArgumentError, match="expected a list of folders"):
        kinfk.load(ROBOTS / "planar_2r.urdf", package_dirs=str(tmp_path))  # type: ignore[arg-type]
    assert main(["tree", str(ROBOTS / "planar_2r.urdf"), "--package-dir", str(missing)]) == 2
    assert one_line(capsys.readouterr().err)


def test_the_viewer_takes_package_dirs(src: Path, tmp_path: Path) -> None:
    from kinfk.view import Viewer

    robot = kinfk.load(urdf(tmp_path / "robot" / "r.urdf", f"package://{CLONE}/{MESH}"))
    with pytest.raises(kinfk.ArgumentError, match="not a folder"):
        Viewer(robot, options=ReadOptions.of(package_dirs=[tmp_path / "no_such_folder"]))
    with Viewer(robot, options=ReadOptions.of(package_dirs=[src])) as viewer:
        viewer.draw()
        assert viewer.warnings == []
    with Viewer(robot) as viewer:
        viewer.draw()
        (warning,) = viewer.warnings
        assert f"no folder of package '{CLONE}'; looked in every folder from" in warning


def test_each_call_crawls_again(src: Path, tmp_path: Path) -> None:
    robot = urdf(tmp_path / "robot" / "r.urdf", f"package://kinfk_t_later/{MESH}")
    assert [f.code for f in check_file(robot, package_dirs=[src])] == ["package-unresolved"]
    package(src / "kinfk_t_later")
    assert check_file(robot, package_dirs=[src]) == []


# --- where it looked --------------------------------------------------------------------------------
def test_not_found_says_where_it_looked(src: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    others = [tmp_path / f"other{k}" for k in range(5)]
    for folder in others:
        folder.mkdir()
    monkeypatch.setenv("ROS_PACKAGE_PATH", os.pathsep.join(map(str, others)))
    robot = urdf(tmp_path / "robot" / "r.urdf", f"package://kinfk_t_descriptio/{MESH}")
    (finding,) = check_file(robot, package_dirs=[src])
    message = finding.message
    assert (
        f"package 'kinfk_t_descriptio' not found (looked in {src} [2 packages], every folder from {robot.parent} up to"
        f" {robot.parent}, " in message  # up to the robot's tree (issue 22): no .git or package.xml, its own folder
    )
    assert f"{others[0]} [0 packages]" in message and str(others[-1]) not in message
    assert "and 4 more; AMENT_PREFIX_PATH is not set; did you mean 'kinfk_t_description'?)" in message
    assert "--package-dir" in finding.hint


def test_robot_names_come_from_the_crawl(src: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    arm = urdf(src / CLONE_FOLDER / "urdf" / "kinfk_t_arm.urdf")
    assert main(["robots", "kinfk_t_arm", "--package-dir", str(src)]) == 0
    assert capsys.readouterr().out.split() == [f"{CLONE}/kinfk_t_arm", str(arm)]
    for name in ("kinfk_t_arm", f"{CLONE}/kinfk_t_arm", f"{CLONE_FOLDER}/kinfk_t_arm"):  # package.xml name, folder name
        assert kinfk.find_robot(name, package_dirs=[src]) == arm
    with pytest.raises(kinfk.UnknownNameError):
        kinfk.find_robot("kinfk_t_arm")
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(src))
    assert kinfk.find_robot("kinfk_t_arm") == arm
    assert main(["info", "kinfk_t_arm"]) == 0
    assert main(["info", "kinfk_t_ram", "--package-dir", str(src)]) == 2
    err = capsys.readouterr().err
    assert one_line(err) and "did you mean 'kinfk_t_arm'" in err and f"(looked in {src} [2 packages]" in err
