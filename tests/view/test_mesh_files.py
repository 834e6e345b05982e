"""Mesh files -> triangle arrays and colours (kinfk.parts.mesh_files), on small files written here.

Every format trimesh reads for robots, with the quirks real description packages have: OBJ with and
without MTL, UVs, textures or vertex colours; STL binary (with a "solid" header) and ASCII; PLY
with vertex, face or no colours; COLLADA scenes of several nodes, textured, with a missing
texture, with a mirroring node; textured and plain GLB; mirroring URDF scales. Expected values are
the files' own (corners, Kd, pixels), never kinfk output.
"""

from __future__ import annotations

from pathlib import Path

import mesh_writers as w
import numpy as np
import pytest
import trimesh

from kinfk.parts.mesh_files import DEFAULT_RGB8, MeshArrays, load_mesh

from conftest import SEED

KD = (0.2, 0.4, 0.6)
KD8 = np.round(np.array(KD) * 255)  # trimesh holds MTL colours as uint8
ONE = (1.0, 1.0, 1.0)
CORNERS = {tuple(float(c) for c in v) for v in w.CUBE_V}


def loaded(path: Path, scale: tuple[float, float, float] = ONE) -> MeshArrays:
    arrays = load_mesh(path, scale)
    assert not isinstance(arrays, str), arrays
    assert arrays.vertices.dtype == float and arrays.faces.dtype == np.int64
    assert arrays.faces.min() >= 0 and arrays.faces.max() < len(arrays.vertices)
    if arrays.colors is not None:
        assert arrays.colors.dtype == np.uint8 and arrays.colors.shape == arrays.vertices.shape
        assert arrays.color is None
    return arrays


def corners(arrays: MeshArrays) -> set[tuple[float, ...]]:
    return {tuple(v) for v in np.round(arrays.vertices, 12) + 0.0}


def assert_cube(arrays: MeshArrays, scale: tuple[float, float, float] = ONE, offset: tuple[float, ...] = (0, 0, 0)) -> None:
    """The cube's 8 corners, scaled and moved, each once (flat meshes merge every corner), 12
    triangles wound outwards."""
    expected = {tuple(round(c * s + o, 12) + 0.0 for c, s, o in zip(v, scale, offset, strict=True)) for v in CORNERS}
    assert corners(arrays) == expected
    assert len(arrays.vertices) == 8 and arrays.faces.shape == (12, 3)
    assert w.signed_volume(arrays.vertices, arrays.faces) == pytest.approx(abs(np.prod(scale)))


def color_at(arrays: MeshArrays) -> dict[tuple[float, ...], tuple[int, ...]]:
    assert arrays.colors is not None
    return {
        tuple(v): tuple(int(c) for c in rgb) for v, rgb in zip(np.round(arrays.vertices, 12) + 0.0, arrays.colors, strict=True)
    }


def cube_mtl(tmp_path: Path, mtl_text: str, uv: bool = False) -> Path:
    (tmp_path / "cube.mtl").write_text(mtl_text)
    return w.obj(tmp_path / "cube.obj", [("paint", w.CUBE_F)], mtl="cube.mtl", uv=uv)


# --- OBJ ---------------------------------------------------------------------------------------


def test_obj_with_mtl_kd_and_no_texture_coordinates(tmp_path: Path) -> None:
    # the real-robot case that raised TypeError (issue 13): TextureVisuals with no UVs
    arrays = loaded(cube_mtl(tmp_path, f"newmtl paint\nKd {KD[0]} {KD[1]} {KD[2]}\n"), (2.0, 3.0, 0.5))
    assert_cube(arrays, (2.0, 3.0, 0.5))
    assert arrays.colors is None  # one colour: no per-vertex array
    np.testing.assert_allclose(arrays.color, KD8 / 255)


def test_obj_whose_texture_file_is_missing_takes_kd(tmp_path: Path) -> None:
    arrays = loaded(cube_mtl(tmp_path, f"newmtl paint\nKd {KD[0]} {KD[1]} {KD[2]}\nmap_Kd missing.png\n", uv=True))
    assert_cube(arrays)
    np.testing.assert_allclose(arrays.color, KD8 / 255)


def test_obj_texture_is_sampled_at_each_vertex(tmp_path: Path) -> None:
    w.png(tmp_path / "skin.png")
    arrays = loaded(cube_mtl(tmp_path, "newmtl paint\nKd 1 1 1\nmap_Kd skin.png\n", uv=True))
    assert_cube(arrays)
    for (x, y, _), rgb in color_at(arrays).items():  # CUBE_UV is (x, y) of the corner
        assert rgb == tuple(w.PIXELS[int(1 - y), int(x)])


