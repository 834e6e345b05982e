"""Small mesh files written by hand for the viewer tests: a unit cube in OBJ (+ MTL), STL (binary
and ASCII), PLY and COLLADA, and a texture PNG. The expected values in the tests are these files'
own numbers (corners, Kd, pixels), never kinfk output.
"""

from __future__ import annotations

import struct
from collections.abc import Sequence
from pathlib import Path

import numpy as np

# A unit cube, corners at 0 and 1: 8 vertices, 12 triangles wound outwards (1-based, as OBJ counts).
CUBE_V = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)]
CUBE_ENDS = [(1, 3, 2), (1, 4, 3), (5, 6, 7), (5, 7, 8)]  # the faces at z = 0 and z = 1
CUBE_SIDES = [(1, 2, 6), (1, 6, 5), (2, 3, 7), (2, 7, 6), (3, 4, 8), (3, 8, 7), (4, 1, 5), (4, 5, 8)]
CUBE_F = CUBE_ENDS + CUBE_SIDES
CUBE_UV = [(0, 0), (1, 0), (1, 1), (0, 1), (0, 0), (1, 0), (1, 1), (0, 1)]  # one per vertex: x, y of the corner
# A 2 x 2 texture; row 0 is the top (v = 1), so the pixel at (u, v) in {0, 1}^2 is PIXELS[1 - v, u].
PIXELS = np.array([[[0, 0, 255], [255, 255, 0]], [[255, 0, 0], [0, 255, 0]]], dtype=np.uint8)


def cube_triangles() -> np.ndarray:
    """(12, 3, 3) corner positions of the cube's triangles."""
    return np.array([[CUBE_V[i - 1] for i in face] for face in CUBE_F], dtype=float)


def signed_volume(vertices: np.ndarray, faces: np.ndarray) -> float:
    """Volume enclosed by a closed mesh: positive when its triangles are wound outwards."""
    a, b, c = (vertices[faces[:, k]] for k in range(3))
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6)


def png(path: Path, pixels: np.ndarray = PIXELS) -> Path:
    from PIL import Image  # pillow: trimesh's own texture reader

    Image.fromarray(pixels, "RGB").save(path)
    return path


def obj(
    path: Path,
    groups: Sequence[tuple[str | None, Sequence[tuple[int, int, int]]]],
    mtl: str | None = None,
    uv: bool = False,
    vertex_rgb: Sequence[tuple[float, float, float]] | None = None,
    normals: bool = False,
) -> Path:
    """The cube as OBJ: ``mtllib mtl`` if given, each group of faces under its ``usemtl``, with UVs
    (CUBE_UV), vertex colours (``v x y z r g b``) or one flat normal per face when asked."""
    lines = [f"mtllib {mtl}"] if mtl else []
    for i, (x, y, z) in enumerate(CUBE_V):
        lines.append(f"v {x} {y} {z}" + ("" if vertex_rgb is None else " {} {} {}".format(*vertex_rgb[i])))
    if uv:
        lines += [f"vt {u} {v}" for u, v in CUBE_UV]
    tris = cube_triangles()
    if normals:
        for t in tris:
            n = np.cross(t[1] - t[0], t[2] - t[0])
            lines.append("vn {} {} {}".format(*(n / np.linalg.norm(n))))
    k = 0
    for material, faces in groups:
        if material is not None:
            lines.append(f"usemtl {material}")
        for face in faces:
            k += 1
            if normals:
                corners = [f"{i}/{i if uv else ''}/{CUBE_F.index(tuple(face)) + 1}" for i in face]
            else:
                corners = [f"{i}/{i}" if uv else str(i) for i in face]
            lines.append("f " + " ".join(corners))
    path.write_text("\n".join(lines) + "\n")
    return path


def stl_binary(path: Path, triangles: np.ndarray) -> Path:
    """Binary STL of ``triangles`` (m, 3, 3); its 80-byte header starts with "solid" on purpose."""
    out = [b"solid but binary".ljust(80, b" "), struct.pack("<I", len(triangles))]
    for t in triangles:
        n = np.cross(t[1] - t[0], t[2] - t[0])
        out.append(struct.pack("<12fH", *(n / np.linalg.norm(n)), *t.reshape(-1), 0))
    path.write_bytes(b"".join(out))
    return path


def stl_ascii(path: Path, triangles: np.ndarray) -> Path:
    lines = ["solid cube"]
    for t in triangles:
        lines += [
            "facet normal 0 0 0",
            "outer loop",
            *(f"vertex {float(x)!r} {float(y)!r} {float(z)!r}" for x, y, z in t),
            "endloop",
            "endfacet",
        ]
    path.write_text("\n".join([*lines, "endsolid cube"]) + "\n")
    return path


