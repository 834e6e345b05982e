"""Triangle arrays -> meshcat's wire format (kinfk.view.mesh_geometry): what three.js receives,
decoded back from the msgpack bytes meshcat sends, equals the arrays given."""

from __future__ import annotations

from typing import Any

import meshcat.geometry as mg
import numpy as np
import pytest
import umsgpack

from kinfk.view.mesh_geometry import MeshGeometry

# meshcat's msgpack extension codes, as its page (msgpack-lite) unpacks them
TYPED = {
    0x12: ("Uint8Array", np.uint8),
    0x14: ("Uint16Array", np.uint16),
    0x16: ("Uint32Array", np.uint32),
    0x17: ("Float32Array", np.float32),
}


def _wire(geometry: mg.Geometry) -> dict[str, Any]:
    """The geometry as the page decodes it: a meshcat set_object message, packed and unpacked."""
    packed = umsgpack.packb(mg.Mesh(geometry, mg.MeshLambertMaterial()).lower())
    (decoded,) = umsgpack.unpackb(packed)["geometries"]
    return dict(decoded)


def _array(attribute: dict[str, Any]) -> np.ndarray:
    ext = attribute["array"]
    typename, dtype = TYPED[ext.type]
    assert attribute["type"] == typename
    return np.frombuffer(ext.data, dtype=dtype).reshape(-1, attribute["itemSize"])


def _grid(n: int, seed: int = 7) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    vertices = rng.normal(size=(n, 3))
    faces = np.stack([np.arange(n - 2), np.arange(1, n - 1), np.arange(2, n)], axis=1)
    colors = rng.integers(0, 256, size=(n, 3), dtype=np.uint8)
    return vertices, faces, colors


@pytest.mark.parametrize(("n", "index_type"), [(3, "Uint16Array"), (65535, "Uint16Array"), (65536, "Uint32Array")])
def test_arrays_arrive_as_given(n: int, index_type: str) -> None:
    vertices, faces, colors = _grid(n)
    wire = _wire(MeshGeometry(vertices, faces, colors))
    assert wire["type"] == "BufferGeometry"
    attributes, index = wire["data"]["attributes"], wire["data"]["index"]
    np.testing.assert_array_equal(_array(attributes["position"]), vertices.astype(np.float32))
    assert attributes["position"]["normalized"] is False
    assert index["type"] == index_type and index["itemSize"] == 1
    np.testing.assert_array_equal(_array(index).reshape(-1, 3), faces)
    np.testing.assert_array_equal(_array(attributes["color"]), colors)
    assert attributes["color"]["normalized"] is True  # three.js reads 0..255 as 0..1


def test_no_colour_array_without_colours_and_smaller_than_meshcats_own() -> None:
    vertices, faces, colors = _grid(1000)
    plain = _wire(MeshGeometry(vertices, faces))
    assert set(plain["data"]["attributes"]) == {"position"}
    ours = len(umsgpack.packb(mg.Mesh(MeshGeometry(vertices, faces, colors)).lower()))
    theirs = len(umsgpack.packb(mg.Mesh(mg.TriangularMeshGeometry(vertices, faces, color=colors / 255.0)).lower()))
    # per vertex 12 bytes of position, 3 of colour (12 on meshcat's), 6 of uint16 index (12)
    assert ours < 0.6 * theirs


def test_readers_of_meshcats_class_see_the_same_attributes() -> None:
    vertices, faces, colors = _grid(10)
    geometry = MeshGeometry(vertices, faces, colors)
    assert isinstance(geometry, mg.TriangularMeshGeometry)
    assert geometry.vertices.dtype == np.float32 and geometry.faces.dtype == np.uint32
    np.testing.assert_allclose(geometry.color, colors / 255.0, atol=1e-7)
    assert MeshGeometry(vertices, faces).color is None
