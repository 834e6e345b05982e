"""Mesh files are read only from the robot's own folders (issue 22, class 3), and looking for one
that cannot be looked at is a finding or a warning, not a traceback (class 8).

Written as an attacker would: a pull request's robot in ``checkout/urdf/`` (``checkout/.git``
makes ``checkout`` its tree) names a secret planted outside it, ``outside/secret.stl``, in every
spelling (absolute, ``file://``, ``../..``, ``package://pkg/../..``, a symlink in the tree pointing
out of it), and names it in turn from a mesh in the tree (a glTF buffer, an OBJ's ``.mtl``, a DAE's
texture). ``kinfk check`` must print the same bytes whether the secret exists or not; the GLB of
``kinfk export`` and the page of ``kinfk view --html`` must not hold the secret's triangle (its
float32 corners, looked for in the bytes, with ``--trust-meshes`` as the control that finds them).
``--mesh-dir`` and ``--trust-meshes`` give the old reading back.
"""

from __future__ import annotations

import base64
import json
import os
import re
import struct
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import mesh_writers as w
import numpy as np
import pytest

import kinfk
from kinfk.check import check_file
from kinfk.cli import main
from kinfk.urdf import meshes
from kinfk.urdf.meshes import resolve
from kinfk.urdf.read_options import ReadOptions

SECRET_XYZ = (1234.5, 2345.25, 3456.125)  # the secret triangle's first corner: exact in float32
SECRET_RGB = (0.123, 0.456, 0.789)  # the secret .mtl's Kd
TIMEOUT_S = 120  # a bound on a subprocess that would otherwise wait for ever on a FIFO


pytestmark = pytest.mark.usefixtures("no_ros_paths")  # the search sees only the folders a test makes


def secret_triangles() -> np.ndarray:
    corner = np.array(SECRET_XYZ)
    return np.array([[corner, corner + np.array([1, 0, 0]), corner + np.array([0, 1, 0])]])


def stl(path: Path, triangles: np.ndarray) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    return w.stl_ascii(path, triangles)


def signature() -> bytes:
    """The secret's first corner as float32 bytes: what a GLB holding the secret's geometry holds."""
    return struct.pack("<3f", *SECRET_XYZ)


def page_signature() -> bytes:
    """The same corner as a page holds it: msgpack float64s, the offset of the mesh's quantized
    positions (kinfk.view.mesh_geometry), which for this triangle is its lowest corner."""
    return b"".join(b"\xcb" + struct.pack(">d", c) for c in SECRET_XYZ)


def urdf(path: Path, *meshes_named: str) -> Path:
    """A robot with a box on its base (so that there is always something to draw) and one link per mesh."""
    links = "".join(
        f'<link name="m{k}"><visual><geometry><mesh filename="{name}"/></geometry></visual></link>'
        f'<joint name="j{k}" type="fixed"><parent link="base"/><child link="m{k}"/></joint>'
        for k, name in enumerate(meshes_named)
    )
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(
        f'<robot name="r"><link name="base"><visual><geometry><box size="1 1 1"/></geometry></visual></link>{links}</robot>\n'
    )
    return path


@pytest.fixture
def layout(tmp_path: Path) -> Path:
    """``tmp/checkout/`` (a .git, a package 'pkg', a symlink urdf/link.stl out of the tree) and
    ``tmp/outside/secret.stl``, the planted secret."""
    (tmp_path / "checkout" / ".git").mkdir(parents=True)
    (tmp_path / "checkout" / "pkg").mkdir()
    (tmp_path / "checkout" / "urdf").mkdir()
    (tmp_path / "outside").mkdir()
    stl(tmp_path / "outside" / "secret.stl", secret_triangles())
    (tmp_path / "checkout" / "urdf" / "link.stl").symlink_to(tmp_path / "outside" / "secret.stl")
    return tmp_path


def spellings(root: Path) -> dict[str, str]:
    secret = root / "outside" / "secret.stl"
    return {
        "absolute": str(secret),
        "file-uri": secret.as_uri(),
        "dot-dot": "../../outside/secret.stl",
        "package-dot-dot": "package://pkg/../../outside/secret.stl",
        "symlink": "link.stl",
    }


KINDS = list(spellings(Path("/x")))


def captured(capsys: pytest.CaptureFixture[str], argv: list[str]) -> tuple[int, str, str]:
    code = main(argv)
    out = capsys.readouterr()
    return code, out.out, out.err


