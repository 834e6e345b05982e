"""kinfk.urdf.meshes: ``package://``, ``file://`` and relative mesh names through every documented source,
and :func:`kinfk.urdf.meshes.sniff` held to what trimesh itself loads.

Every package layout is built in ``tmp_path``; ROS_PACKAGE_PATH and AMENT_PREFIX_PATH are cleared
for each test, so the machine's own environment cannot decide a result.
"""

from __future__ import annotations

import os
import pathlib
import subprocess
import sys

import pytest
import trimesh
from lxml import etree

from kinfk.urdf.meshes import MESH_FORMATS, Resolution, resolve, sniff
from kinfk.urdf.packages import PackageSearch

from conftest import REPO, erd_share, erd_urdfs

PKG = "kinfk_test_description"  # a package name nothing on the machine provides
MESH = "meshes/m.stl"  # the path of the mesh inside the package
URI = f"package://{PKG}/{MESH}"
MISSING_PKG = "kinfk_test_no_such_package"
ERD = "example-robot-data"
PANDA_URDF = "robots/panda_description/urdf/panda.urdf"
PANDA_MESH = "robots/panda_description/meshes/collision/link0.stl"  # named by panda.urdf (checked below)
MIN_ERD_MESHES = 300  # example-robot-data's URDFs name several hundred distinct mesh files
ASCII_STL = b"solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n"


pytestmark = pytest.mark.usefixtures("no_ros_paths")  # the search sees only the folders a test makes


def put(path: pathlib.Path, data: bytes = ASCII_STL) -> pathlib.Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(data)
    return path


def urdf_at(path: pathlib.Path) -> pathlib.Path:
    """A URDF file at ``path`` (resolve() only uses where it is, but make it a real file)."""
    return put(path, b'<robot name="r"><link name="a"/></robot>\n')


def package(root: pathlib.Path) -> pathlib.Path:
    """Package folder ``root`` holding MESH; returns ``root``."""
    put(root / MESH)
    return root


def found(resolution: Resolution, expected: pathlib.Path) -> None:
    assert resolution.path is not None, resolution
    assert resolution.path.resolve() == expected.resolve()
    assert resolution.package == PKG


# --- package:// through each documented source --------------------------------------------------
def test_package_option(tmp_path: pathlib.Path) -> None:
    pkg = package(tmp_path / "somewhere" / "checkout")  # not named PKG: only the option can find it
    robot = urdf_at(tmp_path / "robot" / "r.urdf")
    found(resolve(URI, robot, PackageSearch({PKG: str(pkg)})), pkg / MESH)


def test_folder_named_like_the_package_above_the_urdf(tmp_path: pathlib.Path) -> None:
    pkg = package(tmp_path / PKG)
    put(pkg / "package.xml", b"<package/>")  # the robot's tree (issue 22): the search goes no higher
    robot = urdf_at(tmp_path / PKG / "urdf" / "r.urdf")
    found(resolve(URI, robot), pkg / MESH)


def test_folder_holding_the_package_above_the_urdf(tmp_path: pathlib.Path) -> None:
    pkg = package(tmp_path / "ws" / "src" / PKG)
    (tmp_path / "ws" / ".git").mkdir()  # a workspace checkout: the robot's tree (issue 22)
    robot = urdf_at(tmp_path / "ws" / "src" / "other_description" / "urdf" / "r.urdf")
    found(resolve(URI, robot), pkg / MESH)


@pytest.mark.parametrize("entry_is_package", [False, True], ids=["entry/NAME", "entry-named-NAME"])
def test_ros_package_path(tmp_path: pathlib.Path, monkeypatch: pytest.MonkeyPatch, entry_is_package: bool) -> None:
    pkg = package(tmp_path / "ros" / "src" / PKG)
    entry = pkg if entry_is_package else pkg.parent
    empty = tmp_path / "empty_entry"
    empty.mkdir()
    monkeypatch.setenv("ROS_PACKAGE_PATH", os.pathsep.join([str(empty), str(entry)]))
    robot = urdf_at(tmp_path / "robot" / "r.urdf")
    found(resolve(URI, robot), pkg / MESH)


def test_ament_prefix_path(tmp_path: pathlib.Path, monkeypatch: pytest.MonkeyPatch) -> None:
    pkg = package(tmp_path / "install" / "share" / PKG)
    other = tmp_path / "other_install"
    (other / "share").mkdir(parents=True)
    monkeypatch.setenv("AMENT_PREFIX_PATH", os.pathsep.join([str(other), str(tmp_path / "install")]))
    robot = urdf_at(tmp_path / "robot" / "r.urdf")
    found(resolve(URI, robot), pkg / MESH)


