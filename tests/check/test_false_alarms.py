"""No false alarms on files other tools read (issue 23, item 4): each case found on real packages,
rebuilt here as a small file of its own.

- ``<robot name="">``: urdfdom 3 (``check_urdf``) and 6 (pinocchio) load it, with an empty name; it
  is not "no name attribute" (that one urdfdom refuses).
- ``<mesh filename="file://meshes/link.stl"/>``: a relative path written as a file URI (``meshes``
  parses as a host). yourdfpy reads it relative to the URDF's folder, and so do check, the viewer,
  export and expand, with a warning that the URI is not well-formed; the confinement of meshes to
  the robot's folders holds for every spelling (``file://../..``, ``file://..%2f``, ``file:///``).
- A package folder inside an ancestor of the same name (``robot_library/acme_arm/acme_arm/``) is
  found for ``package://acme_arm/...`` and ``$(find acme_arm)``, still only inside the robot's tree.
"""

from __future__ import annotations

import os
import shutil
import struct
import subprocess
from pathlib import Path

import pytest

import kinfk
from kinfk.check import check_file
from kinfk.parts.mesh_resolver import ConfinedResolver
from kinfk.urdf import meshes
from kinfk.urdf.expanded import absolute_mesh_paths
from kinfk.urdf.meshes import Folders, resolve
from kinfk.urdf.packages import PackageSearch
from kinfk.view.scene import link_parts

from conftest import CHECK_URDF_3, write

pytestmark = pytest.mark.usefixtures("no_ros_paths")  # the package search sees only the folders a test makes

TRIANGLE = b"\0" * 80 + struct.pack("<I", 1) + struct.pack("<12fH", 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0)  # binary STL


def robot(*uris: str, name: str = "r") -> str:
    """A one-link robot whose visuals name ``uris``, one a line (line 3 onwards)."""
    visuals = "".join(f'    <visual><geometry><mesh filename="{u}"/></geometry></visual>\n' for u in uris)
    return f'<robot name="{name}">\n  <link name="base">\n{visuals}  </link>\n</robot>\n'


def codes(findings: list[kinfk.Finding]) -> list[str]:
    return [f.code for f in findings]


# --- <robot name=""> ------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["", "  "])
def test_an_empty_robot_name_is_a_warning_that_says_it_is_empty(tmp_path: Path, name: str) -> None:
    path = write(tmp_path / "r.urdf", f'<robot name="{name}">\n  <link name="base"/>\n</robot>\n')
    (found,) = check_file(path)
    assert (found.code, found.severity, found.blocking) == ("robot-name-empty", "warning", False)
    assert (found.location.line, found.location.element) == (1, "<robot>")
    assert "empty" in found.message and "no name attribute" not in found.message
    assert kinfk.load(path, strict=True).name == name  # strict refuses errors only: this is none


def test_a_robot_without_a_name_attribute_is_still_an_error(tmp_path: Path) -> None:
    path = write(tmp_path / "r.urdf", '<robot>\n  <link name="base"/>\n</robot>\n')
    (found,) = check_file(path)
    assert (found.code, found.severity) == ("robot-name-missing", "error")


def test_urdfdom_loads_an_empty_name_and_refuses_a_missing_one() -> None:
    """The severities above are urdfdom's: pinocchio (urdfdom 6) and check_urdf (urdfdom 3)."""
    pinocchio = pytest.importorskip("pinocchio")
    model = pinocchio.buildModelFromXML('<robot name=""><link name="base"/></robot>')
    assert model.name == ""
    with pytest.raises(ValueError, match="does not contain a valid URDF model"):
        pinocchio.buildModelFromXML('<robot><link name="base"/></robot>')


@pytest.mark.skipif(shutil.which(CHECK_URDF_3) is None, reason="Debian's check_urdf (liburdfdom-tools) is not installed")
@pytest.mark.parametrize(("attribute", "code"), [(' name=""', 0), ("", 255)])
def test_check_urdf_agrees(tmp_path: Path, attribute: str, code: int) -> None:
    path = write(tmp_path / "r.urdf", f'<robot{attribute}><link name="base"/></robot>\n')
    done = subprocess.run([CHECK_URDF_3, str(path)], capture_output=True, text=True, timeout=60)
    assert done.returncode == code


# --- file://meshes/link.stl ------------------------------------------------------------------------
@pytest.fixture
def checkout(tmp_path: Path) -> Path:
    """A checkout (its ``.git`` makes it the robot's tree) with ``urdf/meshes/link.stl`` and a
    secret beside it, outside the tree."""
    (tmp_path / "checkout" / ".git").mkdir(parents=True)
    write(tmp_path / "checkout" / "urdf" / "meshes" / "link.stl", TRIANGLE)
    write(tmp_path / "etc" / "secret.stl", TRIANGLE)
    return tmp_path / "checkout"


