"""kinfk.ReadOptions: how a robot file is read, one frozen value checked when it is made, handed
to everything that reads the file, its packages and its meshes (issue 24, item 1)."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pytest

import kinfk
from kinfk.urdf.packages import PackageSearch

from conftest import write

STL = b"solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n"
# a link 0.5 m up a prismatic z joint at q = 0.25: its mesh's vertex (1, 0, 0) sits at (1, 0, 0.75) in the root
ROBOT = """<robot name="r">
  <link name="base"/>
  <link name="tip"><visual><geometry><mesh filename="package://kinfk_ro_pkg/meshes/m.stl"/></geometry></visual></link>
  <joint name="lift" type="prismatic"><parent link="base"/><child link="tip"/>
    <origin xyz="0 0 0.5"/><axis xyz="0 0 1"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>
</robot>
"""


@pytest.fixture
def layout(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> tuple[Path, Path]:
    """A robot in its own checkout and a package folder elsewhere, found only through options."""
    for name in ("ROS_PACKAGE_PATH", "AMENT_PREFIX_PATH"):
        monkeypatch.delenv(name, raising=False)
    (tmp_path / "robot" / ".git").mkdir(parents=True)
    urdf = write(tmp_path / "robot" / "r.urdf", ROBOT)
    write(tmp_path / "ws" / "src" / "pkg" / "package.xml", "<package><name>kinfk_ro_pkg</name></package>")
    write(tmp_path / "ws" / "src" / "pkg" / "meshes" / "m.stl", STL)
    return urdf, tmp_path / "ws" / "src"


def test_the_value_is_frozen_and_its_mappings_read_only(tmp_path: Path) -> None:
    given = {"prefix": "left_"}
    options = kinfk.ReadOptions.of(xacro_args=given, package_dirs=[str(tmp_path)], xacro_env=["ROS_DISTRO"])
    given["prefix"] = "right_"  # the caller's dict is copied, not shared
    assert options.xacro_args == {"prefix": "left_"}
    assert options.package_dirs == (tmp_path,) and options.xacro_env == ("ROS_DISTRO",)
    with pytest.raises(dataclasses.FrozenInstanceError):
        options.trust_xacro = True  # type: ignore[misc]
    with pytest.raises(TypeError):
        options.xacro_args["prefix"] = "x"  # type: ignore[index]
    assert kinfk.ReadOptions() == kinfk.ReadOptions.of()  # the defaults of a plain kinfk.load(path)


@pytest.mark.parametrize(
    ("keyword", "value", "message"),
    [
        ("package_dirs", "src", "package_dirs='src': expected a list of folders, e.g. ['src']"),
        ("mesh_dirs", "meshes", "mesh_dirs='meshes': expected a list of folders, e.g. ['meshes']"),
        ("xacro_env", "ROS_DISTRO", "xacro_env='ROS_DISTRO': expected a list of variable names, e.g. ['ROS_DISTRO']"),
        ("package_dirs", ["no_such_folder"], "--package-dir no_such_folder: not a folder"),
        ("mesh_dirs", ["no_such_folder"], "--mesh-dir no_such_folder: not a folder"),
    ],
)
def test_a_mistake_is_one_error_when_the_value_is_made(
    keyword: str, value: object, message: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    with pytest.raises(kinfk.ArgumentError) as caught:
        kinfk.ReadOptions.of(**{keyword: value})  # type: ignore[arg-type]
    assert str(caught.value).startswith(message) and "\n" not in str(caught.value)


def test_a_package_search_is_no_mapping() -> None:
    """The search does not pose as the ``packages`` mapping to carry its folders along."""
    search = kinfk.ReadOptions.of(packages={"a": "/x"}).search()
    assert isinstance(search, PackageSearch) and not isinstance(search, Mapping)
    assert dict(search.named) == {"a": "/x"}
    assert kinfk.ReadOptions().search() is not kinfk.ReadOptions().search()  # one per read: crawled afresh


def test_the_scene_finds_a_package_through_the_options(layout: tuple[Path, Path]) -> None:
    urdf, src = layout
    robot = kinfk.load(urdf, package_dirs=[src])
    with pytest.warns(UserWarning, match="mesh 'package://kinfk_ro_pkg/meshes/m.stl' not found"):
        assert len(robot.scene([0.25]).geometry) == 0  # without the options: the package is not found
    scene = robot.scene([0.25], options=kinfk.ReadOptions.of(package_dirs=[src]))
    (name,) = scene.graph.nodes_geometry
    T_root_mesh, geometry = scene.graph[name]
    vertices = scene.geometry[geometry].vertices @ T_root_mesh[:3, :3].T + T_root_mesh[:3, 3]
    np.testing.assert_allclose(sorted(map(tuple, vertices)), [(0, 0, 0.75), (0, 1, 0.75), (1, 0, 0.75)], atol=1e-12)


def test_check_and_load_read_the_same_options(layout: tuple[Path, Path]) -> None:
    urdf, src = layout
    assert [f.code for f in kinfk.check_file(urdf)] == ["package-unresolved"]
    assert kinfk.check_file(urdf, package_dirs=[src]) == []
    from kinfk.check.engine import check_path

    assert check_path(urdf, kinfk.ReadOptions.of(package_dirs=[src])) == []