def test_obj_texture_is_tinted_by_kd_and_not_by_trimeshs_default(tmp_path: Path) -> None:
    w.png(tmp_path / "skin.png")
    half = loaded(cube_mtl(tmp_path, "newmtl paint\nKd 0.5 0.5 0.5\nmap_Kd skin.png\n", uv=True))
    assert set(color_at(half).values()) == {tuple(int(c) for c in np.round(p * 0.5)) for p in w.PIXELS.reshape(-1, 3)}
    # no Kd line: trimesh fills in 0.4 grey; the texture must still come through as it is
    plain = loaded(cube_mtl(tmp_path, "newmtl paint\nmap_Kd skin.png\n", uv=True))
    assert set(color_at(plain).values()) == {tuple(int(c) for c in p) for p in w.PIXELS.reshape(-1, 3)}


def test_obj_texture_without_uvs_takes_the_mean_colour(tmp_path: Path) -> None:
    w.png(tmp_path / "skin.png")
    arrays = loaded(cube_mtl(tmp_path, "newmtl paint\nmap_Kd skin.png\n", uv=False))
    assert arrays.colors is None
    np.testing.assert_allclose(arrays.color * 255, np.round(w.PIXELS.reshape(-1, 3).mean(axis=0)))


def test_obj_each_face_takes_its_own_material(tmp_path: Path) -> None:
    (tmp_path / "two.mtl").write_text("newmtl red\nKd 1 0 0\nnewmtl green\nKd 0 0.5 0\n")
    arrays = loaded(w.obj(tmp_path / "two.obj", [("red", w.CUBE_ENDS), ("green", w.CUBE_SIDES)], mtl="two.mtl"))
    assert arrays.colors is not None
    assert corners(arrays) == CORNERS and len(arrays.vertices) == 16  # each corner once per colour it touches
    reds = 0
    for face in arrays.faces:
        z = arrays.vertices[face, 2]
        expected = (255, 0, 0) if np.ptp(z) == 0 else (0, 128, 0)
        reds += np.ptp(z) == 0
        assert (arrays.colors[face] == expected).all()
    assert reds == 4


def test_obj_without_its_mtl_file_has_no_colour(tmp_path: Path) -> None:
    arrays = loaded(w.obj(tmp_path / "cube.obj", [("paint", w.CUBE_F)], mtl="missing.mtl"))
    assert_cube(arrays)
    assert arrays.colors is None and arrays.color is None


def test_obj_vertex_colours(tmp_path: Path) -> None:
    rgb = [(1, 0, 0)] * 4 + [(0, 1, 0)] * 4  # the z = 0 corners red, the z = 1 corners green
    arrays = loaded(w.obj(tmp_path / "cube.obj", [(None, w.CUBE_F)], vertex_rgb=rgb))
    assert_cube(arrays)
    assert color_at(arrays) == {v: (255, 0, 0) if v[2] == 0 else (0, 255, 0) for v in CORNERS}


def test_flat_normals_merge_and_smooth_normals_stay(tmp_path: Path) -> None:
    flat = loaded(w.obj(tmp_path / "flat.obj", [(None, w.CUBE_F)], normals=True))  # one normal per face
    assert flat.flat
    assert_cube(flat)
    sphere = trimesh.creation.icosphere(subdivisions=2)
    lines = [f"v {x!r} {y!r} {z!r}\nvn {x!r} {y!r} {z!r}" for x, y, z in sphere.vertices.tolist()]
    lines += [f"f {a}//{a} {b}//{b} {c}//{c}" for a, b, c in (sphere.faces + 1).tolist()]
    (tmp_path / "sphere.obj").write_text("\n".join(lines) + "\n")
    smooth = loaded(tmp_path / "sphere.obj")
    assert not smooth.flat
    assert len(smooth.vertices) == len(sphere.vertices) and len(smooth.faces) == len(sphere.faces)


def test_non_finite_corners_are_left_out(tmp_path: Path) -> None:
    path = w.obj(tmp_path / "cube.obj", [(None, w.CUBE_F)])
    path.write_text(path.read_text().replace("v 1 1 1\n", "v 1 nan 1\n"))
    untouched = [face for face in w.CUBE_F if w.CUBE_V.index((1, 1, 1)) + 1 not in face]
    arrays = loaded(path)
    assert corners(arrays) == CORNERS - {(1.0, 1.0, 1.0)} and len(arrays.faces) == len(untouched) == 7