def test_a_relative_file_uri_resolves_beside_the_urdf(checkout: Path) -> None:
    path = write(checkout / "urdf" / "r.urdf", robot("file://meshes/link.stl"))
    resolution = resolve("file://meshes/link.stl", path)
    assert resolution.path == checkout / "urdf" / "meshes" / "link.stl"
    assert not resolution.refused


def test_check_warns_that_the_uri_is_not_well_formed_and_finds_the_mesh(checkout: Path) -> None:
    path = write(checkout / "urdf" / "r.urdf", robot("file://meshes/link.stl"))
    (found,) = check_file(path)
    assert (found.code, found.severity, found.location.line, found.location.element) == (
        "mesh-uri-malformed",
        "warning",
        3,
        "link 'base'",
    )
    assert "'meshes'" in found.message and "meshes/link.stl" in found.hint
    assert codes(list(kinfk.load(path).findings)) == ["mesh-uri-malformed"]  # load says it too: it is the file's text


def test_yourdfpy_resolves_it_to_the_same_file(checkout: Path) -> None:
    yourdfpy = pytest.importorskip("yourdfpy")
    path = write(checkout / "urdf" / "r.urdf", robot("file://meshes/link.stl"))
    model = yourdfpy.URDF.load(str(path), load_meshes=False, build_scene_graph=False)
    assert Path(model._filename_handler(fname="file://meshes/link.stl")) == resolve("file://meshes/link.stl", path).path


def test_many_such_uris_are_one_finding(checkout: Path) -> None:
    uris = [f"file://meshes/link.stl?{i}" for i in range(40)]  # 40 names, one mesh: one cause
    path = write(checkout / "urdf" / "r.urdf", robot(*uris))
    (found,) = check_file(path)
    assert found.code == "mesh-uri-malformed" and "(and 39 more like it, lines 4, 5, 6, 7, 8, ...)" in found.message


def test_well_formed_file_uris_are_not_reported(checkout: Path) -> None:
    mesh = checkout / "urdf" / "meshes" / "link.stl"
    path = write(checkout / "urdf" / "r.urdf", robot(mesh.as_uri(), "file://localhost" + str(mesh)))
    assert check_file(path) == []


def test_the_viewer_draws_it(checkout: Path) -> None:
    path = write(checkout / "urdf" / "r.urdf", robot("file://meshes/link.stl"))
    model = kinfk.load(path).model
    warn: list[str] = []
    assert len(link_parts(model, model.links[0], False, PackageSearch(), warn)) == 1
    assert warn == []


def test_expand_writes_it_as_the_absolute_uri_it_means(checkout: Path) -> None:
    path = write(checkout / "urdf" / "r.urdf", robot("file://meshes/link.stl"))
    rewritten = absolute_mesh_paths(path.read_bytes(), str(path), str(path))
    assert (checkout / "urdf" / "meshes" / "link.stl").as_uri().encode() in rewritten.text
    assert rewritten.count == 1


OUTSIDE = ["file://../../etc/secret.stl", "file://..%2f..%2fetc%2fsecret.stl", "file://%2e%2e/../etc/secret.stl"]


@pytest.mark.parametrize("uri", OUTSIDE)
def test_a_relative_file_uri_out_of_the_tree_is_outside_whether_or_not_it_exists(checkout: Path, uri: str) -> None:
    path = write(checkout / "urdf" / "r.urdf", robot(uri))
    assert (checkout.parent / "etc" / "secret.stl").is_file()  # it resolves to the secret...
    before = [str(f) for f in check_file(path)]
    (checkout.parent / "etc" / "secret.stl").unlink()
    assert [str(f) for f in check_file(path)] == before  # ...and check says the same without it
    assert sorted(f.split(" ")[0] for f in before) == sorted([f"{path}:3:"] * 2)
    assert {f.code for f in check_file(path)} == {"mesh-uri-malformed", "mesh-outside"}
    assert resolve(uri, path).refused


@pytest.mark.parametrize("uri", ["file:///ETC/secret.stl", "file://localhost/ETC/secret.stl", "file://%2fETC%2fsecret.stl"])
def test_an_absolute_file_uri_out_of_the_tree_is_outside(checkout: Path, uri: str) -> None:
    secret = checkout.parent / "etc" / "secret.stl"
    uri = uri.replace("/ETC", str(secret.parent)).replace("%2fETC", str(secret.parent).replace("/", "%2f"))
    path = write(checkout / "urdf" / "r.urdf", robot(uri))
    assert "mesh-outside" in codes(check_file(path))
    model = kinfk.load(path).model
    warn: list[str] = []
    assert link_parts(model, model.links[0], False, PackageSearch(), warn) == []
    assert len(warn) == 1 and "outside the folders kinfk reads meshes from" in warn[0]


