"""The values a drawn part is made of: a shape or triangles, its pose in the link and its colour.

Backend-neutral: no meshcat, no trimesh. A shape keeps URDF's own frame (a cylinder or capsule
runs along its z axis); triangles are in the mesh's frame, already scaled. The viewer
(:mod:`kinfk.view.scene`) turns a :class:`Part` into meshcat objects, export
(:mod:`kinfk.parts.export`) into a ``trimesh.Trimesh``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from ..model import readonly

DEFAULT_RGBA = (0.7, 0.7, 0.72, 1.0)  # drawn when a visual has no colour of its own
COLLISION_RGBA = (0.85, 0.45, 0.1, 0.6)  # every collision part: see-through orange

ShapeKind = Literal["box", "sphere", "cylinder", "capsule"]


@dataclass(frozen=True)
class Shape:
    """A URDF primitive in its own frame: ``size`` is a box's (x, y, z) extents, a sphere's
    (radius,), a cylinder's or capsule's (radius, length) along z, the caps of a capsule adding
    the radius at each end (metres)."""

    kind: ShapeKind
    size: tuple[float, ...]

    def extent(self) -> tuple[np.ndarray, np.ndarray]:
        """Lowest and highest corner (3,) of the shape's axis-aligned box in its own frame."""
        if self.kind == "box":
            half = np.abs(np.asarray(self.size, dtype=float)) / 2
        elif self.kind == "sphere":
            half = np.full(3, abs(float(self.size[0])))
        else:
            radius, length = (abs(float(s)) for s in self.size)
            half = np.array([radius, radius, length / 2 + (radius if self.kind == "capsule" else 0.0)])
        return -half, half


@dataclass(frozen=True, eq=False)
class Triangles:
    """One mesh file's triangles at one scale, one object however many parts draw it (compared
    and hashed by identity, so a backend can convert it once).

    Attributes:
        vertices: (n, 3) float64 positions in the mesh's frame (metres), read-only.
        faces: (m, 3) int64 indices into ``vertices``, wound counter-clockwise seen from outside.
        colors_rgb8: (n, 3) uint8 RGB per vertex (the file's own), or None: the part's colour.
        flat: drawn flat-shaded (each triangle's own normal), as :mod:`kinfk.parts.mesh_files` decides.
    """

    vertices: np.ndarray
    faces: np.ndarray
    colors_rgb8: np.ndarray | None
    flat: bool

    def __post_init__(self) -> None:
        vertices = readonly(self.vertices)
        faces = readonly(self.faces, np.int64)
        assert vertices.ndim == 2 and vertices.shape[1] == 3 and len(vertices) > 0, vertices.shape
        assert faces.ndim == 2 and faces.shape[1] == 3, faces.shape
        object.__setattr__(self, "vertices", vertices)
        object.__setattr__(self, "faces", faces)
        if self.colors_rgb8 is not None:
            colors = readonly(self.colors_rgb8, np.uint8)
            assert colors.shape == vertices.shape, "colors_rgb8 must be (n, 3) like vertices"
            object.__setattr__(self, "colors_rgb8", colors)

    def extent(self) -> tuple[np.ndarray, np.ndarray]:
        """Lowest and highest corner (3,) of the vertices."""
        return self.vertices.min(axis=0), self.vertices.max(axis=0)


@dataclass(frozen=True)
class Part:
    """One drawable: a shape or triangles, placed at ``T_link_part`` (4, 4), in colour ``rgba``.

    Attributes:
        name: ``visual_i`` or ``collision_i``, i the element's place among the link's.
        geometry: what is drawn, in the part's frame.
        rgba: (red, green, blue, alpha) in [0, 1]: the URDF material's, or the mesh file's own
            single colour with the material's alpha; white when ``geometry`` has per-vertex colours.
        T_link_part: (4, 4) the element's ``<origin>`` (read-only).
        corners_link: (8, 3) the corners of the geometry's axis-aligned box, in the link frame
            (read-only, worked out from ``geometry``).
    """

    name: str
    geometry: Shape | Triangles
    rgba: tuple[float, float, float, float]
    T_link_part: np.ndarray
    corners_link: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        T = readonly(self.T_link_part)
        assert T.shape == (4, 4), T.shape
        object.__setattr__(self, "T_link_part", T)
        low, high = self.geometry.extent()
        object.__setattr__(self, "corners_link", readonly(box_corners(low, high, T)))


def box_corners(low: np.ndarray, high: np.ndarray, T_a_b: np.ndarray) -> np.ndarray:
    """The 8 corners (8, 3) of the box ``low``..``high`` (3,) given in frame b, in frame a."""
    picks = np.array([[i & 1, (i >> 1) & 1, (i >> 2) & 1] for i in range(8)], dtype=bool)
    corners_b = np.where(picks, np.asarray(high, dtype=float), np.asarray(low, dtype=float))
    return np.asarray(corners_b @ T_a_b[:3, :3].T + T_a_b[:3, 3])
