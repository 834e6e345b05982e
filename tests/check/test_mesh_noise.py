"""Less mesh noise (issue 23, item 5): ``mesh-format`` findings of one reason are one finding with a
count, as ``mesh-missing`` ones of one folder are (one real file gave 644), and a mesh that is a Git
LFS pointer (the clone was made without ``git lfs``) says so, in check and in the viewer.
"""

from __future__ import annotations

from pathlib import Path

import pytest

import kinfk
from kinfk.check import check_file
from kinfk.parts.mesh_files import load_mesh
from kinfk.urdf.packages import PackageSearch
from kinfk.view.scene import link_parts

from conftest import write

pytestmark = pytest.mark.usefixtures("no_ros_paths")

# What git writes in place of a file tracked by LFS when the clone did not fetch it.
LFS_POINTER = (
    b"version https://git-lfs.github.com/spec/v1\n"
    b"oid sha256:4d7a214614ab2935c943f9e0ff69d22eadbb8f32b1258daaa5e2ca24d17e2393\n"
    b"size 684\n"
)
LFS_WORDS = "a Git LFS pointer, not the mesh: run `git lfs pull`"


def robot(*uris: str) -> str:
    """A one-link robot whose visuals name ``uris``, one a line (line 3 onwards)."""
    visuals = "".join(f'    <visual><geometry><mesh filename="{u}"/></geometry></visual>\n' for u in uris)
    return f'<robot name="r">\n  <link name="base">\n{visuals}  </link>\n</robot>\n'


@pytest.fixture
def tree(tmp_path: Path) -> Path:
    (tmp_path / ".git").mkdir()  # the robot's tree
    return tmp_path


def test_mesh_format_findings_of_one_reason_are_one_finding(tree: Path) -> None:
    uris = [f"meshes/part{i}.stl" for i in range(30)]
    for uri in uris:
        write(tree / uri, b"not an stl at all, neither ascii nor binary")
    path = write(tree / "r.urdf", robot(*uris))
    (found,) = check_file(path)
    assert (found.code, found.location.line) == ("mesh-format", 3)
    assert "(and 29 more like it, lines 4, 5, 6, 7, 8, ...)" in found.message


def test_mesh_format_findings_of_different_reasons_stay_apart(tree: Path) -> None:
    write(tree / "a.stl", b"not an stl")
    write(tree / "b.stl", b"not an stl either")
    write(tree / "c.ply", b"not a ply")
    write(tree / "d.fbx", b"fbx")
    path = write(tree / "r.urdf", robot("a.stl", "b.stl", "c.ply", "d.fbx"))
    found = check_file(path)
    assert [(f.code, f.location.line) for f in found] == [("mesh-format", 3), ("mesh-format", 5), ("mesh-format", 6)]
    assert "(and 1 more like it, lines 4)" in found[0].message
    assert "more like it" not in found[1].message + found[2].message


@pytest.mark.parametrize("name", ["link.stl", "link.dae", "link.obj", "link.STL"])
def test_check_says_a_mesh_is_a_git_lfs_pointer(tree: Path, name: str) -> None:
    write(tree / "meshes" / name, LFS_POINTER)
    path = write(tree / "r.urdf", robot(f"meshes/{name}"))
    (found,) = check_file(path)
    assert found.code == "mesh-format" and LFS_WORDS in found.message


def test_the_pointers_of_a_clone_are_one_finding(tree: Path) -> None:
    uris = [f"meshes/part{i}.{('stl', 'dae')[i % 2]}" for i in range(20)]
    for uri in uris:
        write(tree / uri, LFS_POINTER)
    path = write(tree / "r.urdf", robot(*uris))
    (found,) = check_file(path)
    assert LFS_WORDS in found.message and "(and 19 more like it" in found.message


def test_the_viewer_says_a_mesh_is_a_git_lfs_pointer(tree: Path) -> None:
    mesh = write(tree / "meshes" / "link.obj", LFS_POINTER)  # an OBJ pointer is text trimesh would read as nothing
    assert load_mesh(mesh, (1.0, 1.0, 1.0)) == LFS_WORDS
    path = write(tree / "r.urdf", robot("meshes/link.obj"))
    model = kinfk.load(path).model
    warn: list[str] = []
    assert link_parts(model, model.links[0], False, PackageSearch(), warn) == []
    (line,) = warn
    assert line.startswith(f"{path}:3: link 'base': mesh ") and LFS_WORDS in line
