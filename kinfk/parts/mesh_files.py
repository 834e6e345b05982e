"""Mesh files -> triangle arrays with colours, as compact as the page can draw them (through trimesh).

A file's triangles are gathered from every part of its scene graph, each placed by its node's
transform, and their corners merged into shared vertices where position and colour agree. Most
robot meshes (CAD exports, STL) are flat-shaded: their normals are the faces' own, so every corner
is a vertex of its own in the file. Drawn flat (``MeshArrays.flat``), their positions merge fully
and the page takes each triangle's normal from the triangle: four to six times fewer vertices, the
same look. So are files whose shared vertices would smooth the shading over sharp edges (a cube
of 8 corners, with no normals of its own). A smooth-shaded file keeps its vertices apart where its
normals differ, and the page smooths over the rest.

Colours come from the file where it has them: vertex or face colours, a texture sampled at each
vertex's UV (times the material's colour factor, as glTF and three.js's MTL loader combine them),
a texture's mean colour when there are no UVs, or the material's main colour (MTL ``Kd``, glTF
``baseColorFactor``). A file with one colour throughout hands it over as ``MeshArrays.color`` and
sends no per-vertex colours at all. Textures themselves are not sent: a page carries colours per
vertex, which keeps it small (a robot's textures are mostly colour swatches).

A mesh file is opened only when it is a regular file (never waited on: a FIFO is refused), and
the files it names in turn are read through :class:`kinfk.parts.mesh_resolver.ConfinedResolver`,
from the folders the mesh itself may be read from (:class:`kinfk.urdf.meshes.Folders`).
"""

from __future__ import annotations

import io
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import trimesh

from ..urdf.meshes import LFS_REASON, NOT_REGULAR, Folders, is_lfs_pointer, open_regular
from . import dae_repair
from .mesh_resolver import ConfinedResolver

DEFAULT_RGB8 = (179, 179, 184)  # a part without colours in a file whose other parts have them (part.DEFAULT_RGBA)
FLAT_DOT = 0.999  # a corner whose normal is within ~2.5 degrees of its face's is flat-shaded
SHARP_DOT = np.cos(np.radians(30))  # a corner further than 30 degrees from its face's smooths over an edge
SHARP_SHARE = 0.1  # a file with more such corners than this has no normals worth keeping (a cube's 8 shared corners)
_NORMAL_DECIMALS = 3  # smooth files: corners whose normals agree to this many decimals share a vertex


@dataclass(frozen=True)
class MeshArrays:
    """One mesh file's triangles, scaled, in the mesh's own frame (metres).

    Attributes:
        vertices: (n, 3) float64 positions.
        faces: (m, 3) int64 indices into ``vertices``, wound counter-clockwise seen from outside
            (reversed under a mirroring scale, so that a mirrored part is not drawn inside out).
        colors: (n, 3) uint8 RGB per vertex, or None when the file has one colour or none.
        color: (3,) float RGB in [0, 1] of the whole file when it has exactly one, else None.
        flat: draw flat-shaded (normals from each triangle); False keeps the file's smooth shading.
    """

    vertices: np.ndarray
    faces: np.ndarray
    colors: np.ndarray | None
    color: np.ndarray | None
    flat: bool


def load_mesh(path: Path, scale: tuple[float, float, float], folders: Folders | None = None) -> MeshArrays | str:
    """The triangles of the mesh file at ``path`` times ``scale`` (3,), or a one-line reason it
    cannot be drawn (never an exception: one bad mesh must not stop a robot from drawing).
    ``folders``: where the files it names (buffers, materials, textures) may be read from (None:
    below its own folder, as trimesh reads them)."""
    try:
        with open_regular(path) as handle:  # a FIFO would block trimesh's open for ever, a device never end
            data = handle.read()
    except (OSError, ValueError) as err:
        missing = isinstance(err, FileNotFoundError) or getattr(err, "strerror", "") == NOT_REGULAR
        return NOT_REGULAR if missing else f"cannot be read ({one_line(err)})"
    if is_lfs_pointer(data):  # trimesh would say something about the format, or read a text pointer as no triangles
        return LFS_REASON
    resolver = ConfinedResolver(path.parent, folders or Folders((path.parent.resolve(),)))
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            # process=False: trimesh's merging keeps vertices apart by UV, which a page without
            # textures does not need; merging is done here. (trimesh 5 still merges the meshes
            # of a scene, a DAE or GLB, keeping their normals: flat still tells from smooth.)
            kind = path.suffix.lower().lstrip(".")
            loaded = trimesh.load(io.BytesIO(data), file_type=kind, resolver=resolver, process=False)
    except Exception as err:  # trimesh raises many types for bad files
        return f"trimesh cannot load it ({one_line(err)})"
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            if kind == "dae":
                loaded = _whole_dae(data, loaded, resolver)
            return _arrays(loaded, np.asarray(scale, dtype=float))
    except Exception as err:  # same: one mesh trimesh trips over is one warning, the rest of the robot still draws
        return f"cannot be drawn: trimesh fails on its geometry or colours ({one_line(err)})"