def test_installed_example_robot_data(tmp_path: pathlib.Path) -> None:
    uri = f"package://{ERD}/{PANDA_MESH}"
    assert uri in (erd_share() / ERD / PANDA_URDF).read_text()  # a name the real robot uses
    robot = urdf_at(tmp_path / "r.urdf")
    assert not robot.resolve().is_relative_to(erd_share().resolve())  # found as installed, not as a folder above
    resolution = resolve(uri, robot)
    assert resolution.path is not None, resolution
    assert resolution.path.resolve() == (erd_share() / ERD / PANDA_MESH).resolve()
    assert resolution.package == ERD


def test_importable_python_package(tmp_path: pathlib.Path, monkeypatch: pytest.MonkeyPatch) -> None:
    pkg = package(tmp_path / "site" / PKG)
    put(pkg / "__init__.py", b"")
    monkeypatch.syspath_prepend(str(tmp_path / "site"))  # also invalidates importlib's caches
    robot = urdf_at(tmp_path / "robot" / "r.urdf")
    found(resolve(URI, robot), pkg / MESH)


def test_package_option_wins_over_ros_package_path(tmp_path: pathlib.Path, monkeypatch: pytest.MonkeyPatch) -> None:
    option = package(tmp_path / "option" / PKG)
    ros = package(tmp_path / "ros" / PKG)
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(ros.parent))
    robot = urdf_at(tmp_path / "robot" / "r.urdf")
    found(resolve(URI, robot, PackageSearch({PKG: str(option)})), option / MESH)
    found(resolve(URI, robot), ros / MESH)  # and ROS_PACKAGE_PATH alone does find its copy


def test_folder_above_the_urdf_wins_over_ros_package_path(tmp_path: pathlib.Path, monkeypatch: pytest.MonkeyPatch) -> None:
    above = package(tmp_path / "ws" / PKG)
    put(above / "package.xml", b"<package/>")  # the robot's tree (issue 22)
    ros = package(tmp_path / "ros" / PKG)
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(ros.parent))
    robot = urdf_at(above / "urdf" / "r.urdf")
    found(resolve(URI, robot), above / MESH)


def test_package_without_the_file_lists_every_candidate(tmp_path: pathlib.Path, monkeypatch: pytest.MonkeyPatch) -> None:
    option = tmp_path / "option" / PKG
    ros = tmp_path / "ros" / PKG
    option.mkdir(parents=True)
    ros.mkdir(parents=True)
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(ros.parent))
    robot = urdf_at(tmp_path / "robot" / "r.urdf")
    resolution = resolve(URI, robot, PackageSearch({PKG: str(option)}))
    assert resolution.path is None
    assert resolution.package == PKG
    assert [pathlib.Path(p) for p in resolution.looked] == [option / MESH, ros / MESH]


def test_package_that_exists_nowhere(tmp_path: pathlib.Path) -> None:
    robot = urdf_at(tmp_path / "robot" / "r.urdf")
    resolution = resolve(f"package://{MISSING_PKG}/{MESH}", robot, PackageSearch({PKG: str(tmp_path)}))
    uri = f"package://{MISSING_PKG}/{MESH}"
    assert (resolution.uri, resolution.path, resolution.looked, resolution.package) == (uri, None, (), MISSING_PKG)
    # where it looked: from the URDF's folder up, and that the package paths are not set (tests/urdf/test_packages.py)
    assert resolution.searched.startswith(f"looked in every folder from {robot.parent} up"), resolution.searched
    assert resolution.searched.endswith("; ROS_PACKAGE_PATH and AMENT_PREFIX_PATH are not set")


def test_an_extra_slash_names_the_next_segment_and_an_empty_name_matches_nothing(tmp_path: pathlib.Path) -> None:
    # example-robot-data's talos_full_v2_box writes package:///example-robot-data/...; pinocchio
    # reads the first segment after the slashes as the package, and so does kinfk.
    mesh = put(tmp_path / PKG / MESH)
    (tmp_path / ".git").mkdir()  # PKG is in the robot's tree (issue 22)
    robot = urdf_at(tmp_path / "urdf" / "r.urdf")
    assert resolve(f"package:///{PKG}/{MESH}", robot).path == mesh == resolve(f"package://{PKG}/{MESH}", robot).path
    assert resolve("package:///", robot).path is None
    assert resolve("package://", robot) == Resolution("package://", None, (), "")


