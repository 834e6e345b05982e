"""URDF visuals -> drawable parts (kinfk.view.scene): shapes, meshes and their materials, one
warning per mesh that cannot be drawn, bounding-box corners, and every example-robot-data robot.

The expected colours are the files' own values (an MTL's Kd), never kinfk output.
"""

from __future__ import annotations

from pathlib import Path

import mesh_writers as w
import meshcat.geometry as mg
import numpy as np
import pytest

import kinfk
from kinfk.parts import mesh_files
from kinfk.parts.part import DEFAULT_RGBA
from kinfk.urdf.packages import PackageSearch
from kinfk.view import scene
from kinfk.view.mesh_geometry import MeshGeometry

from conftest import erd_id, erd_urdfs

KD = (0.2, 0.4, 0.6)


def _cube(folder: Path, mtl_text: str) -> Path:
    (folder / "cube.mtl").write_text(mtl_text)
    return w.obj(folder / "cube.obj", [("paint", w.CUBE_F)], mtl="cube.mtl")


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
    return {link.name: scene.link_parts(model, link, False, PackageSearch(), warn) for link in model.links}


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
    assert isinstance(mesh.geometry, MeshGeometry) and isinstance(mesh.geometry, mg.TriangularMeshGeometry)
    assert mesh.geometry.faces.shape == (12, 3) and len(mesh.geometry.vertices) == 8
    np.testing.assert_allclose(mesh.geometry.vertices.max(axis=0), [0.5, 0.5, 0.5])
    # one colour in the whole file: the material carries it, no per-vertex colours are sent
    assert mesh.geometry.color is None and mesh.material.vertexColors is False
    kd8 = [round(c * 255) for c in KD]
    assert mesh.material.color == (kd8[0] << 16) + (kd8[1] << 8) + kd8[2]


def test_mesh_with_several_colours_sends_them_per_vertex(tmp_path: Path) -> None:
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "two.mtl").write_text("newmtl red\nKd 1 0 0\nnewmtl green\nKd 0 0.5 0\n")
    w.obj(tmp_path / "meshes" / "two.obj", [("red", w.CUBE_ENDS), ("green", w.CUBE_SIDES)], mtl="two.mtl")
    (mesh,) = _parts(_robot(tmp_path, "two.obj"), [])["arm"]
    assert mesh.material.vertexColors is True and mesh.material.color == 0xFFFFFF
    assert {tuple(c) for c in mesh.geometry.colors_rgb8} == {(255, 0, 0), (0, 128, 0)}


def test_flat_meshes_are_drawn_flat_and_urdf_colour_applies_without_file_colours(tmp_path: Path) -> None:
    (tmp_path / "meshes").mkdir()
    w.stl_binary(tmp_path / "meshes" / "cube.stl", w.cube_triangles())
    (mesh,) = _parts(_robot(tmp_path, "cube.stl"), [])["arm"]
    assert isinstance(mesh.material, mg.MeshPhongMaterial) and mesh.material.properties["flatShading"] is True
    assert mesh.material.color == sum(round(c * 255) << s for c, s in zip(DEFAULT_RGBA[:3], (16, 8, 0), strict=True))


def test_a_mesh_file_named_twice_is_one_geometry(tmp_path: Path) -> None:
    (tmp_path / "meshes").mkdir()
    stl = w.stl_binary(tmp_path / "meshes" / "cube.stl", w.cube_triangles())
    urdf = """<robot name="r">
  <link name="a"><visual><geometry><mesh filename="meshes/cube.stl"/></geometry></visual></link>
  <link name="b"><visual><geometry><mesh filename="meshes/cube.stl"/></geometry></visual>
                 <visual><geometry><mesh filename="meshes/cube.stl" scale="-1 1 1"/></geometry></visual></link>
  <joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint>
</robot>
"""
    (tmp_path / "r.urdf").write_text(urdf)
    parts = _parts(kinfk.load(tmp_path / "r.urdf"), [])
    (a,), (b, mirrored) = parts["a"], parts["b"]
    assert a.geometry is b.geometry and a.material is not b.material
    assert mirrored.geometry is not a.geometry
    assert w.signed_volume(mirrored.geometry.vertices.astype(float), mirrored.geometry.faces.astype(np.int64)) == pytest.approx(
        1.0
    )
    # a file changed on disk is read again
    w.stl_binary(stl, 2 * w.cube_triangles()[:11])  # another size, so the change shows whatever the clock
    (again,) = _parts(kinfk.load(tmp_path / "r.urdf"), [])["a"]
    assert again.geometry is not a.geometry
    np.testing.assert_allclose(again.geometry.vertices.max(axis=0), [2.0, 2.0, 2.0])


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
    # stands for any trimesh exception while reading a loaded mesh's colours (issue 13's TypeError)
    def broken(mesh: object, faces: object, keep: object) -> None:
        raise TypeError("unsupported operand type(s) for *: 'int' and 'NoneType'")

    (tmp_path / "meshes").mkdir()
    _cube(tmp_path / "meshes", f"newmtl paint\nKd {KD[0]} {KD[1]} {KD[2]}\n")
    monkeypatch.setattr(mesh_files, "_vertex_colors", broken)
    warn: list[str] = []
    parts = _parts(_robot(tmp_path, "cube.obj"), warn)
    assert parts["arm"] == []
    _assert_box(parts["base"])
    assert len(warn) == 1
    assert "link 'arm'" in warn[0] and "cube.obj: cannot be drawn: " in warn[0] and "TypeError" in warn[0]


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


@pytest.mark.parametrize("urdf", erd_urdfs(), ids=erd_id)
def test_every_example_robot_data_robot_draws(urdf: Path) -> None:
    # every visual and collision mesh that is found draws: the only warnings are meshes not on disk
    # (romeo_laas_small names /usr/Romeo/...); ANYmal's feet are the COLLADA files whose broken
    # material made pycollada drop their triangles
    try:
        robot = kinfk.load(urdf)
    except kinfk.KinfkError:
        pytest.skip("kinfk refuses this file: a load error, before any drawing")
    warn: list[str] = []
    drawn = 0
    for collision in (False, True):
        for link in robot.model.links:
            parts = scene.link_parts(robot.model, link, collision, PackageSearch(), warn)
            drawn += len(parts)
            for part in parts:
                assert np.isfinite(part.corners_link).all()
    # romeo_laas_small's file:///usr/Romeo/... is outside the robot's folders (issue 22): refused unread
    said = (" not found (looked at ", " is outside the folders ")
    assert all(any(words in line for words in said) and "\n" not in line for line in warn), warn
    meshes = sum(v.geometry.kind == "mesh" for link in robot.model.links for v in (*link.visuals, *link.collisions))
    assert drawn >= meshes - len(warn)