def one_line(err: Exception) -> str:
    """``Type: message`` on one line (some trimesh messages span several): warnings are one line each."""
    return " ".join(f"{type(err).__name__}: {err}".split())


@dataclass(frozen=True)
class _Corners:
    """One part's triangles corner by corner: positions (m, 3, 3), RGB (m, 3, 3) uint8 or None,
    and the file's normals (m, 3, 3), in the file's frame."""

    positions: np.ndarray
    colors: np.ndarray | None
    normals: np.ndarray
    dots: np.ndarray  # (m, 3): cosine between each corner's normal and its face's
    dropped: int  # triangles left out: an index out of range or a corner not finite


def _arrays(loaded: Any, scale: np.ndarray) -> MeshArrays | str:
    """:func:`load_mesh` once trimesh has read the file."""
    parts = [_corners(mesh, T) for mesh, T in _placed(loaded)]
    dropped = sum(p.dropped for p in parts)
    parts = [p for p in parts if len(p.positions)]
    if not parts and dropped:
        return f"no triangles to draw: all {dropped} have a corner that is NaN, infinite or missing"
    if not parts:
        return "no triangles in it"
    positions = np.concatenate([p.positions for p in parts]).reshape(-1, 3)
    normals = np.concatenate([p.normals for p in parts]).reshape(-1, 3)
    dots = np.concatenate([p.dots.reshape(-1) for p in parts])
    flat = bool(np.mean(dots >= FLAT_DOT) >= 0.5 or np.mean(dots < SHARP_DOT) > SHARP_SHARE)
    colors: np.ndarray | None = None
    if any(p.colors is not None for p in parts):
        fill = np.array(DEFAULT_RGB8, dtype=np.uint8)
        colors = np.concatenate([p.colors if p.colors is not None else np.broadcast_to(fill, p.positions.shape) for p in parts])
        colors = colors.reshape(-1, 3)
    keys = [positions + 0.0]  # + 0.0 makes -0.0 equal to 0.0
    if not flat:
        keys.append(np.round(normals, _NORMAL_DECIMALS) + 0.0)
    if colors is not None:
        keys.append(colors.astype(float))
    vertices, faces = _merge(np.hstack(keys), 3)
    if not len(faces):
        return f"no triangles to draw: all {len(positions) // 3} have two corners in one place"
    vertex_colors = None if colors is None else vertices[:, -3:].astype(np.uint8)
    vertices = vertices[:, :3] * scale
    if np.prod(np.sign(scale)) < 0:  # mirrored: keep the triangles wound outwards
        faces = faces[:, ::-1]
    single = None
    if vertex_colors is not None and (vertex_colors == vertex_colors[0]).all():
        single, vertex_colors = vertex_colors[0] / 255.0, None
    return MeshArrays(np.ascontiguousarray(vertices), np.ascontiguousarray(faces), vertex_colors, single, flat)


def _whole_dae(data: bytes, loaded: Any, resolver: ConfinedResolver) -> Any:
    """``loaded``, or the file (``data``) read again without the broken materials that made
    pycollada drop some of its geometry (:mod:`kinfk.parts.dae_repair`)."""
    if not dae_repair.lost_geometry(data, len(_placed(loaded))):
        return loaded
    repaired = dae_repair.reload_without_broken_materials(data, resolver)
    return repaired if repaired is not None and len(_placed(repaired)) > len(_placed(loaded)) else loaded


