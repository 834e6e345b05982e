"""Triangle arrays -> the meshcat geometry the page draws, packed small.

meshcat's ``TriangularMeshGeometry`` sends float32 positions, uint32 indices and float32 colours
(36 bytes per vertex, and 12 per triangle). Here:

- positions go as normalized uint16 over the mesh's bounding box (6 bytes per vertex), and the
  box (scale and offset) as the mesh object's matrix, the slot meshcat gives a geometry's
  ``intrinsic_transform``; a position is off by at most 1/131,070 of the box (8 um for a metre);
- indices go as uint16 when there are fewer than 65,536 vertices (6 bytes per triangle);
- colours go as normalized uint8, exactly the file's own 8-bit values (3 bytes per vertex).

three.js takes them as they are (``BufferAttribute(array, itemSize, normalized)``, normals from
the quantized positions turned by the object's normal matrix), and meshcat's page unpacks msgpack
extension 0x14 as a Uint16Array and 0x12 as a Uint8Array.
"""

from __future__ import annotations

from typing import Any

import meshcat.geometry as mg
import numpy as np
import umsgpack

_EXT_UINT8, _EXT_UINT16, _EXT_UINT32 = 0x12, 0x14, 0x16  # meshcat's msgpack codes
_UINT16_VERTICES = 1 << 16
_UINT16_MAX = (1 << 16) - 1


class MeshGeometry(mg.TriangularMeshGeometry):
    """Triangles with optional per-vertex colours, lowered compactly.

    Args:
        vertices: (n, 3) positions (sent as float32).
        faces: (m, 3) indices into ``vertices``.
        colors_rgb8: (n, 3) uint8 RGB per vertex, or None.

    ``vertices`` (float32), ``faces`` (uint32) and ``color`` ((n, 3) float32 in [0, 1], or None)
    read as on meshcat's own class: the positions in metres, not the quantized ones. ``low`` and
    ``high`` (3,) are the lowest and highest corner of ``vertices`` as given (float64).
    """

    def __init__(self, vertices: np.ndarray, faces: np.ndarray, colors_rgb8: np.ndarray | None = None) -> None:
        given = np.asarray(vertices, dtype=float)
        assert given.ndim == 2 and len(given) > 0, "vertices must be a non-empty (n, 3) array"
        self.low, self.high = given.min(axis=0), given.max(axis=0)
        super().__init__(vertices, faces)
        self.colors_rgb8 = None if colors_rgb8 is None else np.ascontiguousarray(colors_rgb8, dtype=np.uint8)
        if self.colors_rgb8 is not None:
            assert self.colors_rgb8.shape == self.vertices.shape, "colors_rgb8 must be (n, 3) like vertices"
        self.color = None if self.colors_rgb8 is None else self.colors_rgb8.astype(np.float32) / 255

    def intrinsic_transform(self) -> np.ndarray:
        """The (4, 4) map from the quantized unit box to the mesh's box, transposed: meshcat writes
        it out row by row and three.js reads it column by column."""
        low, size = self._box()
        T = np.diag([*size, 1.0])
        T[:3, 3] = low
        return T.T

    def _box(self) -> tuple[np.ndarray, np.ndarray]:
        """Lowest corner and size (3,) of the box the positions are quantized over (float64)."""
        low = self.vertices.min(axis=0).astype(float)
        size = self.vertices.max(axis=0).astype(float) - low
        return low, np.where(size > 0, size, 1.0)  # a flat mesh: any non-zero size keeps the matrix invertible

    def quantized(self) -> np.ndarray:
        """(n, 3) uint16 positions over the box, as sent."""
        low, size = self._box()
        positions: np.ndarray = np.round((self.vertices - low) / size * _UINT16_MAX).astype(np.uint16)  # meshcat is untyped
        return positions

    def lower(self, object_data: Any) -> dict[str, Any]:
        attributes = {"position": _attribute(self.quantized(), "Uint16Array", _EXT_UINT16, normalized=True)}
        if self.colors_rgb8 is not None:
            attributes["color"] = _attribute(self.colors_rgb8, "Uint8Array", _EXT_UINT8, normalized=True)
        if len(self.vertices) < _UINT16_VERTICES:
            index = _attribute(self.faces.astype(np.uint16), "Uint16Array", _EXT_UINT16)
        else:
            index = _attribute(self.faces, "Uint32Array", _EXT_UINT32)
        index["itemSize"] = 1  # an index is a flat list to three.js
        # three.js (r132) would work the bounding sphere out from the raw integers, a sphere that
        # misses the unit box's corners and culls parts of meshes still in view: give it the box's
        sphere = {"center": [0.5, 0.5, 0.5], "radius": float(np.sqrt(3.0) / 2)}
        data = {"attributes": attributes, "index": index, "boundingSphere": sphere}
        return {"uuid": self.uuid, "type": "BufferGeometry", "data": data}


def _attribute(array: np.ndarray, typename: str, ext: int, normalized: bool = False) -> dict[str, Any]:
    """A three.js BufferAttribute of ``array`` (k, itemSize), row after row."""
    return {
        "itemSize": int(array.shape[1]),
        "type": typename,
        "array": umsgpack.Ext(ext, np.ascontiguousarray(array).tobytes()),
        "normalized": normalized,
    }