# --- check: the same bytes whether the secret exists or not --------------------------------------
@pytest.mark.parametrize("kind", KINDS)
def test_check_says_the_same_whether_the_outside_file_exists(layout: Path, kind: str, capsys: pytest.CaptureFixture[str]) -> None:
    robot = urdf(layout / "checkout" / "urdf" / "robot.urdf", spellings(layout)[kind])
    for fmt in ("text", "json", "github", "sarif"):
        present = captured(capsys, ["check", "--format", fmt, str(robot)])
        (layout / "outside" / "secret.stl").rename(layout / "outside" / "gone.stl")
        absent = captured(capsys, ["check", "--format", fmt, str(robot)])
        (layout / "outside" / "gone.stl").rename(layout / "outside" / "secret.stl")
        assert present == absent, fmt
    (found,) = check_file(robot)
    assert (found.code, found.severity, found.location.line, found.location.element) == (
        "mesh-outside",
        "warning",
        1,
        "link 'm0'",
    )
    assert found.message == f"mesh '{spellings(layout)[kind]}' is outside the folders kinfk reads meshes from"
    assert str(layout / "outside") not in found.hint and "--trust-meshes" in found.hint


def test_an_absolute_system_file_reads_like_a_missing_one(layout: Path) -> None:
    (passwd,) = check_file(urdf(layout / "checkout" / "urdf" / "a.urdf", "/etc/passwd"))
    (nowhere,) = check_file(urdf(layout / "checkout" / "urdf" / "b.urdf", "/etc/kinfk-no-such-file"))
    assert passwd.code == nowhere.code == "mesh-outside"
    assert passwd.message.replace("/etc/passwd", "X") == nowhere.message.replace("/etc/kinfk-no-such-file", "X")
    assert passwd.hint == nowhere.hint


def test_the_outside_meshes_of_one_folder_are_one_finding(layout: Path) -> None:
    """romeo_laas_small names 20 meshes in /usr/Romeo/...: one finding that counts them, as for missing ones."""
    names = [f"/usr/kinfk-robot/meshes/part{k}.stl" for k in range(20)] + ["/opt/other.stl"]
    first, other = check_file(urdf(layout / "checkout" / "urdf" / "robot.urdf", *names))
    assert (first.code, other.code) == ("mesh-outside", "mesh-outside")
    assert first.message.startswith(f"mesh '{names[0]}' is outside") and "(and 19 more like it" in first.message


@pytest.mark.parametrize("kind", KINDS)
def test_mesh_dir_and_trust_meshes_read_it_again(layout: Path, kind: str) -> None:
    robot = urdf(layout / "checkout" / "urdf" / "robot.urdf", spellings(layout)[kind])
    assert check_file(robot, trust_meshes=True) == []
    assert check_file(robot, mesh_dirs=[layout / "outside"]) == []
    assert main(["check", "--mesh-dir", str(layout / "outside"), str(robot)]) == 0
    assert main(["check", "--trust-meshes", str(robot)]) == 0


def test_inside_the_tree_meshes_are_read_as_before(layout: Path) -> None:
    stl(layout / "checkout" / "meshes" / "part.stl", w.cube_triangles())
    (layout / "checkout" / "pkg" / "package.xml").write_text("<package><name>pkg</name></package>")
    stl(layout / "checkout" / "pkg" / "meshes" / "part.stl", w.cube_triangles())
    part = layout / "checkout" / "meshes" / "part.stl"
    names = ["../meshes/part.stl", str(part), part.as_uri(), "package://pkg/meshes/part.stl", "package://pkg/../meshes/part.stl"]
    assert check_file(urdf(layout / "checkout" / "urdf" / "robot.urdf", *names)) == []


def test_a_hidden_file_in_the_tree_is_refused(layout: Path) -> None:
    stl(layout / "checkout" / ".git" / "config.stl", w.cube_triangles())  # .git/config holds CI's token
    (found,) = check_file(urdf(layout / "checkout" / "urdf" / "robot.urdf", "../.git/config.stl"))
    assert found.code == "mesh-outside"


def test_a_missing_file_inside_the_tree_is_still_mesh_missing(layout: Path) -> None:
    (found,) = check_file(urdf(layout / "checkout" / "urdf" / "robot.urdf", "../meshes/none.stl"))
    assert found.code == "mesh-missing"