def _merge(rows: np.ndarray, corners_per_face: int) -> tuple[np.ndarray, np.ndarray]:
    """Unique ``rows`` (k, c) float64 as vertices and faces indexing them (k / 3, 3); faces that
    collapse (two corners on one vertex) are dropped, drawing nothing."""
    rows = np.ascontiguousarray(rows, dtype=np.float64)
    # rows hashed to one uint64 each (FNV-1a over their 64-bit words) sort 2-3 times faster than
    # the rows themselves; kept only if no two different rows share a hash, which is checked
    words = rows.view(np.uint64)
    hashed = np.full(len(rows), 0xCBF29CE484222325, dtype=np.uint64)
    for k in range(words.shape[1]):
        hashed = (hashed ^ words[:, k]) * np.uint64(0x100000001B3)
    _, first, inverse = np.unique(hashed, return_index=True, return_inverse=True)
    inverse = inverse.reshape(-1)
    if not np.array_equal(rows[first][inverse], rows):  # a collision: sort the rows themselves
        as_bytes = rows.view(np.dtype((np.void, rows.dtype.itemsize * rows.shape[1]))).reshape(-1)
        _, first, inverse = np.unique(as_bytes, return_index=True, return_inverse=True)
        inverse = inverse.reshape(-1)
    faces = inverse.reshape(-1, corners_per_face).astype(np.int64)
    whole = (faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 0] != faces[:, 2])
    return rows[first], faces[whole]


def _placed(loaded: Any) -> list[tuple[trimesh.Trimesh, np.ndarray]]:
    """Every triangle mesh in what trimesh loaded, with the (4, 4) transform placing it in the file."""
    if isinstance(loaded, trimesh.Trimesh):
        return [(loaded, np.eye(4))]
    if not isinstance(loaded, trimesh.Scene):
        return []  # a point cloud or a path: no triangles
    out = []
    for node in loaded.graph.nodes_geometry:
        T, name = loaded.graph[node]
        mesh = loaded.geometry.get(name)
        if isinstance(mesh, trimesh.Trimesh):
            out.append((mesh, np.asarray(T, dtype=float)))
    return out


def _corners(mesh: trimesh.Trimesh, T: np.ndarray) -> _Corners:
    """``mesh``'s triangles corner by corner, placed by ``T`` (4, 4); triangles with an index out
    of range or a non-finite corner are left out (three.js would draw garbage or nothing)."""
    vertices = np.asarray(mesh.vertices, dtype=float).reshape(-1, 3)
    faces = np.asarray(mesh.faces, dtype=np.int64).reshape(-1, 3)
    keep: np.ndarray = np.asarray(((faces >= 0) & (faces < len(vertices))).all(axis=1))
    keep[keep] = np.isfinite(vertices).all(axis=1)[faces[keep]].all(axis=1)
    faces = faces[keep]
    rgb = _vertex_colors(mesh, faces, keep) if len(faces) else None
    normals = _normals(mesh, vertices)
    d = np.cross(vertices[faces[:, 1]] - vertices[faces[:, 0]], vertices[faces[:, 2]] - vertices[faces[:, 0]])
    length = np.linalg.norm(d, axis=1, keepdims=True)
    face_n = np.divide(d, length, out=np.zeros_like(d), where=length > 0)
    dots = np.einsum("fcj,fj->fc", normals[faces], face_n)
    R, t = T[:3, :3], T[:3, 3]
    positions = vertices[faces] @ R.T + t
    corner_normals = normals[faces] @ R.T
    if np.linalg.det(R) < 0:  # a mirroring node in the file's own scene graph: keep the winding outwards
        positions, corner_normals, dots = positions[:, ::-1], corner_normals[:, ::-1], dots[:, ::-1]
        rgb = None if rgb is None else rgb[:, ::-1]
    return _Corners(positions, rgb, corner_normals, dots, int(len(keep) - len(faces)))


