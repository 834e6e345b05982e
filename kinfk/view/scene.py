"""URDF geometry -> meshcat scene objects: shapes, meshes (through trimesh) and materials.

Pure conversion, no kinematics and no server: each link's visuals (or collisions) become
:class:`Part` objects placed by their own ``origin`` in the link frame. trimesh and meshcat are
imported here, and only this module and :mod:`kinfk.view.viewer` import this one.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import meshcat.geometry as mg
import numpy as np
import trimesh

from .. import transforms
from ..model import Collision, Geometry, Link, Material, RobotModel, Visual
from ..urdf import meshes

DEFAULT_RGBA = (0.7, 0.7, 0.72, 1.0)  # drawn when a visual has no colour of its own
# three.js cylinders run along y; URDF cylinders and capsules along z.
_Y_TO_Z = np.block([[transforms.rot_x(np.pi / 2), np.zeros((3, 1))], [np.zeros((1, 3)), np.ones((1, 1))]])


@dataclass(frozen=True)
class Part:
    """One drawable: meshcat geometry and material, placed at ``T_link_part`` (4, 4).

    ``corners_link`` (8, 3), read-only: the corners of the part's axis-aligned bounding box in its
    own frame, mapped into the link frame by ``T_link_part`` (metres). Left out, it is worked out
    from ``geometry`` (a box, sphere, cylinder or triangle mesh); other geometries must pass it.
    """

    name: str
    geometry: mg.Geometry
    material: mg.Material
    T_link_part: np.ndarray
    corners_link: np.ndarray = field(default_factory=lambda: np.empty((0, 3)))

    def __post_init__(self) -> None:
        corners = self.corners_link
        if corners.shape == (0, 3):
            low, high = _extent(self.geometry, None)
            corners = box_corners(low, high, self.T_link_part)
        corners = np.array(corners, dtype=float)
        assert corners.shape == (8, 3), corners.shape
        corners.flags.writeable = False
        object.__setattr__(self, "corners_link", corners)


def box_corners(low: np.ndarray, high: np.ndarray, T_a_b: np.ndarray) -> np.ndarray:
    """The 8 corners (8, 3) of the box ``low``..``high`` (3,) given in frame b, in frame a."""
    picks = np.array([[i & 1, (i >> 1) & 1, (i >> 2) & 1] for i in range(8)], dtype=bool)
    corners_b = np.where(picks, np.asarray(high, dtype=float), np.asarray(low, dtype=float))
    return np.asarray(corners_b @ T_a_b[:3, :3].T + T_a_b[:3, 3])


def _extent(geometry: mg.Geometry, urdf: Geometry | None) -> tuple[np.ndarray, np.ndarray]:
    """Lowest and highest corner (3,) of ``geometry`` in its own frame (three.js cylinders along y);
    a capsule's from its URDF sizes, exact where its float32 vertices are not."""
    if urdf is not None and urdf.kind == "capsule":
        radius, length = urdf.size
        half = np.array([radius, radius, length / 2 + radius])
        return -half, half
    if isinstance(geometry, mg.Box):
        half = np.abs(np.asarray(geometry.lengths, dtype=float)) / 2
        return -half, half
    if isinstance(geometry, mg.Sphere):
        r = abs(float(geometry.radius))
        return np.full(3, -r), np.full(3, r)
    if isinstance(geometry, mg.Cylinder):
        r, h = max(abs(geometry.radiusTop), abs(geometry.radiusBottom)), abs(geometry.height) / 2
        return np.array([-r, -h, -r]), np.array([r, h, r])
    if isinstance(geometry, mg.TriangularMeshGeometry):
        vertices = np.asarray(geometry.vertices, dtype=float)
        return vertices.min(axis=0), vertices.max(axis=0)
    raise TypeError(f"no extent known for {type(geometry).__name__}; pass corners_link")


def link_parts(model: RobotModel, link: Link, collision: bool, packages: Mapping[str, str], warn: list[str]) -> list[Part]:
    """Drawables of ``link``'s visuals (or collisions); problems go to ``warn`` as one-line messages."""
    items: Sequence[Visual | Collision] = link.collisions if collision else link.visuals
    parts = []
    for i, item in enumerate(items):
        rgba = _rgba(model, item.material) if isinstance(item, Visual) else (0.85, 0.45, 0.1, 0.6)
        made = _geometry(model.file, link.name, item.geometry, rgba, packages, warn)
        if made is not None:
            geometry, material, T_offset = made
            T_link_part = item.origin @ T_offset
            low, high = _extent(geometry, item.geometry)
            name = f"{'collision' if collision else 'visual'}_{i}"
            parts.append(Part(name, geometry, material, T_link_part, box_corners(low, high, T_link_part)))
    return parts