# --- STL, PLY ----------------------------------------------------------------------------------


@pytest.mark.parametrize("writer", [w.stl_binary, w.stl_ascii], ids=["binary", "ascii"])
def test_stl(tmp_path: Path, writer: object) -> None:
    assert callable(writer)
    arrays = loaded(writer(tmp_path / "cube.stl", w.cube_triangles()), (0.001, 0.001, 0.001))
    assert arrays.flat and arrays.colors is None and arrays.color is None
    assert_cube(arrays, (0.001, 0.001, 0.001))


def test_ply_vertex_colours(tmp_path: Path) -> None:
    rgb = np.arange(24).reshape(8, 3) * 10
    arrays = loaded(w.ply(tmp_path / "cube.ply", vertex_rgb=rgb))
    assert_cube(arrays)
    assert color_at(arrays) == {tuple(float(c) for c in v): tuple(int(c) for c in rgb[i]) for i, v in enumerate(w.CUBE_V)}


def test_ply_face_colours_and_none(tmp_path: Path) -> None:
    rgb = np.array([[255, 0, 0]] * 4 + [[0, 0, 255]] * 8)  # CUBE_ENDS red, CUBE_SIDES blue
    arrays = loaded(w.ply(tmp_path / "faces.ply", face_rgb=rgb))
    assert arrays.colors is not None
    for face in arrays.faces:
        expected = (255, 0, 0) if np.ptp(arrays.vertices[face, 2]) == 0 else (0, 0, 255)
        assert (arrays.colors[face] == expected).all()
    plain = loaded(w.ply(tmp_path / "plain.ply"))
    assert_cube(plain)
    assert plain.colors is None and plain.color is None


# --- COLLADA, GLB ------------------------------------------------------------------------------


def test_dae_nodes_are_placed_and_keep_their_colours(tmp_path: Path) -> None:
    T = np.eye(4)
    T[:3, 3] = (2.0, 0.0, 0.0)
    arrays = loaded(w.dae(tmp_path / "two.dae", [(np.eye(4), "red"), (T, "blue")]))
    at = color_at(arrays)
    assert at == {**{v: (255, 0, 0) for v in CORNERS}, **{(x + 2, y, z): (0, 0, 255) for x, y, z in CORNERS}}
    assert len(arrays.faces) == 24 and w.signed_volume(arrays.vertices, arrays.faces) == pytest.approx(2.0)


def test_dae_one_material_is_one_colour(tmp_path: Path) -> None:
    arrays = loaded(w.dae(tmp_path / "red.dae", [(np.eye(4), "red")]))
    assert_cube(arrays)
    np.testing.assert_array_equal(arrays.color, (1.0, 0.0, 0.0))


def test_dae_texture_is_sampled(tmp_path: Path) -> None:
    w.png(tmp_path / "skin.png")
    arrays = loaded(w.dae(tmp_path / "skin.dae", [(np.eye(4), "skin")], texture="skin.png"))
    assert_cube(arrays)
    for (x, y, _), rgb in color_at(arrays).items():
        assert rgb == tuple(w.PIXELS[int(1 - y), int(x)])


def test_dae_with_a_missing_texture_still_draws(tmp_path: Path) -> None:
    assert_cube(loaded(w.dae(tmp_path / "skin.dae", [(np.eye(4), "skin")], texture="missing.png")))


def test_dae_mirroring_node_keeps_triangles_outwards(tmp_path: Path) -> None:
    arrays = loaded(w.dae(tmp_path / "mirror.dae", [(np.diag([-1.0, 1.0, 1.0, 1.0]), "red")]))
    assert corners(arrays) == {(-x + 0.0, y, z) for x, y, z in CORNERS}
    assert w.signed_volume(arrays.vertices, arrays.faces) == pytest.approx(1.0)


def test_dae_whose_broken_material_drops_its_geometry_still_draws(tmp_path: Path) -> None:
    T = np.eye(4)
    T[:3, 3] = (2.0, 0.0, 0.0)
    path = w.dae(tmp_path / "foot.dae", [(np.eye(4), "red"), (T, "broken")])
    assert len(trimesh.load(path, process=False).graph.nodes_geometry) == 1  # pycollada dropped the second cube
    at = color_at(loaded(path))
    assert at == {**{v: (255, 0, 0) for v in CORNERS}, **{(x + 2, y, z): DEFAULT_RGB8 for x, y, z in CORNERS}}


