"""Triangle arrays -> the meshcat geometry the page draws, packed small.

meshcat's ``TriangularMeshGeometry`` sends float32 positions, uint32 indices and float32 colours
(12 bytes per vertex). Here indices go as uint16 when there are fewer than 65,536 vertices and
colours as normalized uint8 (3 bytes per vertex, exactly the file's own 8-bit values): three.js
takes both as they are (``BufferAttribute(array, itemSize, normalized)``), and meshcat's page
unpacks msgpack extension 0x14 as a Uint16Array and 0x12 as a Uint8Array.
"""

from __future__ import annotations

from typing import Any

import meshcat.geometry as mg
import numpy as np
import umsgpack

_EXT_UINT8, _EXT_UINT16, _EXT_UINT32, _EXT_FLOAT32 = 0x12, 0x14, 0x16, 0x17  # meshcat's msgpack codes
_UINT16_VERTICES = 1 << 16


class MeshGeometry(mg.TriangularMeshGeometry):
    """Triangles with optional per-vertex colours, lowered compactly.

    Args:
        vertices: (n, 3) positions (sent as float32).
        faces: (m, 3) indices into ``vertices``.
        colors_rgb8: (n, 3) uint8 RGB per vertex, or None.

    ``vertices`` (float32), ``faces`` (uint32) and ``color`` ((n, 3) float32 in [0, 1], or None)
    read as on meshcat's own class.
    """

    def __init__(self, vertices: np.ndarray, faces: np.ndarray, colors_rgb8: np.ndarray | None = None) -> None:
        super().__init__(vertices, faces)
        self.colors_rgb8 = None if colors_rgb8 is None else np.ascontiguousarray(colors_rgb8, dtype=np.uint8)
        if self.colors_rgb8 is not None:
            assert self.colors_rgb8.shape == self.vertices.shape, "colors_rgb8 must be (n, 3) like vertices"
        self.color = None if self.colors_rgb8 is None else self.colors_rgb8.astype(np.float32) / 255

    def lower(self, object_data: Any) -> dict[str, Any]:
        attributes = {"position": _attribute(self.vertices, "Float32Array", _EXT_FLOAT32)}
        if self.colors_rgb8 is not None:
            attributes["color"] = _attribute(self.colors_rgb8, "Uint8Array", _EXT_UINT8, normalized=True)
        if len(self.vertices) < _UINT16_VERTICES:
            index = _attribute(self.faces.astype(np.uint16), "Uint16Array", _EXT_UINT16)
        else:
            index = _attribute(self.faces, "Uint32Array", _EXT_UINT32)
        index["itemSize"] = 1  # an index is a flat list to three.js
        return {"uuid": self.uuid, "type": "BufferGeometry", "data": {"attributes": attributes, "index": index}}


def _attribute(array: np.ndarray, typename: str, ext: int, normalized: bool = False) -> dict[str, Any]:
    """A three.js BufferAttribute of ``array`` (k, itemSize), row after row."""
    return {
        "itemSize": int(array.shape[1]),
        "type": typename,
        "array": umsgpack.Ext(ext, np.ascontiguousarray(array).tobytes()),
        "normalized": normalized,
    }
