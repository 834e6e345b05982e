"""``kinfk expand`` (kinfk.cli.expand, kinfk.urdf.expanded): the URDF kinfk reads after xacro, which
pinocchio then loads to the same poses, with mesh names made absolute ``file://`` URIs on request,
the xacro sandbox and its folder limits still applied."""

from __future__ import annotations

import dataclasses
import importlib.metadata
import os
import urllib.parse
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from lxml import etree

import kinfk
from kinfk.cli import main
from kinfk.urdf import meshes
from kinfk.urdf.read_options import ReadOptions
from kinfk.urdf.reader import read_robot_file

from conftest import ORACLE_TOL, REPO, SEED, one_line, pinocchio_poses, run_cli

XACRO_DIR = REPO / "tests" / "xacro"
PACKAGE = "kinfk_arm_description"
ARM = XACRO_DIR / PACKAGE / "urdf" / "arm.urdf.xacro"
TOOL_STL = XACRO_DIR / PACKAGE / "meshes" / "tool.stl"
LEFT = ("prefix:=left_",)
N_CONFIGS = 25
PACKAGE_ENV = ("ROS_PACKAGE_PATH", "AMENT_PREFIX_PATH")


@pytest.fixture(autouse=True)
def no_package_paths(monkeypatch: pytest.MonkeyPatch) -> None:
    """Only the folder above the file, the options and installed packages find a package."""
    for name in PACKAGE_ENV:
        monkeypatch.delenv(name, raising=False)