def ply(path: Path, vertex_rgb: np.ndarray | None = None, face_rgb: np.ndarray | None = None) -> Path:
    """The cube as ASCII PLY, with uchar vertex or face colours when given."""
    header = [
        "ply",
        "format ascii 1.0",
        f"element vertex {len(CUBE_V)}",
        "property float x",
        "property float y",
        "property float z",
    ]
    if vertex_rgb is not None:
        header += ["property uchar red", "property uchar green", "property uchar blue"]
    header += [f"element face {len(CUBE_F)}", "property list uchar int vertex_indices"]
    if face_rgb is not None:
        header += ["property uchar red", "property uchar green", "property uchar blue"]
    rows = [" ".join(map(str, [*v, *([] if vertex_rgb is None else vertex_rgb[i])])) for i, v in enumerate(CUBE_V)]
    for j, face in enumerate(CUBE_F):
        rows.append(" ".join(map(str, [3, *(i - 1 for i in face), *([] if face_rgb is None else face_rgb[j])])))
    path.write_text("\n".join([*header, "end_header", *rows]) + "\n")
    return path


def dae(path: Path, nodes: Sequence[tuple[np.ndarray, str]], texture: str | None = None) -> Path:
    """A COLLADA file with the cube instanced once per node (a (4, 4) matrix, a material): material
    "red" (diffuse 1 0 0), "blue" (0 0 1), "skin" (``texture`` through a sampler, UVs CUBE_UV), or
    "broken", whose sampler names a surface that is not there (as in a real robot's foot mesh)."""
    floats = " ".join(str(c) for v in CUBE_V for c in v)
    uvs = " ".join(str(c) for v in CUBE_UV for c in v)
    p = " ".join(str(i - 1) for face in CUBE_F for i in face)
    colour = "<effect id='{0}-fx'><profile_COMMON><technique sid='t'><lambert><diffuse><color>{1}</color></diffuse></lambert></technique></profile_COMMON></effect>"
    effects = [
        colour.format("red", "1 0 0 1"),
        colour.format("blue", "0 0 1 1"),
        "<effect id='broken-fx'><profile_COMMON>"
        "<newparam sid='broken-sampler'><sampler2D><source>no-such-surface</source></sampler2D></newparam>"
        "<technique sid='t'><lambert><diffuse><texture texture='broken-sampler' texcoord='UV'/></diffuse></lambert></technique>"
        "</profile_COMMON></effect>",
    ]
    images = ""
    if texture is not None:
        images = f"<library_images><image id='skin-img'><init_from>{texture}</init_from></image></library_images>"
        effects.append(
            "<effect id='skin-fx'><profile_COMMON>"
            "<newparam sid='skin-surface'><surface type='2D'><init_from>skin-img</init_from></surface></newparam>"
            "<newparam sid='skin-sampler'><sampler2D><source>skin-surface</source></sampler2D></newparam>"
            "<technique sid='t'><lambert><diffuse><texture texture='skin-sampler' texcoord='UV'/></diffuse></lambert></technique>"
            "</profile_COMMON></effect>"
        )
    materials = "".join(
        f"<material id='{m}'><instance_effect url='#{m}-fx'/></material>" for m in ("red", "blue", "skin", "broken")
    )
    scene_nodes = []
    for i, (T, material) in enumerate(nodes):
        matrix = " ".join(repr(float(c)) for c in np.asarray(T).reshape(-1))  # COLLADA matrices are row-major
        scene_nodes.append(
            f"<node id='n{i}'><matrix>{matrix}</matrix><instance_geometry url='#cube'><bind_material><technique_common>"
            f"<instance_material symbol='m' target='#{material}'><bind_vertex_input semantic='UV' input_semantic='TEXCOORD' input_set='0'/>"
            "</instance_material></technique_common></bind_material></instance_geometry></node>"
        )
    text = f"""<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
<asset><unit meter="1"/><up_axis>Z_UP</up_axis></asset>
{images}
<library_effects>{"".join(effects)}</library_effects>
<library_materials>{materials}</library_materials>
<library_geometries><geometry id="cube"><mesh>
<source id="pos"><float_array id="pos-a" count="24">{floats}</float_array><technique_common>
<accessor source="#pos-a" count="8" stride="3"><param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/></accessor>
</technique_common></source>
<source id="uv"><float_array id="uv-a" count="16">{uvs}</float_array><technique_common>
<accessor source="#uv-a" count="8" stride="2"><param name="S" type="float"/><param name="T" type="float"/></accessor>
</technique_common></source>
<vertices id="verts"><input semantic="POSITION" source="#pos"/></vertices>
<triangles material="m" count="12"><input semantic="VERTEX" source="#verts" offset="0"/>
<input semantic="TEXCOORD" source="#uv" offset="0" set="0"/><p>{p}</p></triangles>
</mesh></geometry></library_geometries>
<library_visual_scenes><visual_scene id="s">{"".join(scene_nodes)}</visual_scene></library_visual_scenes>
<scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
"""
    path.write_text(text)
    return path
