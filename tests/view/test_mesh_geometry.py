"""Triangle arrays -> meshcat's wire format (kinfk.view.mesh_geometry): what three.js receives,
decoded back from the msgpack bytes meshcat sends, equals the arrays given."""

from __future__ import annotations

from typing import Any

import meshcat.geometry as mg
import numpy as np
import pytest
import umsgpack

from kinfk.view.mesh_geometry import MeshGeometry

from conftest import SEED

# meshcat's msgpack extension codes, as its page (msgpack-lite) unpacks them
TYPED = {
    0x12: ("Uint8Array", np.uint8),
    0x14: ("Uint16Array", np.uint16),
    0x16: ("Uint32Array", np.uint32),
    0x17: ("Float32Array", np.float32),
}


def _wire(geometry: mg.Geometry) -> tuple[dict[str, Any], np.ndarray]:
    """The geometry as the page decodes it from a meshcat set_object message, packed and
    unpacked, and the mesh object's matrix (4, 4) as three.js reads it (column by column)."""
    unpacked = umsgpack.unpackb(umsgpack.packb(mg.Mesh(geometry, mg.MeshLambertMaterial()).lower()))
    (decoded,) = unpacked["geometries"]
    return dict(decoded), np.array(unpacked["object"]["matrix"], dtype=float).reshape(4, 4).T


def _positions(attribute: dict[str, Any], T: np.ndarray) -> np.ndarray:
    """Positions in metres as the GPU sees them: normalized uint16 in [0, 1], through ``T``."""
    assert attribute["normalized"] is True
    unit = _array(attribute) / 65535.0
    return unit @ T[:3, :3].T + T[:3, 3]


def _array(attribute: dict[str, Any]) -> np.ndarray:
    ext = attribute["array"]
    typename, dtype = TYPED[ext.type]
    assert attribute["type"] == typename
    return np.frombuffer(ext.data, dtype=dtype).reshape(-1, attribute["itemSize"])


def _grid(n: int, seed: int = SEED) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    vertices = rng.normal(size=(n, 3))
    faces = np.stack([np.arange(n - 2), np.arange(1, n - 1), np.arange(2, n)], axis=1)
    colors = rng.integers(0, 256, size=(n, 3), dtype=np.uint8)
    return vertices, faces, colors


@pytest.mark.parametrize(("n", "index_type"), [(3, "Uint16Array"), (65535, "Uint16Array"), (65536, "Uint32Array")])
def test_arrays_arrive_as_given(n: int, index_type: str) -> None:
    vertices, faces, colors = _grid(n)
    wire, T = _wire(MeshGeometry(vertices, faces, colors))
    assert wire["type"] == "BufferGeometry"
    attributes, index = wire["data"]["attributes"], wire["data"]["index"]
    size = vertices.max(axis=0) - vertices.min(axis=0)
    error = np.abs(_positions(attributes["position"], T) - vertices)
    assert (error <= size / 131070 + 1e-6 * size).all()  # half a step of 65,535 over the box, and float32
    assert index["type"] == index_type and index["itemSize"] == 1
    np.testing.assert_array_equal(_array(index).reshape(-1, 3), faces)
    np.testing.assert_array_equal(_array(attributes["color"]), colors)
    assert attributes["color"]["normalized"] is True  # three.js reads 0..255 as 0..1


def test_no_colour_array_without_colours_and_smaller_than_meshcats_own() -> None:
    vertices, faces, colors = _grid(1000)
    plain, _ = _wire(MeshGeometry(vertices, faces))
    assert set(plain["data"]["attributes"]) == {"position"}
    ours = len(umsgpack.packb(mg.Mesh(MeshGeometry(vertices, faces, colors)).lower()))
    theirs = len(umsgpack.packb(mg.Mesh(mg.TriangularMeshGeometry(vertices, faces, color=colors / 255.0)).lower()))
    # per vertex 6 bytes of position (12 on meshcat's), 3 of colour (12), and per triangle 6 of index (12)
    assert ours < 0.45 * theirs


def test_a_flat_mesh_keeps_an_invertible_matrix() -> None:
    vertices = np.array([[0.0, 0.0, 0.5], [1.0, 0.0, 0.5], [0.0, 2.0, 0.5]])  # every z the same
    wire, T = _wire(MeshGeometry(vertices, np.array([[0, 1, 2]])))
    assert abs(np.linalg.det(T)) > 0
    np.testing.assert_allclose(_positions(wire["data"]["attributes"]["position"], T), vertices)


def test_readers_of_meshcats_class_see_the_same_attributes() -> None:
    vertices, faces, colors = _grid(10)
    geometry = MeshGeometry(vertices, faces, colors)
    assert isinstance(geometry, mg.TriangularMeshGeometry)
    assert geometry.vertices.dtype == np.float32 and geometry.faces.dtype == np.uint32
    np.testing.assert_allclose(geometry.color, colors / 255.0, atol=1e-7)
    assert MeshGeometry(vertices, faces).color is None


def test_bounding_sphere_holds_every_quantized_position() -> None:
    # three.js culls a mesh whose bounding sphere leaves the view; worked out from the raw
    # integers it would miss the box's corners, and parts of a robot in view vanished
    vertices, faces, _ = _grid(500)
    wire, _ = _wire(MeshGeometry(vertices, faces))
    sphere = wire["data"]["boundingSphere"]
    unit = _array(wire["data"]["attributes"]["position"]) / 65535.0
    corners = np.array([[i & 1, (i >> 1) & 1, (i >> 2) & 1] for i in range(8)], dtype=float)
    for points in (unit, corners):
        assert (np.linalg.norm(points - sphere["center"], axis=1) <= sphere["radius"] + 1e-12).all()