def same(a: Any, b: Any) -> bool:
    """Field by field equality of model values (numpy arrays compared exactly)."""
    if dataclasses.is_dataclass(a) and not isinstance(a, type):
        return type(a) is type(b) and all(same(getattr(a, f.name), getattr(b, f.name)) for f in dataclasses.fields(a))
    if isinstance(a, np.ndarray):
        return isinstance(b, np.ndarray) and a.shape == b.shape and bool(np.array_equal(a, b))
    if isinstance(a, (tuple, list)):
        return isinstance(b, (tuple, list)) and len(a) == len(b) and all(same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    return bool(a == b)


def assert_same_model(robot: kinfk.Robot, reference: kinfk.Robot) -> None:
    assert robot.joint_names == reference.joint_names and robot.link_names == reference.link_names
    assert same(robot.model.joints, reference.model.joints)  # C_i (origin), axes, limits, mimic, lines
    assert same(robot.model.links, reference.model.links)
    assert same(robot.model.materials, reference.model.materials)


def expand(*args: str | os.PathLike[str]) -> int:
    return main(["expand", *map(str, args)])


def configurations(robot: kinfk.Robot) -> np.ndarray:
    lower, upper = robot.limits
    return np.random.default_rng(SEED).uniform(np.maximum(lower, -np.pi), np.minimum(upper, np.pi), size=(N_CONFIGS, robot.dof))


def mesh_names(path: Path) -> list[str]:
    root = etree.parse(str(path)).getroot()
    return [el.get("filename") for el in root.iter("mesh", "texture")]


def installed_xacro_robots() -> list[Path]:
    """The .xacro files of installed description packages that kinfk loads (macro libraries, with no
    robot of their own, are not)."""
    share = Path(str(importlib.metadata.distribution("example-robot-data").locate_file("cmeel.prefix/share")))
    loadable = []
    for path in sorted(share.rglob("*.xacro")):
        try:
            kinfk.load(path)
        except kinfk.KinfkError:
            continue
        loadable.append(path)
    return loadable


# --- the output is the text kinfk reads ------------------------------------------------------------
@pytest.mark.parametrize("xacro_args", [(), LEFT], ids=["defaults", "prefix"])
def test_output_is_the_text_kinfk_reads(xacro_args: tuple[str, ...], tmp_path: Path) -> None:
    out = tmp_path / "arm.urdf"
    assert expand(ARM, *xacro_args, "-o", out) == 0
    expected = read_robot_file(ARM, ReadOptions.of(xacro_args=dict(a.split(":=") for a in xacro_args))).data
    assert out.read_bytes() == expected
    assert b"<!--" in expected and b"xacro:" not in expected  # xacro's comments kept, its markup gone
    assert_same_model(kinfk.load(out), kinfk.load(ARM, xacro_args=dict(a.split(":=") for a in xacro_args)))


@pytest.mark.parametrize("xacro_args", [(), LEFT], ids=["defaults", "prefix"])
@pytest.mark.parametrize("absolute", [False, True], ids=["as-written", "absolute"])
def test_pinocchio_poses_equal_kinfk_on_the_xacro(xacro_args: tuple[str, ...], absolute: bool, tmp_path: Path) -> None:
    out = tmp_path / "arm.urdf"
    assert expand(ARM, *xacro_args, "-o", out, *(["--absolute-mesh-paths"] if absolute else [])) == 0
    robot = kinfk.load(ARM, xacro_args=dict(a.split(":=") for a in xacro_args))
    qs = configurations(robot)
    expected = robot.fk(qs)
    for k, poses in enumerate(pinocchio_poses(out, robot.joint_names, robot.link_names, qs)):
        for link, T in poses.items():
            np.testing.assert_allclose(T, expected[link][k], rtol=0, atol=ORACLE_TOL, err_msg=link)


def test_a_urdf_is_copied_byte_for_byte(tmp_path: Path) -> None:
    source = XACRO_DIR / "arm_expanded_by_hand.urdf"
    out = tmp_path / "copy.urdf"
    assert expand(source, "-o", out) == 0
    assert out.read_bytes() == source.read_bytes()


@pytest.mark.parametrize("absolute", [False, True], ids=["copy", "absolute-mesh-paths"])
@pytest.mark.parametrize(
    "text",
    [
        b'<?xml version="1.0"?>\n<!DOCTYPE robot SYSTEM "file:///etc/passwd">\n<robot name="r"><link name="a"/></robot>\n',
        b'<robot name="r"><link name="a"/>\n',
    ],
    ids=["doctype", "not-xml"],
)
def test_a_urdf_kinfk_cannot_read_is_refused_not_copied(
    text: bytes, absolute: bool, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    source, out = tmp_path / "r.urdf", tmp_path / "out.urdf"
    source.write_bytes(text)
    assert expand(source, "-o", out, *(["--absolute-mesh-paths"] if absolute else [])) == 1
    err = capsys.readouterr().err
    assert one_line(err) and f"{source}:" in err
    assert not out.exists() and list(tmp_path.iterdir()) == [source]  # nothing written, no partial file


@pytest.mark.parametrize("to", [[], ["-o", "-"]], ids=["no-o", "dash"])
def test_stdout(to: list[str], capsysbinary: pytest.CaptureFixture[bytes]) -> None:
    assert expand(ARM, *to) == 0
    assert capsysbinary.readouterr().out == read_robot_file(ARM).data


@pytest.mark.skipif(not installed_xacro_robots(), reason="no installed description package has a xacro robot kinfk loads")
def test_an_installed_xacro_description(tmp_path: Path) -> None:
    path = installed_xacro_robots()[0]
    out = tmp_path / "installed.urdf"
    assert expand(path, "--absolute-mesh-paths", "-o", out) == 0
    robot = kinfk.load(path)
    qs = configurations(robot)
    expected = robot.fk(qs)
    for k, poses in enumerate(pinocchio_poses(out, robot.joint_names, robot.link_names, qs)):
        for link, T in poses.items():
            np.testing.assert_allclose(T, expected[link][k], rtol=0, atol=ORACLE_TOL, err_msg=link)


# --- --absolute-mesh-paths -------------------------------------------------------------------------
def test_absolute_mesh_paths_are_existing_files_pinocchio_finds(tmp_path: Path) -> None:
    out = tmp_path / "arm.urdf"
    assert expand(ARM, "--absolute-mesh-paths", "-o", out) == 0
    names = mesh_names(out)
    assert names and all(n.startswith("file:///") for n in names)
    assert [Path(urllib.parse.unquote(urllib.parse.urlparse(n).path)) for n in names] == [TOOL_STL.resolve()]
    pin = pytest.importorskip("pinocchio")
    model = pin.buildModelFromUrdf(str(out))
    geometry = pin.buildGeomFromUrdf(model, str(out), pin.GeometryType.VISUAL)  # no package_dirs
    paths = [g.meshPath for g in geometry.geometryObjects if g.meshPath not in ("BOX", "CYLINDER", "SPHERE", "")]
    assert [Path(p).resolve() for p in paths] == [TOOL_STL.resolve()]


def test_absolute_paths_change_only_the_names(tmp_path: Path) -> None:
    out = tmp_path / "arm.urdf"
    assert expand(ARM, "--absolute-mesh-paths", "-o", out) == 0
    read = read_robot_file(ARM)
    expanded, label = read.data, read.label
    before, after = expanded.decode().splitlines(), out.read_text().splitlines()
    changed = [k for k, (a, b) in enumerate(zip(before, after, strict=True)) if a != b]
    assert len(changed) == 1 and "package://" in before[changed[0]] and TOOL_STL.resolve().as_uri() in after[changed[0]]
    robot, reference = kinfk.load(out), kinfk.load(ARM)
    assert same(robot.model.joints, reference.model.joints)
    # OUT's meshes are outside OUT's own tree: read with the folder they are in named (issue 22)
    access = ReadOptions.of(mesh_dirs=[TOOL_STL.parent]).mesh_access
    for mine, theirs in zip(robot.model.links, reference.model.links, strict=True):
        for a, b in zip([*mine.visuals, *mine.collisions], [*theirs.visuals, *theirs.collisions], strict=True):
            if b.geometry.filename is not None:
                assert (
                    meshes.resolve(a.geometry.filename, out, access=access).path
                    == meshes.resolve(b.geometry.filename, label).path
                )


SMALL = """<?xml version="1.0"?>
<!-- <mesh filename="in/a/comment.stl"/> is no element -->
<robot name="r">
  <material name="skin"><texture filename='tex/skin.png'/></material>
  <link name="a">
    <visual>
      <geometry>
        <mesh
            scale="1 1 1"
            filename="meshes/a.stl"/>
      </geometry>
    </visual>
    <collision><geometry><mesh filename="{collision}"/></geometry></collision>
  </link>
  <gazebo><mesh filename="gazebo/own.dae"/></gazebo>
</robot>
"""


def small_robot(tmp_path: Path, collision: str = "meshes/a.stl") -> Path:
    folder = tmp_path / "robot"
    (folder / "meshes").mkdir(parents=True)
    (folder / "tex").mkdir()
    (folder / "meshes" / "a.stl").write_bytes(TOOL_STL.read_bytes())
    (folder / "tex" / "skin.png").write_bytes(b"\x89PNG")
    path = folder / "r.urdf"
    path.write_text(SMALL.format(collision=collision))
    return path


def test_relative_names_become_absolute_and_nothing_else_changes(tmp_path: Path) -> None:
    path = small_robot(tmp_path)
    out = tmp_path / "out.urdf"
    assert expand(path, "--absolute-mesh-paths", "-o", out) == 0
    mesh = (path.parent / "meshes" / "a.stl").resolve().as_uri()
    texture = (path.parent / "tex" / "skin.png").resolve().as_uri()
    text = path.read_text()
    expected = text.replace('"meshes/a.stl"', f'"{mesh}"').replace(
        "'tex/skin.png'", f"'{texture}'"
    )  # the comment and the <gazebo> mesh stay as written
    assert out.read_text() == expected
    assert "in/a/comment.stl" in expected and '"gazebo/own.dae"' in expected


def test_absolute_names_are_left_as_written(tmp_path: Path) -> None:
    absolute = str((tmp_path / "robot" / "meshes" / "a.stl").resolve())
    path = small_robot(tmp_path, collision=absolute)
    out = tmp_path / "out.urdf"
    assert expand(path, "--absolute-mesh-paths", "-o", out) == 0
    assert f'<mesh filename="{absolute}"/>' in out.read_text()


# --- refused: names that cannot be resolved, or outside the folders --------------------------------
def test_a_package_found_nowhere_is_exit_1_naming_line_and_element(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = small_robot(tmp_path, collision="package://no_such_pkg/a.stl")
    out = tmp_path / "out.urdf"
    assert expand(path, "--absolute-mesh-paths", "-o", out) == 1
    err = capsys.readouterr().err
    assert one_line(err)
    assert f"{path}:13: link 'a': <collision> <mesh>: 'package://no_such_pkg/a.stl': package 'no_such_pkg' not found" in err
    assert not out.exists() and os.listdir(tmp_path) == ["robot"]  # nothing written, no partial file


def test_a_missing_file_is_exit_1(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = small_robot(tmp_path, collision="meshes/none.stl")
    assert expand(path, "--absolute-mesh-paths") == 1
    captured = capsys.readouterr()
    assert one_line(captured.err) and "'meshes/none.stl': file not found" in captured.err and captured.out == ""


def test_a_name_outside_the_folders_is_refused_and_trust_lifts_it(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "outside.stl").write_bytes(TOOL_STL.read_bytes())
    path = small_robot(tmp_path, collision="../outside.stl")
    out = tmp_path / "out.urdf"
    assert expand(path, "--absolute-mesh-paths", "-o", out) == 1
    err = capsys.readouterr().err
    assert one_line(err) and f"{path}:13: link 'a': <collision> <mesh>: '../outside.stl': outside the folders" in err
    assert "--trust-meshes" in err and not out.exists()  # the mesh rule of check and view (issue 22), not xacro's
    assert expand(path, "--absolute-mesh-paths", "--trust-meshes", "-o", out) == 0
    assert (tmp_path / "outside.stl").resolve().as_uri() in out.read_text()


def test_package_dot_dot_out_of_the_package_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "secret.stl").write_bytes(TOOL_STL.read_bytes())
    path = small_robot(tmp_path, collision="package://pkg/../../secret.stl")
    (tmp_path / "elsewhere" / "pkg").mkdir(parents=True)
    assert expand(path, "--absolute-mesh-paths", "--package", f"pkg={tmp_path / 'elsewhere' / 'pkg'}") == 1
    assert "outside" in capsys.readouterr().err


def test_hidden_folders_are_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = small_robot(tmp_path, collision=".hidden/a.stl")
    (path.parent / ".hidden").mkdir()
    (path.parent / ".hidden" / "a.stl").write_bytes(TOOL_STL.read_bytes())
    assert expand(path, "--absolute-mesh-paths") == 1
    assert "hidden" in capsys.readouterr().err


def test_keep_unresolved_warns_and_leaves_the_name(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = small_robot(tmp_path, collision="package://no_such_pkg/a.stl")
    out = tmp_path / "out.urdf"
    assert expand(path, "--absolute-mesh-paths", "--keep-unresolved", "-o", out) == 0
    err = capsys.readouterr().err
    assert err.startswith("kinfk: warning: ") and err.count("\n") == 1 and "left as written" in err
    text = out.read_text()
    assert '"package://no_such_pkg/a.stl"' in text and (path.parent / "meshes" / "a.stl").resolve().as_uri() in text


# --- the sandbox, and errors -----------------------------------------------------------------------
ENV_XACRO = """<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <link name="$(env HOME)"/>
</robot>
"""
OUTSIDE_XACRO = """<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:include filename="../outside.xacro"/>
  <link name="a"/>
</robot>
"""


@pytest.mark.parametrize("text", [ENV_XACRO, OUTSIDE_XACRO], ids=["env", "include-outside"])
def test_the_sandbox_refuses_as_load_refuses(text: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "outside.xacro").write_text('<robot xmlns:xacro="http://www.ros.org/wiki/xacro"><link name="b"/></robot>')
    path = tmp_path / "robot" / "r.urdf.xacro"
    path.parent.mkdir()
    path.write_text(text)
    with pytest.raises(kinfk.URDFSyntaxError) as refusal:
        kinfk.load(path)
    out = tmp_path / "robot" / "out.urdf"
    assert expand(path, "-o", out) == 1
    err = capsys.readouterr().err
    assert one_line(err) and err == f"kinfk: {refusal.value}\n" and "refused" in err
    assert sorted(os.listdir(path.parent)) == ["r.urdf.xacro"]


@pytest.mark.parametrize(
    ("args", "code", "needle"),
    [
        (["no/such.urdf.xacro"], 2, "no such file"),
        ([str(ARM), "--keep-unresolved"], 2, "only with --absolute-mesh-paths"),
        ([str(ARM), "nope:=1"], 2, "declares no"),
        ([str(XACRO_DIR / "broken.urdf.xacro")], 1, "nope"),
        ([str(ARM), "-o", "/no/such/folder/out.urdf"], 2, "no such folder"),
        ([str(ARM), "-o", "/dev/full"], 3, "cannot write"),
    ],
    ids=["missing", "keep-alone", "xacro-arg", "broken-xacro", "no-folder", "disk-full"],
)
def test_errors_are_one_line_with_their_exit_code(
    args: list[str], code: int, needle: str, capsys: pytest.CaptureFixture[str]
) -> None:
    if args[-1] == "/dev/full" and not os.path.exists("/dev/full"):
        pytest.skip("no /dev/full here")
    assert expand(*args) == code
    err = capsys.readouterr().err
    assert one_line(err) and needle in err, err


def test_through_a_subprocess(tmp_path: Path) -> None:
    out = tmp_path / "arm.urdf"
    result = run_cli("expand", str(ARM), *LEFT, "--absolute-mesh-paths", "-o", str(out))
    assert result.returncode == 0 and result.stderr == "" and result.stdout == ""
    assert mesh_names(out) == [TOOL_STL.resolve().as_uri()]
    assert kinfk.load(out).link_names == kinfk.load(ARM, xacro_args={"prefix": "left_"}).link_names
    failed = run_cli("expand", str(ARM), "--keep-unresolved")
    assert failed.returncode == 2 and one_line(failed.stderr) and failed.stdout == ""