def test_a_file_uri_a_mesh_names_in_turn_is_read_relative_to_the_mesh_and_held_to_its_folders(checkout: Path) -> None:
    folder = checkout / "urdf" / "meshes"
    write(folder / "textures" / "a.png", b"png")
    resolver = ConfinedResolver(folder, Folders((checkout.resolve(),)))
    assert resolver.get("file://textures/a.png") == b"png"
    with pytest.raises(FileNotFoundError):
        resolver.get("file://../../../etc/secret.stl")
    with pytest.raises(FileNotFoundError):
        resolver.get("file://..%2f..%2f..%2fetc%2fsecret.stl")


# --- a package inside an ancestor folder of the same name -----------------------------------------
@pytest.fixture
def library(tmp_path: Path) -> Path:
    """``robot_library/`` (a checkout) holding ``acme_arm/urdf/arm.urdf`` and the package's meshes
    in ``acme_arm/acme_arm/meshes/``."""
    (tmp_path / "robot_library" / ".git").mkdir(parents=True)
    write(tmp_path / "robot_library" / "acme_arm" / "acme_arm" / "meshes" / "x.stl", TRIANGLE)
    return tmp_path / "robot_library"


def test_a_package_inside_a_folder_of_its_name_is_found_for_meshes(library: Path) -> None:
    path = write(library / "acme_arm" / "urdf" / "arm.urdf", robot("package://acme_arm/meshes/x.stl"))
    assert resolve("package://acme_arm/meshes/x.stl", path).path == library / "acme_arm" / "acme_arm" / "meshes" / "x.stl"
    assert check_file(path) == []


def test_the_outer_folder_is_still_tried_first(library: Path) -> None:
    write(library / "acme_arm" / "meshes" / "x.stl", TRIANGLE)
    path = write(library / "acme_arm" / "urdf" / "arm.urdf", robot("package://acme_arm/meshes/x.stl"))
    assert resolve("package://acme_arm/meshes/x.stl", path).path == library / "acme_arm" / "meshes" / "x.stl"


def test_an_inner_folder_that_is_a_symlink_out_of_the_tree_is_not_followed(tmp_path: Path) -> None:
    (tmp_path / "robot_library" / ".git").mkdir(parents=True)
    write(tmp_path / "elsewhere" / "meshes" / "x.stl", TRIANGLE)
    outer = tmp_path / "robot_library" / "acme_arm"
    outer.mkdir()
    os.symlink(tmp_path / "elsewhere", outer / "acme_arm")
    path = write(outer / "urdf" / "arm.urdf", robot("package://acme_arm/meshes/x.stl"))
    resolution = resolve("package://acme_arm/meshes/x.stl", path)
    assert resolution.path is None and not any("elsewhere" in p for p in resolution.looked)
    assert codes(check_file(path)) in (["mesh-missing"], ["package-unresolved"])


def manifest(folder: Path, name: str) -> None:
    write(folder / "package.xml", f'<?xml version="1.0"?>\n<package format="3"><name>{name}</name></package>\n')


def found_by_find(library: Path) -> Path:
    """The folder ``$(find acme_arm)`` gives a xacro file in ``acme_arm/urdf/``."""
    pytest.importorskip("xacro")
    from kinfk.urdf.xacro.files import expand

    xacro = write(
        library / "acme_arm" / "urdf" / "arm.urdf.xacro",
        '<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="r">\n'
        '  <link name="base"><visual><geometry><mesh filename="$(find acme_arm)/meshes/x.stl"/></geometry></visual></link>\n'
        "</robot>\n",
    )
    text = expand(str(xacro)).decode()
    start = text.index('filename="') + len('filename="')
    return Path(text[start : text.index('"', start)]).parent.parent


def test_find_gives_the_inner_folder_when_it_alone_holds_the_package_xml(library: Path) -> None:
    manifest(library / "acme_arm" / "acme_arm", "acme_arm")
    assert found_by_find(library) == library / "acme_arm" / "acme_arm"


def test_find_gives_the_outer_folder_when_it_holds_the_package_xml(library: Path) -> None:
    manifest(library / "acme_arm", "acme_arm")
    assert found_by_find(library) == library / "acme_arm"


def test_find_gives_the_outer_folder_when_neither_holds_a_package_xml(library: Path) -> None:
    assert found_by_find(library) == library / "acme_arm"


def test_a_package_xml_of_another_name_does_not_count(library: Path) -> None:
    manifest(library / "acme_arm" / "acme_arm", "acme_arm_meshes")
    assert found_by_find(library) == library / "acme_arm"


def test_find_and_meshes_stay_in_the_tree(library: Path) -> None:
    """The nested folder is looked for only within the robot's tree: above it nothing changes."""
    tree = library / "acme_arm" / "urdf"
    (tree / ".git").mkdir(parents=True)  # the URDF's own folder is now a checkout: acme_arm/ is above it
    path = write(tree / "arm.urdf", robot("package://acme_arm/meshes/x.stl"))
    assert resolve("package://acme_arm/meshes/x.stl", path).path is None
    assert meshes.resolve("package://acme_arm/meshes/x.stl", path).package == "acme_arm"
