"""Drawn parts -> meshcat scene objects: shapes, meshes and materials.

Pure conversion, no kinematics and no server: the backend-neutral parts of each link's visuals
(or collisions), read by :mod:`kinfk.parts.build`, become :class:`Part` objects holding meshcat
geometry and material, placed by their own ``origin`` in the link frame. A mesh file's triangles
are packed by :mod:`kinfk.view.mesh_geometry` once per file and scale, however many visuals name
them. Only :mod:`kinfk.view.viewer` imports this module.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import meshcat.geometry as mg
import numpy as np
import trimesh

from .. import parts, transforms
from ..model import Link, RobotModel
from ..parts.part import box_corners as box_corners
from ..urdf import meshes
from ..urdf.packages import PackageSearch
from .mesh_geometry import MeshGeometry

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
            low, high = _extent(self.geometry)
            corners = box_corners(low, high, self.T_link_part)
        corners = np.array(corners, dtype=float)
        assert corners.shape == (8, 3), corners.shape
        corners.flags.writeable = False
        object.__setattr__(self, "corners_link", corners)


def _extent(geometry: mg.Geometry) -> tuple[np.ndarray, np.ndarray]:
    """Lowest and highest corner (3,) of ``geometry`` in its own frame (three.js cylinders along y)."""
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
    where: PackageSearch,
    warn: list[str],
    access: meshes.MeshAccess | None = None,
) -> list[Part]:
    """Drawables of ``link``'s visuals (or collisions); problems go to ``warn`` as one-line messages.
    ``where``: the package search; ``access``: the folders mesh files may be read from besides the robot's (None: only the robot's)."""
    return [meshcat_part(part) for part in parts.link_parts(model, link, collision, where, warn, access)]


def meshcat_part(part: parts.Part) -> Part:
    """The meshcat geometry and material of one drawn part, with its bounding-box corners."""
    geometry = part.geometry
    T_part_drawn = np.eye(4)
    drawn: mg.Geometry
    if isinstance(geometry, parts.Triangles):
        drawn = _mesh_geometry(geometry)
        material = _mesh_material(part.rgba, geometry.flat, vertex_colors=geometry.colors_rgb8 is not None)
    elif geometry.kind == "box":
        drawn, material = mg.Box(list(geometry.size)), lambert(part.rgba)
    elif geometry.kind == "sphere":
        drawn, material = mg.Sphere(geometry.size[0]), lambert(part.rgba)
    elif geometry.kind == "cylinder":
        radius, length = geometry.size
        drawn, material, T_part_drawn = mg.Cylinder(length, radius), lambert(part.rgba), _Y_TO_Z
    else:
        assert geometry.kind == "capsule", geometry.kind
        radius, length = geometry.size
        capsule = trimesh.creation.capsule(height=length, radius=radius)
        drawn, material = mg.TriangularMeshGeometry(capsule.vertices, capsule.faces), lambert(part.rgba)
    return Part(part.name, drawn, material, part.T_link_part @ T_part_drawn, part.corners_link)


@functools.lru_cache(maxsize=64)
def _mesh_geometry(triangles: parts.Triangles) -> MeshGeometry:
    """One meshcat geometry per file and scale (``triangles`` is one object for them: its identity
    is the key), so the viewer sends a mesh named twice once."""
    return MeshGeometry(triangles.vertices, triangles.faces, triangles.colors_rgb8)


def lambert(rgba: tuple[float, float, float, float], vertex_colors: bool = False) -> mg.MeshLambertMaterial:
    r, g, b, a = (min(max(float(c), 0.0), 1.0) for c in rgba)
    color = (round(r * 255) << 16) + (round(g * 255) << 8) + round(b * 255)
    return mg.MeshLambertMaterial(
        color=0xFFFFFF if vertex_colors else color, opacity=a, transparent=a < 1.0, vertexColors=vertex_colors
    )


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