def _rgba(model: RobotModel, material: Material | None) -> tuple[float, float, float, float]:
    if material is None:
        return DEFAULT_RGBA
    if material.rgba is not None:
        return material.rgba
    defined = model.materials.get(material.name)
    return defined.rgba if defined is not None and defined.rgba is not None else DEFAULT_RGBA


def lambert(rgba: tuple[float, float, float, float], vertex_colors: bool = False) -> mg.MeshLambertMaterial:
    r, g, b, a = (min(max(float(c), 0.0), 1.0) for c in rgba)
    color = (round(r * 255) << 16) + (round(g * 255) << 8) + round(b * 255)
    return mg.MeshLambertMaterial(
        color=0xFFFFFF if vertex_colors else color, opacity=a, transparent=a < 1.0, vertexColors=vertex_colors
    )


def _geometry(
    urdf_file: str,
    link: str,
    geometry: Geometry,
    rgba: tuple[float, float, float, float],
    packages: Mapping[str, str],
    warn: list[str],
) -> tuple[mg.Geometry, mg.Material, np.ndarray] | None:
    eye = np.eye(4)
    if geometry.kind == "box":
        return mg.Box(list(geometry.size)), lambert(rgba), eye
    if geometry.kind == "sphere":
        return mg.Sphere(geometry.size[0]), lambert(rgba), eye
    if geometry.kind == "cylinder":
        radius, length = geometry.size
        return mg.Cylinder(length, radius), lambert(rgba), _Y_TO_Z
    if geometry.kind == "capsule":
        radius, length = geometry.size
        capsule = trimesh.creation.capsule(height=length, radius=radius)
        return mg.TriangularMeshGeometry(capsule.vertices, capsule.faces), lambert(rgba), eye
    assert geometry.kind == "mesh" and geometry.filename is not None
    resolution = meshes.resolve(geometry.filename, urdf_file, packages)
    if resolution.path is None:
        looked = ", ".join(resolution.looked) or "no folder of that package"
        warn.append(
            f"{urdf_file}:{geometry.line}: link '{link}': mesh '{geometry.filename}' not found (looked at {looked}); not drawn"
        )
        return None
    loaded = load_mesh(resolution.path, geometry.scale)
    if isinstance(loaded, str):
        warn.append(f"{urdf_file}:{geometry.line}: link '{link}': mesh {resolution.path}: {loaded}; not drawn")
        return None
    vertices, faces, colors = loaded
    if colors is None:
        return mg.TriangularMeshGeometry(vertices, faces), lambert(rgba), eye
    return mg.TriangularMeshGeometry(vertices, faces, color=colors), lambert((1.0, 1.0, 1.0, rgba[3]), vertex_colors=True), eye


def load_mesh(path: Path, scale: tuple[float, float, float]) -> tuple[np.ndarray, np.ndarray, np.ndarray | None] | str:
    """Vertices (scaled), faces and per-vertex RGB colours (None when the file has none) of a mesh
    file, every part of a scene placed by its scene graph; or a one-line reason it cannot be drawn."""
    if not path.is_file():  # a FIFO would block trimesh's open for ever, a device never end
        return "not a regular file"
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            loaded = trimesh.load(str(path))
    except Exception as err:  # trimesh raises many types for bad files
        return f"trimesh cannot load it ({_one_line(err)})"
    try:
        return _arrays(loaded, scale)
    except Exception as err:  # same: one mesh trimesh trips over is one warning, the rest of the robot still draws
        return f"cannot be drawn: trimesh fails on its geometry or colours ({_one_line(err)})"


