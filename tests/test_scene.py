"""Meshes -> drawable arrays and parts (kinfk.view.scene), on OBJ + MTL files written here.

The expected colours are the MTL's own Kd values (and a texture's own pixels), never kinfk output.
"""

from __future__ import annotations

from pathlib import Path

import meshcat.geometry as mg
import numpy as np
import pytest

import kinfk
from kinfk.view import scene

# A unit cube, corners at 0 and 1: 8 vertices, 12 triangles wound outwards.
CUBE_V = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)]
CUBE_ENDS = [(1, 3, 2), (1, 4, 3), (5, 6, 7), (5, 7, 8)]  # the faces at z = 0 and z = 1
CUBE_SIDES = [(1, 2, 6), (1, 6, 5), (2, 3, 7), (2, 7, 6), (3, 4, 8), (3, 8, 7), (4, 1, 5), (4, 5, 8)]
CUBE_F = CUBE_ENDS + CUBE_SIDES
CUBE_UV = [(0, 0), (1, 0), (1, 1), (0, 1), (0, 0), (1, 0), (1, 1), (0, 1)]  # one per vertex: x, y of the corner
KD = (0.2, 0.4, 0.6)


def _obj(path: Path, mtl: str, groups: list[tuple[str, list[tuple[int, int, int]]]], uv: bool = False) -> Path:
    """Write the cube to ``path`` with ``mtllib mtl``, each group of faces under its ``usemtl``."""
    lines = [f"mtllib {mtl}", *(f"v {x} {y} {z}" for x, y, z in CUBE_V)]
    if uv:
        lines += [f"vt {u} {v}" for u, v in CUBE_UV]
    for material, faces in groups:
        lines.append(f"usemtl {material}")
        lines += ["f " + " ".join(f"{i}/{i}" if uv else str(i) for i in face) for face in faces]
    path.write_text("\n".join(lines) + "\n")
    return path


def _cube(tmp_path: Path, mtl_text: str, uv: bool = False) -> Path:
    (tmp_path / "cube.mtl").write_text(mtl_text)
    return _obj(tmp_path / "cube.obj", "cube.mtl", [("paint", CUBE_F)], uv=uv)