def test_package_named_like_a_module_without_spec_does_not_crash(tmp_path: pathlib.Path) -> None:
    robot = urdf_at(tmp_path / "r.urdf")
    code = f"from kinfk.urdf.meshes import resolve; print(resolve('package://__main__/{MESH}', {str(robot)!r}).path)"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO, timeout=60)
    assert (result.returncode, result.stdout, result.stderr) == (0, "None\n", "")


# --- file:// URIs, absolute and relative paths --------------------------------------------------
def test_file_uri_with_escaped_spaces(tmp_path: pathlib.Path) -> None:
    mesh = put(tmp_path / "my meshes" / "arm link.stl")
    (tmp_path / ".git").mkdir()  # inside the robot's tree; outside it is refused (test_mesh_confinement.py)
    uri = mesh.as_uri()
    assert "%20" in uri and uri.startswith("file:///")
    resolution = resolve(uri, urdf_at(tmp_path / "robot" / "r.urdf"))
    assert resolution.path == mesh
    assert resolution.package is None


def test_absolute_path(tmp_path: pathlib.Path) -> None:
    mesh = put(tmp_path / "my meshes" / "m.stl")
    (tmp_path / ".git").mkdir()  # inside the robot's tree; outside it is refused (test_mesh_confinement.py)
    assert resolve(str(mesh), urdf_at(tmp_path / "robot" / "r.urdf")).path == mesh


@pytest.mark.parametrize("relative", ["m.stl", "./sub/m.stl", "../meshes/m.stl"])
def test_relative_path_is_relative_to_the_urdf_not_the_working_directory(
    tmp_path: pathlib.Path, monkeypatch: pytest.MonkeyPatch, relative: str
) -> None:
    robot = urdf_at(tmp_path / "robot" / "urdf" / "r.urdf")
    (tmp_path / "robot" / ".git").mkdir()  # ../meshes is in the robot's tree (issue 22)
    mesh = put(robot.parent / relative)
    cwd = tmp_path / "decoy" / "urdf"
    decoy = put(cwd / relative)  # the same relative name from the working directory
    monkeypatch.chdir(cwd)
    resolution = resolve(relative, robot)
    assert resolution.path is not None and resolution.path.resolve() == mesh.resolve()
    mesh.unlink()
    resolution = resolve(relative, robot)
    assert resolution.path is None  # only the decoy exists now
    assert [pathlib.Path(p).resolve() for p in resolution.looked] == [mesh.resolve()]
    assert decoy.exists()


# --- sniff() agrees with trimesh ----------------------------------------------------------------
def trimesh_loads(path: pathlib.Path) -> bool:
    """Whether trimesh reads ``path`` into non-empty geometry."""
    try:
        geometry = trimesh.load(path)
    except Exception:  # trimesh fails with ValueError, IndexError, AttributeError, ... depending on the format
        return False
    return not geometry.is_empty


def export_box(folder: pathlib.Path, name: str, file_type: str) -> pathlib.Path:
    """trimesh's unit box written as ``folder/name`` in ``file_type``; skips if trimesh lacks the exporter."""
    try:
        data = trimesh.creation.box().export(file_type=file_type)
    except (ImportError, NotImplementedError, ValueError) as err:
        pytest.skip(f"trimesh cannot export {file_type} here: {err}")
    path = folder / name
    if isinstance(data, dict):  # glTF: a JSON file plus its buffers
        for part, content in data.items():
            put(folder / part, content)
        put(path, data["model.gltf"])
    else:
        put(path, data if isinstance(data, bytes) else data.encode())
    return path


GOOD = [
    ("box.stl", "stl"),  # binary
    ("ascii.stl", "stl_ascii"),
    ("BOX.STL", "stl"),  # upper-case extension
    ("box.dae", "dae"),
    ("box.obj", "obj"),
    ("box.ply", "ply"),
    ("box.off", "off"),
    ("box.glb", "glb"),
    ("model.gltf", "gltf"),
    ("box.3mf", "3mf"),
]


def test_mesh_formats_are_formats_trimesh_loads() -> None:
    assert set(MESH_FORMATS) <= set(trimesh.available_formats())


def test_every_mesh_format_has_a_good_file_case() -> None:
    assert {pathlib.Path(name).suffix.lower().lstrip(".") for name, _ in GOOD} == set(MESH_FORMATS)


@pytest.mark.parametrize(("name", "file_type"), GOOD, ids=[name for name, _ in GOOD])
def test_sniff_accepts_what_trimesh_loads(tmp_path: pathlib.Path, name: str, file_type: str) -> None:
    path = export_box(tmp_path, name, file_type)
    assert sniff(path) is None
    assert trimesh_loads(path)