def _arrays(loaded: Any, scale: tuple[float, float, float]) -> tuple[np.ndarray, np.ndarray, np.ndarray | None] | str:
    """:func:`load_mesh` once trimesh has read the file: its triangles merged into one array set."""
    found: list[Any] = loaded.dump() if isinstance(loaded, trimesh.Scene) else [loaded]
    parts: list[trimesh.Trimesh] = [p for p in found if isinstance(p, trimesh.Trimesh) and len(p.faces)]
    if not parts:
        return "no triangles in it"
    vertices: list[np.ndarray] = []
    faces: list[np.ndarray] = []
    colors: list[np.ndarray | None] = []
    offset, any_color = 0, False
    for part in parts:
        part_colors = _vertex_colors(part)
        if part_colors is not None and part_colors.shape[0] != len(part.vertices):  # face colours: split vertices
            part = part.copy()
            part.unmerge_vertices()
            part_colors = _vertex_colors(part)
        any_color |= part_colors is not None
        vertices.append(np.asarray(part.vertices) * np.asarray(scale))
        faces.append(np.asarray(part.faces) + offset)
        colors.append(part_colors)
        offset += len(part.vertices)
    if not any_color:
        return np.vstack(vertices), np.vstack(faces), None
    filled = [c if c is not None else np.tile(DEFAULT_RGBA[:3], (len(v), 1)) for c, v in zip(colors, vertices, strict=True)]
    return np.vstack(vertices), np.vstack(faces), np.vstack(filled)


def _one_line(err: Exception) -> str:
    """``Type: message`` on one line (some trimesh messages span several): warnings are one line each."""
    return " ".join(f"{type(err).__name__}: {err}".split())


def _vertex_colors(mesh: trimesh.Trimesh) -> np.ndarray | None:
    """RGB per vertex in [0, 1], from vertex or face colours, a texture, or a material's main colour."""
    visual: Any = mesh.visual
    if visual is None or not visual.defined:
        return None
    if visual.kind == "texture":
        return _texture_colors(mesh, visual)
    if visual.kind == "face":
        return _face_to_vertex(mesh)
    return np.asarray(visual.vertex_colors[:, :3], dtype=float) / 255.0


def _texture_colors(mesh: trimesh.Trimesh, visual: Any) -> np.ndarray | None:
    """RGB per vertex sampled from the texture at each vertex's UV, else the material's main colour
    over the whole part (None when it has none either).

    Not ``visual.to_color()``: it wraps the samples in a ColorVisuals tied to no mesh, and when there
    is nothing to sample (an OBJ + MTL with a Kd colour and no ``vt`` lines, a ``map_Kd`` file that is
    missing) that one holds no colours at all, and reading its ``vertex_colors`` raises TypeError:
    trimesh (5.2.5 here) then tiles its default colour ``(None, 1)`` times, having no mesh to count."""
    n = len(mesh.vertices)
    material = getattr(visual, "material", None)
    uv = getattr(visual, "uv", None)
    if material is not None and uv is not None and len(uv) == n:
        sampled = material.to_color(uv)  # (n, 4) uint8 from the image; None or one colour when there is no image
        if sampled is not None and np.shape(sampled) == (n, 4):
            return np.asarray(sampled[:, :3], dtype=float) / 255.0
    main = _main_color(material)
    return None if main is None else np.tile(main, (n, 1))


def _main_color(material: Any) -> np.ndarray | None:
    """RGB in [0, 1] standing for a whole material: a PBR material's baseColorFactor, a simple one's
    diffuse (Kd), or trimesh's ``main_color`` for any other kind; None when there is none."""
    if isinstance(material, trimesh.visual.material.PBRMaterial):
        # not main_color: for a PBR material without a factor that is trimesh's grey, not the file's
        found = material.baseColorFactor
    elif isinstance(material, trimesh.visual.material.SimpleMaterial):
        found = material.diffuse
    else:
        found = getattr(material, "main_color", None)
    if found is None or np.shape(found) not in ((3,), (4,)):
        return None
    return np.asarray(trimesh.visual.color.to_float(np.asarray(found)), dtype=float)[:3]


def _face_to_vertex(mesh: trimesh.Trimesh) -> np.ndarray:
    """Face colours as vertex colours; exact once vertices are unmerged (3 per face)."""
    visual: Any = mesh.visual
    face_colors = np.asarray(visual.face_colors[:, :3], dtype=float) / 255.0
    if len(mesh.vertices) == 3 * len(mesh.faces):
        out = np.zeros((len(mesh.vertices), 3))
        out[mesh.faces.reshape(-1)] = face_colors.repeat(3, axis=0)
        return out
    return face_colors  # wrong length on purpose: the caller unmerges and asks again
