"""URDF geometry -> meshcat scene objects: shapes, meshes and materials.

Pure conversion, no kinematics and no server: each link's visuals (or collisions) become
:class:`Part` objects placed by their own ``origin`` in the link frame. Mesh files are read by
:mod:`kinfk.view.mesh_files` (through trimesh) and packed by :mod:`kinfk.view.mesh_geometry`,
once per file and scale however many visuals name them, only from the robot's folders (a mesh
outside them is refused unread: :mod:`kinfk.urdf.meshes`). A mesh that cannot be drawn is one line
in ``warn``; the rest of the robot draws. Only :mod:`kinfk.view.viewer` imports this module.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import meshcat.geometry as mg
import numpy as np
import trimesh

from .. import transforms
from ..model import Collision, Geometry, Link, Material, RobotModel, Visual
from ..urdf import meshes
from .mesh_files import MeshArrays, load_mesh, one_line
from .mesh_geometry import MeshGeometry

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
    if isinstance(geometry, MeshGeometry):
        return geometry.low, geometry.high  # float64, before meshcat's float32
    if isinstance(geometry, mg.TriangularMeshGeometry):
        vertices = np.asarray(geometry.vertices, dtype=float)
        return vertices.min(axis=0), vertices.max(axis=0)
    raise TypeError(f"no extent known for {type(geometry).__name__}; pass corners_link")


def link_parts(
    model: RobotModel,
    link: Link,
    collision: bool,
    packages: Mapping[str, str],
    warn: list[str],
    access: meshes.MeshAccess | None = None,
) -> list[Part]:
    """Drawables of ``link``'s visuals (or collisions); problems go to ``warn`` as one-line messages.
    ``access``: the folders mesh files may be read from besides the robot's (None: only the robot's)."""
    items: Sequence[Visual | Collision] = link.collisions if collision else link.visuals
    parts = []
    for i, item in enumerate(items):
        rgba = _rgba(model, item.material) if isinstance(item, Visual) else (0.85, 0.45, 0.1, 0.6)
        made = _geometry(model.file, link.name, item.geometry, rgba, packages, access, warn)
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
    access: meshes.MeshAccess | None,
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
    resolution = meshes.resolve(geometry.filename, urdf_file, packages, access)
    where = f"{urdf_file}:{geometry.line}: link '{link}': mesh '{geometry.filename}'"
    if resolution.refused:  # as check says it: the same whether or not the file exists
        warn.append(f"{where} is outside the folders kinfk reads meshes from ({meshes.TRUST_HINT}); not drawn")
        return None
    if resolution.error:
        warn.append(f"{where} cannot be looked for ({resolution.error}); not drawn")
        return None
    if resolution.path is None:
        looked = ", ".join(resolution.looked) or f"no folder of package '{resolution.package}'; {resolution.searched}"
        warn.append(
            f"{urdf_file}:{geometry.line}: link '{link}': mesh '{geometry.filename}' not found (looked at {looked}); not drawn"
        )
        return None
    made = mesh_geometry(resolution.path, geometry.scale, resolution.folders)
    if isinstance(made, str):
        warn.append(f"{urdf_file}:{geometry.line}: link '{link}': mesh {resolution.path}: {made}; not drawn")
        return None
    drawn, arrays = made
    if arrays.colors is not None:
        return drawn, _mesh_material((1.0, 1.0, 1.0, rgba[3]), arrays.flat, vertex_colors=True), eye
    color = rgba if arrays.color is None else (*arrays.color, rgba[3])  # the file's own colour wins
    return drawn, _mesh_material(color, arrays.flat), eye


def _mesh_material(rgba: tuple[float, ...], flat: bool, vertex_colors: bool = False) -> mg.Material:
    """Lambert as for shapes; flat-shaded meshes Phong, the one three.js material (r132) that takes
    each triangle's normal from the triangle (``flatShading``), which their merged vertices need."""
    if not flat:
        return lambert((rgba[0], rgba[1], rgba[2], rgba[3]), vertex_colors)
    r, g, b, a = (min(max(float(c), 0.0), 1.0) for c in rgba)
    color = 0xFFFFFF if vertex_colors else (round(r * 255) << 16) + (round(g * 255) << 8) + round(b * 255)
    return mg.MeshPhongMaterial(
        color=color, opacity=a, transparent=a < 1.0, vertexColors=vertex_colors, flatShading=True, shininess=10, specular=0x111111
    )


def mesh_geometry(
    path: Path, scale: tuple[float, float, float], folders: meshes.Folders | None = None
) -> tuple[MeshGeometry, MeshArrays] | str:
    """The geometry of the mesh file ``path`` at ``scale``, one object for every visual naming the
    same file at the same scale (read once; read again when the file changes on disk), or a
    one-line reason it cannot be drawn. ``folders``: where the files it names may be read from,
    as for :func:`kinfk.view.mesh_files.load_mesh`."""
    try:
        stat, resolved = path.stat(), path.resolve()
    except (OSError, RuntimeError, ValueError) as err:  # RuntimeError: a symlink loop
        return f"cannot be read ({one_line(err)})"
    key = (str(resolved), stat.st_mtime_ns, stat.st_size, stat.st_ino, tuple(float(c) for c in scale))
    return _cached_geometry(key, folders)  # the folders too: what the file names may be read or not


@functools.lru_cache(maxsize=64)
def _cached_geometry(
    key: tuple[str, int, int, int, tuple[float, ...]], folders: meshes.Folders | None
) -> tuple[MeshGeometry, MeshArrays] | str:
    path, scale = Path(key[0]), key[4]
    arrays = load_mesh(path, (scale[0], scale[1], scale[2]), folders)
    if isinstance(arrays, str):
        return arrays
    return MeshGeometry(arrays.vertices, arrays.faces, arrays.colors), arrays
