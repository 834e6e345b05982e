"""kinfk/view/watch.py: which files a robot depends on, and seeing them change on disk."""

from __future__ import annotations

import os
import threading
from pathlib import Path

import pytest

import kinfk
from kinfk.urdf.packages import PackageSearch
from kinfk.urdf.xacro.reads import recording
from kinfk.view import watch as watch_module
from kinfk.view.watch import Watch, robot_files, stamp

HOUR_NS = 3600 * 10**9
TRIANGLE_STL = (
    "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n"
)
MESH_URDF = """<robot name="r">
  <link name="base"><visual><geometry><mesh filename="meshes/base.stl"/></geometry></visual></link>
  <link name="arm">
    <visual><geometry><mesh filename="package://my_pkg/meshes/arm.stl"/></geometry></visual>
    <collision><geometry><mesh filename="meshes/arm_collision.stl"/></geometry></collision>
  </link>
  <joint name="j" type="continuous"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/></joint>
</robot>
"""
TOP_XACRO = """<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:include filename="$(find my_pkg)/urdf/parts.xacro"/>
  <xacro:property name="sizes" value="${xacro.load_yaml('sizes.yaml')}"/>
  <xacro:part name="base" size="${sizes['base']}"/>
</robot>
"""
PARTS_XACRO = """<robot xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:macro name="part" params="name size"><link name="${name}"><visual><geometry><box size="${size} 1 1"/></geometry></visual></link></xacro:macro>
</robot>
"""