def test_glb_texture_and_factor(tmp_path: Path) -> None:
    from PIL import Image

    box = trimesh.Trimesh(vertices=np.array(w.CUBE_V, dtype=float), faces=np.array(w.CUBE_F) - 1, process=False)
    textured = box.copy()
    material = trimesh.visual.material.PBRMaterial(baseColorTexture=Image.fromarray(w.PIXELS, "RGB"), baseColorFactor=[255] * 4)
    textured.visual = trimesh.visual.TextureVisuals(uv=np.array(w.CUBE_UV, dtype=float), material=material)
    textured.export(tmp_path / "skin.glb")
    arrays = loaded(tmp_path / "skin.glb")
    assert corners(arrays) == CORNERS
    for (x, y, _), rgb in color_at(arrays).items():
        assert rgb == tuple(w.PIXELS[int(1 - y), int(x)])
    plain = box.copy()
    plain.visual = trimesh.visual.TextureVisuals(
        material=trimesh.visual.material.PBRMaterial(baseColorFactor=[51, 102, 153, 255])
    )
    plain.export(tmp_path / "plain.glb")
    np.testing.assert_allclose(loaded(tmp_path / "plain.glb").color, np.array([51, 102, 153]) / 255)


# --- scale, failures ---------------------------------------------------------------------------


@pytest.mark.parametrize("scale", [(-1.0, 1.0, 1.0), (1.0, -2.0, 1.0), (-1.0, -1.0, -1.0), (-1.0, -1.0, 1.0)])
def test_mirroring_scale_keeps_triangles_outwards(tmp_path: Path, scale: tuple[float, float, float]) -> None:
    arrays = loaded(w.stl_binary(tmp_path / "cube.stl", w.cube_triangles()), scale)
    assert_cube(arrays, scale)  # includes: signed volume +|det|, i.e. wound outwards


def test_files_that_cannot_be_drawn_give_a_reason(tmp_path: Path) -> None:
    (tmp_path / "junk.obj").write_bytes(bytes(range(256)) * 4)
    (tmp_path / "empty.stl").write_bytes(b"")
    (tmp_path / "lines.obj").write_text("v 0 0 0\nv 1 0 0\nl 1 2\n")
    # a real one (a pybullet random object): every vertex "v nan nan nan"
    (tmp_path / "nan.obj").write_text("v nan nan nan\n" * 3 + "f 1 2 3\nf 3 2 1\n")
    (tmp_path / "flat.obj").write_text("v 0 0 0\nv 1 0 0\nf 1 1 2\nf 2 2 1\n")  # every triangle collapsed
    names = ("junk.obj", "empty.stl", "lines.obj", "absent.stl", "nan.obj", "flat.obj")
    reasons = {name: load_mesh(tmp_path / name, ONE) for name in names}
    assert reasons["absent.stl"] == "not a regular file"
    assert reasons["lines.obj"] == "no triangles in it"
    assert reasons["nan.obj"] == "no triangles to draw: all 2 have a corner that is NaN, infinite or missing"
    assert reasons["flat.obj"] == "no triangles to draw: all 2 have two corners in one place"
    for name, reason in reasons.items():
        assert isinstance(reason, str) and reason and "\n" not in reason, (name, reason)


def test_a_mesh_that_is_no_regular_file_is_not_opened(tmp_path: Path) -> None:
    import os

    fifo = tmp_path / "part.stl"
    os.mkfifo(fifo)  # trimesh would wait for a writer for ever
    assert load_mesh(fifo, ONE) == "not a regular file"


def test_merge_keeps_every_distinct_corner_once() -> None:
    from kinfk.parts.mesh_files import _merge

    rng = np.random.default_rng(SEED)
    pool = rng.normal(size=(50, 6))
    rows = pool[rng.integers(0, 50, size=3 * 400)]
    vertices, faces = _merge(rows, 3)
    assert {tuple(r) for r in vertices} == {tuple(r) for r in rows}
    assert len(vertices) == len({tuple(r) for r in rows})
    kept = [tri for tri in rows.reshape(-1, 3, 6) if len({tuple(r) for r in tri}) == 3]  # collapsed ones are dropped
    np.testing.assert_array_equal(vertices[faces], np.array(kept))