def _normals(mesh: trimesh.Trimesh, vertices: np.ndarray) -> np.ndarray:
    """Unit normal (n, 3) per vertex: the file's own when it has them (trimesh keeps them when it
    does not process the mesh), else the average of the faces sharing the vertex; zero when unknown."""
    try:
        normals = np.asarray(mesh.vertex_normals, dtype=float)
    except Exception:  # a mesh trimesh cannot work normals out for: treated as flat by its faces below
        normals = np.zeros_like(vertices)
    if normals.shape != vertices.shape or not np.isfinite(normals).all():
        normals = np.zeros_like(vertices)
    length = np.linalg.norm(normals, axis=1, keepdims=True)
    unit: np.ndarray = np.divide(normals, length, out=np.zeros_like(normals), where=length > 0)
    return unit


def _vertex_colors(mesh: trimesh.Trimesh, faces: np.ndarray, keep: np.ndarray) -> np.ndarray | None:
    """RGB (m, 3, 3) uint8 at each corner of ``faces`` (the rows ``keep`` of the mesh's faces) from
    the file's colours; None when it has none."""
    visual: Any = mesh.visual
    if visual is None or not visual.defined:
        return None
    if visual.kind == "texture":
        return _texture_colors(visual, len(mesh.vertices), faces)
    if visual.kind == "face":
        face_colors = np.asarray(visual.face_colors)[:, :3].astype(np.uint8)
        if len(face_colors) != len(keep):
            return None
        return np.repeat(face_colors[keep][:, None, :], 3, axis=1)
    vertex_colors = np.asarray(visual.vertex_colors)[:, :3].astype(np.uint8)
    return vertex_colors[faces] if len(vertex_colors) == len(mesh.vertices) else None


def _texture_colors(visual: Any, n: int, faces: np.ndarray) -> np.ndarray | None:
    """A texture sampled at each vertex's UV times the material's colour, per corner; with no
    UVs, the texture's mean colour; with no image, the material's main colour (None: no colour)."""
    material = getattr(visual, "material", None)
    image = _image(material)
    factor = _main_color(material)
    uv = getattr(visual, "uv", None)
    if image is not None:
        tint = np.ones(3) if factor is None else factor
        if uv is not None and np.shape(uv) == (n, 2) and np.isfinite(uv).all():
            sampled = np.asarray(trimesh.visual.color.uv_to_color(np.asarray(uv, dtype=float), image))[:, :3]
            per_vertex = np.round(sampled * tint).astype(np.uint8)
            per_corner: np.ndarray = per_vertex[faces]
            return per_corner
        return _tile(np.round(image_mean_rgb(image) * tint), faces)
    return None if factor is None else _tile(np.round(factor * 255), faces)


def image_mean_rgb(image: Any) -> np.ndarray:
    """The mean colour (3,) of a PIL image, 0..255 (not rounded): a texture drawn as one colour.
    From each band's histogram (PIL's ImageStat): no float copy of the pixels, which for a small
    file of a large image would be gigabytes."""
    from PIL import ImageStat

    return np.array(ImageStat.Stat(image.convert("RGB")).mean, dtype=float)


def _tile(rgb: np.ndarray, faces: np.ndarray) -> np.ndarray:
    return np.broadcast_to(np.asarray(rgb, dtype=np.uint8), (*faces.shape, 3)).copy()


def _image(material: Any) -> Any:
    """The colour texture (a PIL image) of a material, or None."""
    if isinstance(material, trimesh.visual.material.PBRMaterial):
        return material.baseColorTexture
    return getattr(material, "image", None)


def _main_color(material: Any) -> np.ndarray | None:
    """RGB in [0, 1] standing for a whole material: a PBR material's baseColorFactor, an MTL's
    ``Kd``, or trimesh's ``main_color`` for any other kind; None when the file gives none."""
    if isinstance(material, trimesh.visual.material.PBRMaterial):
        # not main_color: for a PBR material without a factor that is trimesh's grey, not the file's
        found = material.baseColorFactor
    elif isinstance(material, trimesh.visual.material.SimpleMaterial):
        # trimesh fills a missing Kd with its grey (0.4), which would darken a texture to 40 %;
        # its OBJ reader keeps the MTL's own keys, so "kd" tells whether the file said it
        found = material.diffuse if "kd" in getattr(material, "kwargs", {}) else None
    else:
        found = getattr(material, "main_color", None)
    if found is None or np.shape(found) not in ((3,), (4,)):
        return None
    return np.asarray(trimesh.visual.color.to_float(np.asarray(found)), dtype=float)[:3]