def test_refused_before_anything_looks_at_it(layout: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Not a stat, an open or a listing of the outside folder: the verdict cannot depend on it."""
    outside = str(layout / "outside")
    touched: list[str] = []
    for name in ("stat", "open", "scandir", "access"):
        real = getattr(os, name)

        def spy(path: object = ".", *args: object, _real: object = real, **kwargs: object) -> object:
            if isinstance(path, (str, os.PathLike)) and os.fspath(path).startswith(outside):
                touched.append(os.fspath(path))
            return _real(path, *args, **kwargs)  # type: ignore[operator]

        monkeypatch.setattr(os, name, spy)
    names = [v for k, v in spellings(layout).items() if k != "symlink"]  # a symlink's target is read to resolve it
    findings = check_file(urdf(layout / "checkout" / "urdf" / "robot.urdf", *names))
    assert [f.code for f in findings] == ["mesh-outside"] * len(names) and touched == []


# --- export and view --html: the secret's bytes are not in the output ----------------------------
def outputs(layout: Path, robot: Path, *options: str) -> tuple[bytes, bytes]:
    """The GLB ``kinfk export`` writes and the geometry ``kinfk view --html`` embeds (every base64
    payload of the page, decoded), with ``options``."""
    glb, page = layout / "x.glb", layout / "x.html"
    assert main(["export", str(robot), "-o", str(glb), *options]) == 0
    assert main(["view", str(robot), "--html", str(page), *options]) == 0
    payloads = re.findall(r"base64,([A-Za-z0-9+/=]+)", page.read_text())
    return glb.read_bytes(), b"".join(base64.b64decode(p) for p in payloads)


@pytest.mark.parametrize("kind", KINDS)
def test_export_and_view_html_do_not_copy_an_outside_mesh(layout: Path, kind: str, capsys: pytest.CaptureFixture[str]) -> None:
    robot = urdf(layout / "checkout" / "urdf" / "robot.urdf", spellings(layout)[kind])
    glb, page = outputs(layout, robot)
    assert signature() not in glb and page_signature() not in page
    err = capsys.readouterr().err
    assert err.count("is outside the folders kinfk reads meshes from") == 2 and "Traceback" not in err  # export, view
    for option in ("--trust-meshes", f"--mesh-dir={layout / 'outside'}"):  # the control: then it is copied
        glb, page = outputs(layout, robot, option)
        assert signature() in glb and page_signature() in page, option


def test_the_python_api_takes_mesh_dirs_and_trust_meshes(layout: Path) -> None:
    from kinfk.parts.export import posed_scene

    robot = kinfk.load(urdf(layout / "checkout" / "urdf" / "robot.urdf", spellings(layout)["absolute"]))
    warn: list[str] = []
    assert len(posed_scene(robot, [], warn=warn).geometry) == 1 and len(warn) == 1
    assert len(posed_scene(robot, [], options=ReadOptions.of(trust_meshes=True)).geometry) == 2
    assert len(posed_scene(robot, [], options=ReadOptions.of(mesh_dirs=[layout / "outside"])).geometry) == 2
    with pytest.raises(kinfk.ArgumentError, match="not a folder"):
        posed_scene(robot, [], options=ReadOptions.of(mesh_dirs=[layout / "nowhere"]))
    with pytest.raises(kinfk.ArgumentError, match="expected a list of folders"):
        ReadOptions.of(mesh_dirs=str(layout))


def test_a_mesh_dir_that_is_no_folder_is_usage(layout: Path, capsys: pytest.CaptureFixture[str]) -> None:
    robot = urdf(layout / "checkout" / "urdf" / "robot.urdf")
    for command in (["check"], ["export", "-o", str(layout / "x.glb")], ["expand"]):
        assert main([*command, str(robot), "--mesh-dir", str(layout / "nowhere")]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "--mesh-dir" in err and "not a folder" in err, err


# --- what a mesh names in turn ---------------------------------------------------------------------
def gltf(path: Path, buffer_uri: str, triangles: np.ndarray) -> Path:
    """A glTF of ``triangles`` (n, 3, 3) whose one buffer is the file ``buffer_uri`` (not written here)."""
    n = len(triangles) * 3
    document = {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "buffers": [{"uri": buffer_uri, "byteLength": 12 * n}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 12 * n}],
        "accessors": [
            {
                "bufferView": 0,
                "componentType": 5126,
                "count": n,
                "type": "VEC3",
                "min": triangles.reshape(-1, 3).min(axis=0).tolist(),
                "max": triangles.reshape(-1, 3).max(axis=0).tolist(),
            }
        ],
    }
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(document))
    return path


def buffer_bytes(triangles: np.ndarray) -> bytes:
    return np.asarray(triangles, dtype="<f4").tobytes()


@pytest.mark.parametrize("how", ["dot-dot", "absolute", "symlink"])
def test_a_gltf_buffer_outside_is_not_read(layout: Path, how: str, capsys: pytest.CaptureFixture[str]) -> None:
    (layout / "outside" / "secret.bin").write_bytes(buffer_bytes(secret_triangles()))
    folder = layout / "checkout" / "meshes"
    folder.mkdir()
    uri = {"dot-dot": "../../outside/secret.bin", "absolute": str(layout / "outside" / "secret.bin"), "symlink": "link.bin"}[how]
    (folder / "link.bin").symlink_to(layout / "outside" / "secret.bin")
    robot = urdf(layout / "checkout" / "urdf" / "robot.urdf", "../meshes/part.gltf")
    gltf(folder / "part.gltf", uri, secret_triangles())
    glb, page = outputs(layout, robot)
    assert signature() not in glb and page_signature() not in page
    assert "part.gltf" in capsys.readouterr().err  # it cannot be drawn: one warning each
    glb, page = outputs(layout, robot, "--trust-meshes")  # the control
    assert signature() in glb and page_signature() in page


def test_a_gltf_buffer_in_a_sibling_folder_of_the_tree_is_read(layout: Path) -> None:
    """trimesh's own resolver reads only below the mesh's folder; the robot's tree is the limit now."""
    (layout / "checkout" / "buffers").mkdir()
    (layout / "checkout" / "buffers" / "part.bin").write_bytes(buffer_bytes(secret_triangles()))
    gltf(layout / "checkout" / "meshes" / "part.gltf", "../buffers/part.bin", secret_triangles())
    glb, _ = outputs(layout, urdf(layout / "checkout" / "urdf" / "robot.urdf", "../meshes/part.gltf"))
    assert signature() in glb


def exported_colors(layout: Path, robot: Path, *options: str) -> set[tuple[int, ...]]:
    import trimesh

    out = layout / "c.glb"
    assert main(["export", str(robot), "-o", str(out), *options]) == 0
    scene = trimesh.load(out, process=False)
    colors: set[tuple[int, ...]] = set()
    for mesh in scene.geometry.values():
        visual = mesh.visual
        if visual.kind == "vertex":
            colors.update(map(tuple, np.asarray(visual.vertex_colors)[:, :3].tolist()))
        else:
            colors.add(tuple(np.asarray(visual.material.baseColorFactor)[:3].tolist()))
    return colors


def test_an_obj_material_outside_is_not_read(layout: Path) -> None:
    (layout / "outside" / "secret.mtl").write_text("newmtl paint\nKd {} {} {}\n".format(*SECRET_RGB))
    folder = layout / "checkout" / "meshes"
    folder.mkdir()
    w.obj(folder / "part.obj", [("paint", w.CUBE_F)], mtl="../../outside/secret.mtl")
    robot = urdf(layout / "checkout" / "urdf" / "robot.urdf", "../meshes/part.obj")
    secret = tuple(round(c * 255) for c in SECRET_RGB)
    assert secret not in exported_colors(layout, robot)
    assert secret in exported_colors(layout, robot, "--trust-meshes")


def test_a_dae_texture_outside_is_not_read(layout: Path) -> None:
    w.png(layout / "outside" / "skin.png", np.full((2, 2, 3), (11, 22, 33), dtype=np.uint8))
    folder = layout / "checkout" / "meshes"
    folder.mkdir()
    w.dae(folder / "part.dae", [(np.eye(4), "skin")], texture=str(layout / "outside" / "skin.png"))
    robot = urdf(layout / "checkout" / "urdf" / "robot.urdf", "../meshes/part.dae")
    assert (11, 22, 33) not in exported_colors(layout, robot)
    assert (11, 22, 33) in exported_colors(layout, robot, "--trust-meshes")


@pytest.mark.parametrize("command", ["export", "view"])
def test_a_gltf_buffer_that_is_a_fifo_is_refused_not_waited_on(layout: Path, command: str) -> None:
    folder = layout / "checkout" / "meshes"
    folder.mkdir()
    os.mkfifo(folder / "part.bin")  # open() for reading waits for a writer that never comes
    gltf(folder / "part.gltf", "part.bin", secret_triangles())
    robot = urdf(layout / "checkout" / "urdf" / "robot.urdf", "../meshes/part.gltf")
    out = ["-o", str(layout / "x.glb")] if command == "export" else ["--html", str(layout / "x.html")]
    result = subprocess.run(
        [sys.executable, "-m", "kinfk", command, str(robot), *out], capture_output=True, text=True, timeout=TIMEOUT_S, cwd=layout
    )
    assert result.returncode == 0, result.stderr
    (warning,) = [line for line in result.stderr.splitlines() if "warning" in line]
    assert "part.gltf" in warning and "Traceback" not in result.stderr


# --- class 8: looking for a mesh fails -------------------------------------------------------------
@pytest.fixture
def locked(layout: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    """``checkout/locked/``, a folder kinfk may not enter: root ignores chmod, so every os call
    below it raises PermissionError, as it would for another user."""
    folder = layout / "checkout" / "locked"
    stl(folder / "part.stl", w.cube_triangles())
    prefix = str(folder) + os.sep
    for name in ("stat", "lstat", "open", "scandir", "access", "listdir"):
        real = getattr(os, name)

        def denied(path: object = ".", *args: object, _real: object = real, **kwargs: object) -> object:
            if isinstance(path, (str, os.PathLike)) and os.path.normpath(os.fspath(path)).startswith(prefix):
                raise PermissionError(13, "Permission denied", os.fspath(path))
            return _real(path, *args, **kwargs)  # type: ignore[operator]

        monkeypatch.setattr(os, name, denied)
    yield folder


def failing_names(layout: Path) -> dict[str, str]:
    return {"too-long": "../meshes/" + "x" * 300 + ".stl", "permission": "../locked/part.stl"}


@pytest.mark.parametrize("kind", ["too-long", "permission"])
def test_a_mesh_that_cannot_be_looked_for_is_a_finding_and_a_warning(
    layout: Path, locked: Path, kind: str, capsys: pytest.CaptureFixture[str]
) -> None:
    name = failing_names(layout)[kind]
    (layout / "checkout" / "meshes").mkdir()  # the kernel meets the long name only inside a folder that exists
    robot = urdf(layout / "checkout" / "urdf" / "robot.urdf", name)
    (found,) = check_file(robot)
    reason = "File name too long" if kind == "too-long" else "Permission denied"
    assert (found.code, found.message) == ("mesh-unreadable", f"mesh '{name}' cannot be looked for: {reason}")
    assert main(["check", str(robot)]) == 0  # a warning
    assert main(["export", str(robot), "-o", str(layout / "x.glb")]) == 0
    assert main(["view", str(robot), "--html", str(layout / "x.html")]) == 0
    err = capsys.readouterr().err
    assert err.count(f"cannot be looked for ({reason})") == 2 and "Traceback" not in err
    assert main(["expand", str(robot), "--absolute-mesh-paths"]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"cannot be looked for: {reason}" in err


def test_a_mesh_that_cannot_be_opened_is_unreadable(
    layout: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    part = stl(layout / "checkout" / "meshes" / "part.stl", w.cube_triangles())
    real_open = os.open

    def denied(path: object, *args: object, **kwargs: object) -> int:
        if isinstance(path, (str, os.PathLike)) and os.path.normpath(os.fspath(path)) == str(part):
            raise PermissionError(13, "Permission denied", str(part))
        return real_open(path, *args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(os, "open", denied)
    robot = urdf(layout / "checkout" / "urdf" / "robot.urdf", "../meshes/part.stl")
    (found,) = check_file(robot)
    assert found.code == "mesh-unreadable" and "Permission denied" in found.message
    assert main(["export", str(robot), "-o", str(layout / "x.glb")]) == 0
    err = capsys.readouterr().err
    assert "Permission denied" in err and err.count("\n") == 1


def test_resolve_reports_refusals_and_errors_without_raising(layout: Path) -> None:
    robot = urdf(layout / "checkout" / "urdf" / "robot.urdf")
    assert resolve("file:///a%00b.stl", robot).refused  # a NUL: no file is named that
    assert resolve("file:///a%00b.stl", robot, access=ReadOptions(trust_meshes=True).mesh_access).error
    long = resolve("package://pkg/" + "y" * 300 + ".stl", robot)
    assert (long.path, long.error) == (None, "File name too long")
    assert meshes.Folders((), anywhere=True).admits(Path("/etc/passwd"))