def test_sniff_accepts_binary_stl_whose_header_says_solid(tmp_path: pathlib.Path) -> None:
    # Some CAD exporters start the 80-byte header of a *binary* STL with "solid".
    binary = export_box(tmp_path, "box.stl", "stl").read_bytes()
    path = put(tmp_path / "cad.stl", b"solid exported by CAD".ljust(80) + binary[80:])
    assert sniff(path) is None
    assert trimesh_loads(path)


def _binary_stl() -> bytes:
    return trimesh.creation.box().export(file_type="stl")


BAD = {
    "empty.stl": lambda: b"",
    "garbage.stl": lambda: bytes(range(256)) * 4,
    "truncated.stl": lambda: _binary_stl()[:-25],
    "padded.stl": lambda: _binary_stl() + b"\0" * 10,
    "text.glb": lambda: b"this is not a GLB file\n",
    "model.fbx": lambda: b"Kaydara FBX Binary  \0\x1a\0",
    "part.step": lambda: b"ISO-10303-21;\nHEADER;\nENDSEC;\nDATA;\nENDSEC;\nEND-ISO-10303-21;\n",
    "binary.obj": lambda: b"\0\x01\x02\x03 not text",
    "text.ply": lambda: b"not a ply header\n",
    "text.off": lambda: b"hello\n",
    "text.dae": lambda: b'<?xml version="1.0"?>\n<nothing/>\n',
    "text.gltf": lambda: b"not json\n",
    "text.3mf": lambda: b"not a zip archive\n",
}


@pytest.mark.parametrize("name", list(BAD))
def test_sniff_rejects_what_trimesh_cannot_load(tmp_path: pathlib.Path, name: str) -> None:
    path = put(tmp_path / name, BAD[name]())
    reason = sniff(path)
    assert isinstance(reason, str) and reason
    # trimesh raises for most of these and returns an empty Scene for bad STL/OBJ; for .step it
    # needs the optional cascadio package and raises without it (with it, this stub has no solid).
    assert not trimesh_loads(path)


# sniff reads only the first bytes, so it passes these; trimesh reads them as empty geometry.
# Documented disagreements: kinfk's verdict is asserted, trimesh's is not.
HEAD_ONLY = {
    "no-facets.stl": b"solid empty\nendsolid empty\n",
    "zero-triangles.stl": b"\0" * 80 + b"\0\0\0\0",
    "words.obj": b"hello world\n",
}


@pytest.mark.parametrize("name", list(HEAD_ONLY))
def test_sniff_does_not_parse_the_whole_mesh(tmp_path: pathlib.Path, name: str) -> None:
    assert sniff(put(tmp_path / name, HEAD_ONLY[name])) is None


def test_sniff_rejects_truncated_binary_stl_with_solid_header(tmp_path: pathlib.Path) -> None:
    binary = _binary_stl()
    path = put(tmp_path / "cad.stl", (b"solid exported by CAD".ljust(80) + binary[80:])[:-25])
    assert not trimesh_loads(path)
    assert sniff(path) is not None


def test_sniff_accepts_dae_after_a_long_preamble(tmp_path: pathlib.Path) -> None:
    dae = trimesh.creation.box().export(file_type="dae")  # starts with <COLLADA, no XML declaration
    assert dae.startswith(b"<COLLADA")
    path = put(tmp_path / "long.dae", b'<?xml version="1.0"?>\n<!-- ' + b"x" * 5000 + b" -->\n" + dae)
    assert trimesh_loads(path)
    assert sniff(path) is None


def test_sniff_accepts_ply_with_byte_order_mark(tmp_path: pathlib.Path) -> None:
    path = put(tmp_path / "bom.ply", b"\xef\xbb\xbf" + trimesh.creation.box().export(file_type="ply"))
    assert trimesh_loads(path)
    assert sniff(path) is None


def test_every_installed_example_robot_data_mesh_is_accepted() -> None:
    verdicts: dict[pathlib.Path, str | None] = {}
    rejected = []
    for urdf in erd_urdfs():
        for mesh in etree.parse(str(urdf)).getroot().iter("mesh"):
            resolution = resolve(mesh.get("filename", ""), urdf)
            if resolution.path is None:  # e.g. romeo_laas_small's file:///usr/Romeo/... meshes
                continue
            if resolution.path not in verdicts:
                verdicts[resolution.path] = sniff(resolution.path)
            if verdicts[resolution.path] is not None:
                rejected.append((urdf.name, mesh.get("filename"), verdicts[resolution.path]))
    assert rejected == []
    assert len(verdicts) >= MIN_ERD_MESHES