def aged(path: Path, text: str, mtime_ns: int | None = None) -> Path:
    """Write ``text`` to ``path`` and date it an hour back (or at ``mtime_ns``), as a file saved
    earlier is: a rewrite within the file system's clock tick then still changes its time."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    when = path.stat().st_mtime_ns - HOUR_NS if mtime_ns is None else mtime_ns
    os.utime(path, ns=(when, when))
    return path


@pytest.fixture
def quick(monkeypatch: pytest.MonkeyPatch) -> None:
    """Poll and settle in milliseconds (the real values are for people saving files)."""
    monkeypatch.setattr(watch_module, "POLL_S", 0.005)
    monkeypatch.setattr(watch_module, "SETTLE_S", 0.005)


def stopped_after(seconds: float) -> threading.Event:
    stop = threading.Event()
    timer = threading.Timer(seconds, stop.set)
    timer.daemon = True
    timer.start()
    return stop


# --- seeing a change -------------------------------------------------------------------------


def test_an_unchanged_file_is_not_a_change(tmp_path: Path) -> None:
    urdf = aged(tmp_path / "r.urdf", MESH_URDF)
    watch = Watch([urdf])
    urdf.read_text()
    assert watch.changed() == []
    assert watch.paths == (urdf,)


def test_a_file_written_again_is_a_change_even_at_the_same_size(tmp_path: Path) -> None:
    urdf = aged(tmp_path / "r.urdf", MESH_URDF)
    watch, before = Watch([urdf]), stamp(urdf)
    with urdf.open("r+") as handle:  # in place: same inode, same size
        handle.write("<")
    after = stamp(urdf)
    assert before is not None and after is not None and after[1:] == before[1:]
    assert watch.changed() == [urdf]


def test_a_file_replaced_by_a_rename_is_a_change(tmp_path: Path) -> None:
    urdf = aged(tmp_path / "r.urdf", MESH_URDF)
    new = aged(tmp_path / ".r.urdf.swp", MESH_URDF, urdf.stat().st_mtime_ns)  # the same text and time: only the inode tells
    watch = Watch([urdf])
    os.replace(new, urdf)
    assert watch.changed() == [urdf]


def test_a_file_deleted_then_created_again_is_a_change(tmp_path: Path) -> None:
    urdf = aged(tmp_path / "r.urdf", MESH_URDF)
    watch = Watch([urdf])
    urdf.unlink()
    assert watch.changed() == [urdf]
    urdf.write_text(MESH_URDF)
    assert watch.changed() == [urdf]


def test_a_missing_file_that_appears_is_a_change(tmp_path: Path) -> None:
    mesh = tmp_path / "meshes" / "base.stl"
    watch = Watch([mesh])
    assert stamp(mesh) is None and watch.changed() == []
    aged(mesh, TRIANGLE_STL)
    assert watch.changed() == [mesh]


def test_wait_reports_one_save_once(tmp_path: Path, quick: None) -> None:
    urdf = aged(tmp_path / "r.urdf", MESH_URDF)
    watch = Watch([urdf])
    urdf.write_text(MESH_URDF + "\n")
    assert watch.wait(stopped_after(5.0))
    assert watch.changed() == []
    assert not watch.wait(stopped_after(0.2))  # nothing more happened: the stop ends it


def test_wait_ends_when_stopped(tmp_path: Path) -> None:
    stop = threading.Event()
    stop.set()
    assert not Watch([aged(tmp_path / "r.urdf", MESH_URDF)]).wait(stop)


def test_a_change_made_while_reloading_is_still_a_change(tmp_path: Path, quick: None) -> None:
    urdf = aged(tmp_path / "r.urdf", MESH_URDF)
    mesh = tmp_path / "meshes" / "base.stl"
    watch = Watch([urdf])
    urdf.write_text(MESH_URDF + "\n")
    assert watch.wait(stopped_after(5.0))
    urdf.write_text(MESH_URDF + "\n\n")  # saved again after the reload read it, before follow()
    watch.follow([urdf, mesh])
    assert watch.changed() == [urdf]
    assert watch.paths == (urdf, mesh)


# --- what is watched -------------------------------------------------------------------------


def test_the_meshes_of_visuals_and_collisions_are_watched(tmp_path: Path) -> None:
    urdf = aged(tmp_path / "urdf" / "r.urdf", MESH_URDF)
    package = tmp_path / "src" / "my_pkg"
    base = aged(tmp_path / "urdf" / "meshes" / "base.stl", TRIANGLE_STL)
    arm = aged(package / "meshes" / "arm.stl", TRIANGLE_STL)
    robot = kinfk.load(urdf)
    files = robot_files(urdf, robot.model, PackageSearch({"my_pkg": str(package)}))
    missing = tmp_path / "urdf" / "meshes" / "arm_collision.stl"  # not there yet: where it is looked for
    assert files == (urdf, base, arm, missing)
    watch = Watch(files)
    aged(missing, TRIANGLE_STL)
    arm.write_text(TRIANGLE_STL * 2)
    assert watch.changed() == [arm, missing]


def test_only_the_robots_files_are_watched_not_their_folders(tmp_path: Path) -> None:
    urdf = aged(tmp_path / "r.urdf", MESH_URDF.replace("package://my_pkg/", ""))
    for k in range(50):
        (tmp_path / f"other_{k}.urdf").write_text("<robot/>")
    files = robot_files(urdf, kinfk.load(urdf).model)
    assert files == (
        urdf,
        tmp_path / "meshes" / "base.stl",
        tmp_path / "meshes" / "arm.stl",
        tmp_path / "meshes" / "arm_collision.stl",
    )


def test_the_files_a_xacro_file_reads_are_watched(tmp_path: Path) -> None:
    top = aged(tmp_path / "my_pkg" / "urdf" / "r.urdf.xacro", TOP_XACRO)
    parts = aged(tmp_path / "my_pkg" / "urdf" / "parts.xacro", PARTS_XACRO)
    sizes = aged(tmp_path / "my_pkg" / "urdf" / "sizes.yaml", "base: 0.5\n")
    packages = {"my_pkg": str(tmp_path / "my_pkg")}
    with recording() as read:
        robot = kinfk.load(top, packages=packages)
    files = robot_files(top, robot.model, PackageSearch(packages), read)
    assert set(files) == {top, parts, sizes} and files[0] == top
    watch = Watch(files)
    sizes.write_text("base: 0.75\n")
    assert watch.changed() == [sizes]


def test_a_missing_include_is_watched(tmp_path: Path) -> None:
    top = aged(tmp_path / "r.urdf.xacro", TOP_XACRO.replace("$(find my_pkg)/urdf/", ""))
    with recording() as read, pytest.raises(kinfk.URDFSyntaxError):
        kinfk.load(top)
    assert tmp_path / "parts.xacro" in robot_files(top, None, None, read)