def _loaded(path: Path, scale: tuple[float, float, float]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    loaded = scene.load_mesh(path, scale)
    assert not isinstance(loaded, str), loaded
    vertices, faces, colors = loaded
    assert colors is not None
    assert vertices.shape == colors.shape and faces.shape == (12, 3)
    return vertices, faces, colors


def _assert_scaled_cube(vertices: np.ndarray, faces: np.ndarray, scale: tuple[float, float, float]) -> None:
    # trimesh may keep the 8 corners or split them per face; either way the corner set is the scaled cube
    corners = {tuple(v) for v in np.round(vertices, 12)}
    assert corners == {(x * scale[0], y * scale[1], z * scale[2]) for x, y, z in CUBE_V}
    assert faces.min() == 0 and faces.max() == len(vertices) - 1


def test_kd_colour_without_texture_coordinates(tmp_path: Path) -> None:
    # the case that raised TypeError: TextureVisuals with no UVs, to_color() holding no colours
    path = _cube(tmp_path, f"newmtl paint\nKd {KD[0]} {KD[1]} {KD[2]}\n")
    vertices, faces, colors = _loaded(path, (2.0, 3.0, 0.5))
    _assert_scaled_cube(vertices, faces, (2.0, 3.0, 0.5))
    assert len(vertices) == 8
    np.testing.assert_allclose(colors, np.tile(KD, (8, 1)), atol=0.5 / 255)  # Kd goes through uint8


def test_kd_colour_when_texture_file_is_missing(tmp_path: Path) -> None:
    path = _cube(tmp_path, f"newmtl paint\nKd {KD[0]} {KD[1]} {KD[2]}\nmap_Kd missing.png\n", uv=True)
    vertices, faces, colors = _loaded(path, (1.0, 1.0, 1.0))
    _assert_scaled_cube(vertices, faces, (1.0, 1.0, 1.0))
    np.testing.assert_allclose(colors, np.tile(KD, (len(vertices), 1)), atol=0.5 / 255)


def test_texture_is_sampled_at_each_vertex(tmp_path: Path) -> None:
    image = pytest.importorskip("PIL.Image")
    # 2 x 2 texture: row 0 is the top (v = 1); pixel (column u, row 1 - v)
    pixels = np.array([[[0, 0, 255], [255, 255, 0]], [[255, 0, 0], [0, 255, 0]]], dtype=np.uint8)
    image.fromarray(pixels, "RGB").save(tmp_path / "skin.png")
    path = _cube(tmp_path, "newmtl paint\nKd 1 1 1\nmap_Kd skin.png\n", uv=True)
    vertices, _, colors = _loaded(path, (1.0, 1.0, 1.0))
    for vertex, color in zip(vertices, colors, strict=True):
        u, v = vertex[0], vertex[1]  # CUBE_UV is (x, y) of the corner
        np.testing.assert_array_equal(color, pixels[int(1 - v), int(u)] / 255.0)


def test_each_face_takes_its_own_material(tmp_path: Path) -> None:
    (tmp_path / "two.mtl").write_text("newmtl red\nKd 1 0 0\nnewmtl green\nKd 0 0.5 0\n")
    # the ends red, the four sides green
    path = _obj(tmp_path / "two.obj", "two.mtl", [("red", CUBE_ENDS), ("green", CUBE_SIDES)])
    vertices, faces, colors = _loaded(path, (1.0, 1.0, 1.0))
    _assert_scaled_cube(vertices, faces, (1.0, 1.0, 1.0))
    reds = 0
    for face in faces:
        z = vertices[face, 2]
        expected = (1.0, 0.0, 0.0) if np.ptp(z) == 0 else (0.0, 128 / 255, 0.0)
        reds += np.ptp(z) == 0
        np.testing.assert_allclose(colors[face], np.tile(expected, (3, 1)), atol=1e-12)
    assert reds == 4


def _robot(tmp_path: Path, mesh: str) -> kinfk.Robot:
    urdf = f"""<robot name="r">
  <link name="base">
    <visual><origin xyz="0 0 0.5"/><geometry><box size="0.1 0.2 0.3"/></geometry></visual>
  </link>
  <link name="arm">
    <visual><geometry><mesh filename="meshes/{mesh}" scale="0.5 0.5 0.5"/></geometry></visual>
  </link>
  <joint name="j" type="fixed"><parent link="base"/><child link="arm"/></joint>
</robot>
"""
    (tmp_path / "r.urdf").write_text(urdf)
    return kinfk.load(tmp_path / "r.urdf")


def _parts(robot: kinfk.Robot, warn: list[str]) -> dict[str, list[scene.Part]]:
    model = robot.model
    return {link.name: scene.link_parts(model, link, False, {}, warn) for link in model.links}


def _assert_box(parts: list[scene.Part]) -> None:
    assert len(parts) == 1
    assert isinstance(parts[0].geometry, mg.Box) and parts[0].geometry.lengths == [0.1, 0.2, 0.3]
    np.testing.assert_array_equal(parts[0].T_link_part[:3, 3], [0.0, 0.0, 0.5])


def test_robot_with_kd_mesh_draws_both_links(tmp_path: Path) -> None:
    (tmp_path / "meshes").mkdir()
    _cube(tmp_path / "meshes", f"newmtl paint\nKd {KD[0]} {KD[1]} {KD[2]}\n")
    warn: list[str] = []
    parts = _parts(_robot(tmp_path, "cube.obj"), warn)
    assert warn == []
    _assert_box(parts["base"])
    (mesh,) = parts["arm"]
    assert isinstance(mesh.geometry, mg.TriangularMeshGeometry)
    assert mesh.geometry.faces.shape == (12, 3)
    np.testing.assert_allclose(mesh.geometry.vertices.max(axis=0), [0.5, 0.5, 0.5])
    np.testing.assert_allclose(mesh.geometry.color, np.tile(KD, (len(mesh.geometry.vertices), 1)), atol=0.5 / 255)
    assert mesh.material.vertexColors is True


def test_unreadable_mesh_is_one_warning_and_the_rest_draws(tmp_path: Path) -> None:
    (tmp_path / "meshes").mkdir()
    bad = tmp_path / "meshes" / "junk.obj"
    bad.write_bytes(bytes(range(256)) * 4)
    warn: list[str] = []
    parts = _parts(_robot(tmp_path, "junk.obj"), warn)
    assert parts["arm"] == []
    _assert_box(parts["base"])
    assert len(warn) == 1
    assert "link 'arm'" in warn[0] and str(bad) in warn[0] and warn[0].endswith("not drawn") and "\n" not in warn[0]


def test_trimesh_failing_on_a_mesh_is_one_warning(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # stands for any trimesh exception while reading a loaded mesh's colours, such as the TypeError above
    def broken(mesh: object) -> None:
        raise TypeError("unsupported operand type(s) for *: 'int' and 'NoneType'")

    (tmp_path / "meshes").mkdir()
    _cube(tmp_path / "meshes", f"newmtl paint\nKd {KD[0]} {KD[1]} {KD[2]}\n")
    monkeypatch.setattr(scene, "_vertex_colors", broken)
    warn: list[str] = []
    parts = _parts(_robot(tmp_path, "cube.obj"), warn)
    assert parts["arm"] == []
    _assert_box(parts["base"])
    assert len(warn) == 1
    assert "link 'arm'" in warn[0] and "cube.obj: cannot be drawn: " in warn[0] and "TypeError" in warn[0]


def test_a_mesh_that_is_no_regular_file_is_not_opened(tmp_path: Path) -> None:
    import os

    fifo = tmp_path / "part.stl"
    os.mkfifo(fifo)  # trimesh would wait for a writer for ever
    assert scene.load_mesh(fifo, (1.0, 1.0, 1.0)) == "not a regular file"


def _corner_set(corners: np.ndarray) -> set[tuple[float, ...]]:
    return {tuple(c) for c in np.round(corners, 12) + 0.0}


def test_corners_of_shapes_in_the_link_frame(tmp_path: Path) -> None:
    # a 0.2 x 0.4 x 0.6 box turned 90 degrees about z at (1, 0, 0): x and y swap, so its corners
    # span x in 1 +- 0.2, y in +-0.1, z in +-0.3; a cylinder (r 0.1, length 1) along the link's z;
    # a sphere of radius 0.25 at (0, 0, 2)
    urdf = """<robot name="r"><link name="a">
  <visual><origin xyz="1 0 0" rpy="0 0 1.5707963267948966"/><geometry><box size="0.2 0.4 0.6"/></geometry></visual>
  <visual><geometry><cylinder radius="0.1" length="1"/></geometry></visual>
  <visual><origin xyz="0 0 2"/><geometry><sphere radius="0.25"/></geometry></visual>
  <visual><geometry><capsule radius="0.1" length="1"/></geometry></visual>
</link></robot>
"""
    (tmp_path / "r.urdf").write_text(urdf)
    robot = kinfk.load(tmp_path / "r.urdf")
    box, cylinder, sphere, capsule = _parts(robot, [])["a"]
    expected = {
        "box": {(x, y, z) for x in (0.8, 1.2) for y in (-0.1, 0.1) for z in (-0.3, 0.3)},
        "cylinder": {(x, y, z) for x in (-0.1, 0.1) for y in (-0.1, 0.1) for z in (-0.5, 0.5)},
        "sphere": {(x, y, z) for x in (-0.25, 0.25) for y in (-0.25, 0.25) for z in (1.75, 2.25)},
        "capsule": {(x, y, z) for x in (-0.1, 0.1) for y in (-0.1, 0.1) for z in (-0.6, 0.6)},  # the caps add r
    }
    for name, part in zip(expected, (box, cylinder, sphere, capsule), strict=True):
        assert part.corners_link.shape == (8, 3) and not part.corners_link.flags.writeable
        got = _corner_set(part.corners_link)
        want = {tuple(round(c, 12) + 0.0 for c in corner) for corner in expected[name]}
        assert got == want, name


def test_corners_of_a_scaled_mesh(tmp_path: Path) -> None:
    (tmp_path / "meshes").mkdir()
    _cube(tmp_path / "meshes", f"newmtl paint\nKd {KD[0]} {KD[1]} {KD[2]}\n")
    (mesh,) = _parts(_robot(tmp_path, "cube.obj"), [])["arm"]  # the unit cube at scale 0.5
    assert _corner_set(mesh.corners_link) == {(x, y, z) for x in (0.0, 0.5) for y in (0.0, 0.5) for z in (0.0, 0.5)}


def test_corners_can_be_given_and_must_be_eight() -> None:
    given = np.arange(24.0).reshape(8, 3)
    part = scene.Part("p", mg.Box([1, 1, 1]), scene.lambert((1, 1, 1, 1)), np.eye(4), given)
    np.testing.assert_array_equal(part.corners_link, given)
    with pytest.raises(AssertionError):
        scene.Part("p", mg.Box([1, 1, 1]), scene.lambert((1, 1, 1, 1)), np.eye(4), np.zeros((4, 3)))
