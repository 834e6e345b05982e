"""A posed robot -> a ``trimesh.Scene``, and a scene -> the bytes of a GLB, glTF, OBJ, STL or PLY file.

The geometry is the viewer's: :func:`kinfk.view.scene.link_parts` reads each link's visuals (or
collisions) with their origins, scales and colours (URDF materials, or the mesh file's own by the
rules of :mod:`kinfk.view.mesh_files`), and says in one line each why a mesh cannot be drawn. Here
each part becomes a ``trimesh.Trimesh`` placed by the poses the core computes: no kinematics of its
own. The scene is flat: one node per visual, ``LINK/visual/i`` (``LINK/collision/i``), whose
transform is ``T_root_link @ T_link_visual``, so every vertex is in the robot's root frame.

trimesh 5 writes no glTF animations (its exporter has no ``animations`` at all), so a trajectory is
one file per configuration (``kinfk export --trajectory``).
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Iterable, Mapping
from typing import TYPE_CHECKING, Any

import meshcat.geometry as mg
import numpy as np
import trimesh

from .. import transforms
from ..errors import ConfigurationError
from ..urdf.meshes import mesh_access
from ..urdf.packages import PackageSearch
from .mesh_geometry import MeshGeometry
from .scene import Part, link_parts

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from ..robot import Robot

FORMATS = (".glb", ".gltf", ".obj", ".stl", ".ply")  # what trimesh writes that keeps triangles
SPHERE_SUBDIVISIONS = 3  # an icosphere of 642 vertices: within 0.3 % of the radius
CYLINDER_SECTIONS = 48  # a cylinder's rim within r (1 - cos(pi / 48)) = 0.2 % of its radius
# meshcat's cylinders run along y (three.js), trimesh's along z as URDF's: the part frame -> trimesh's
_Z_TO_Y = np.block([[transforms.rot_x(-np.pi / 2), np.zeros((3, 1))], [np.zeros((1, 3)), np.ones((1, 1))]])


def posed_scene(
    robot: Robot,
    q: Any,
    collision: bool = False,
    *,
    floating: Mapping[str, ArrayLike] | None = None,
    planar: Mapping[str, ArrayLike] | None = None,
    packages: Mapping[str, str] | None = None,
    warn: list[str] | None = None,
    mesh_dirs: Iterable[str | os.PathLike[str]] = (),
    trust_meshes: bool = False,
) -> trimesh.Scene:
    """The robot's visual (``collision``: collision) geometry at one configuration, with colours.

    Args:
        robot: the :class:`~kinfk.Robot`.
        q: one configuration, (dof,) or a mapping, as for :meth:`kinfk.Robot.fk`; ``floating`` and
            ``planar`` too.
        collision: the ``<collision>`` geometry instead of the ``<visual>`` one.
        packages: ``package://`` name -> folder for mesh files, as for :func:`kinfk.load`; the
            usual search (above the URDF, ``ROS_PACKAGE_PATH``, installed descriptions) follows.
        warn: where a mesh that cannot be read or found goes, one line each naming the file; None:
            a ``UserWarning`` each. The rest of the robot is in the scene either way.
        mesh_dirs: folders mesh files may also be read from (``--mesh-dir``): by default a mesh is
            read only below the robot's own tree and its packages' folders (:mod:`kinfk.urdf.meshes`),
            one outside them is a warning and left out.
        trust_meshes: read a mesh file wherever it is (``--trust-meshes``), for a robot you trust.

    Returns:
        a ``trimesh.Scene`` in the root frame (metres): one node ``LINK/visual/i`` per visual (i its
        place among the link's ``<visual>`` elements) at ``T_root_link @ T_link_visual`` (4, 4).

    Raises:
        ConfigurationError: ``q`` is a batch, or as for :meth:`kinfk.Robot.fk`.
        UnknownNameError: as for :meth:`kinfk.Robot.fk`.
        ArgumentError: a ``mesh_dirs`` entry is not a folder.
    """
    access = mesh_access(mesh_dirs, trust_meshes)
    poses = robot.fk(q, floating=floating, planar=planar)
    if poses.array.ndim != 3:
        raise ConfigurationError(f"a scene is one configuration, shape ({robot.dof},); got a batch of {len(poses.array)}")
    said: list[str] = [] if warn is None else warn
    search = packages if isinstance(packages, PackageSearch) else PackageSearch(packages)
    scene = trimesh.Scene()
    kind = "collision" if collision else "visual"
    for link in robot.model.links:
        T_root_link = poses[link.name]
        for part in link_parts(robot.model, link, collision, search, said, access):
            mesh, T_part_mesh = _trimesh(part)
            index = part.name.rsplit("_", 1)[1]  # link_parts names them visual_i, i the element's place
            name = f"{link.name}/{kind}/{index}"
            scene.add_geometry(mesh, node_name=name, geom_name=name, transform=T_root_link @ part.T_link_part @ T_part_mesh)
    if warn is None:
        for message in said:
            warnings.warn(message, UserWarning, stacklevel=3)
    return scene


def _trimesh(part: Part) -> tuple[trimesh.Trimesh, np.ndarray]:
    """The part's triangles with its colour, and the (4, 4) map from them into the part's frame."""
    geometry, T = part.geometry, np.eye(4)
    smooth = True
    if isinstance(geometry, mg.Box):
        mesh, smooth = trimesh.creation.box(extents=[float(x) for x in geometry.lengths]), False
    elif isinstance(geometry, mg.Sphere):
        mesh = trimesh.creation.icosphere(subdivisions=SPHERE_SUBDIVISIONS, radius=float(geometry.radius))
    elif isinstance(geometry, mg.Cylinder):
        radius = max(float(geometry.radiusTop), float(geometry.radiusBottom))
        mesh = trimesh.creation.cylinder(radius=radius, height=float(geometry.height), sections=CYLINDER_SECTIONS)
        T, smooth = _Z_TO_Y, False
    else:
        assert isinstance(geometry, mg.TriangularMeshGeometry), type(geometry)  # a mesh file or a capsule
        vertices = np.asarray(geometry.vertices, dtype=float)
        mesh = trimesh.Trimesh(vertices, np.asarray(geometry.faces, dtype=np.int64), process=False)
        smooth = not getattr(part.material, "flatShading", False)
    material = part.material
    rgb = [(material.color >> shift) & 0xFF for shift in (16, 8, 0)]
    alpha = round(float(material.opacity) * 255)
    colors = geometry.colors_rgb8 if isinstance(geometry, MeshGeometry) else None
    if material.vertexColors and colors is not None:
        rgba8 = np.hstack([colors, np.full((len(colors), 1), alpha, dtype=np.uint8)])
        mesh.visual = trimesh.visual.ColorVisuals(mesh, vertex_colors=rgba8)
    else:
        pbr = trimesh.visual.material.PBRMaterial(
            baseColorFactor=[*rgb, alpha], alphaMode="BLEND" if alpha < 255 else "OPAQUE", metallicFactor=0.0
        )
        mesh.visual = trimesh.visual.TextureVisuals(material=pbr)
    if smooth:
        # trimesh writes normals it has worked out: smooth parts get them; flat ones (CAD meshes, boxes,
        # cylinders, whose corners are shared by faces at right angles) get none, which glTF readers
        # must then draw flat (glTF 2.0, 3.7.2.1)
        _ = mesh.vertex_normals
    return mesh, T


def scene_bytes(scene: trimesh.Scene, suffix: str) -> bytes:
    """``scene`` as the file ``suffix`` (one of :data:`FORMATS`) says, in one file: a .gltf with its
    buffers embedded; OBJ and PLY with per-vertex colours (no MTL file), STL without colours."""
    assert suffix in FORMATS, suffix
    if suffix == ".glb":
        return bytes(scene.export(file_type="glb"))
    if suffix == ".gltf":
        files = trimesh.exchange.gltf.export_gltf(scene, embed_buffers=True, merge_buffers=True)
        return bytes(files["model.gltf"])
    plain = _vertex_colored(scene)
    if suffix == ".obj":
        return str(trimesh.exchange.obj.export_obj(plain, include_texture=False)).encode()
    return bytes(plain.export(file_type=suffix[1:]))


def _vertex_colored(scene: trimesh.Scene) -> trimesh.Scene:
    """A copy of ``scene`` whose meshes carry their material colour as vertex colours (what OBJ and
    PLY can hold in one file)."""
    out = trimesh.Scene()
    for node in scene.graph.nodes_geometry:
        T, name = scene.graph[node]
        mesh = scene.geometry[name].copy()
        material = getattr(mesh.visual, "material", None)
        if material is not None:
            rgba = np.asarray(material.baseColorFactor, dtype=np.uint8)
            mesh.visual = trimesh.visual.ColorVisuals(mesh, vertex_colors=np.tile(rgba, (len(mesh.vertices), 1)))
        out.add_geometry(mesh, node_name=node, geom_name=node, transform=T)
    return out
