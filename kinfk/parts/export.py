"""A posed robot -> a ``trimesh.Scene``, and a scene -> the bytes of a GLB, glTF, OBJ, STL or PLY file.

The geometry is the viewer's: :func:`kinfk.parts.link_parts` reads each link's visuals (or
collisions) with their origins, scales and colours (URDF materials, or the mesh file's own by the
rules of :mod:`kinfk.parts.mesh_files`), and says in one line each why a mesh cannot be drawn. Here
each part becomes a ``trimesh.Trimesh`` placed by the poses the core computes: no kinematics of its
own, and no meshcat (this module is the export without the viewer). The scene is flat: one node per visual, ``LINK/visual/i`` (``LINK/collision/i``), whose
transform is ``T_root_link @ T_link_visual``, so every vertex is in the robot's root frame.

trimesh 5 writes no glTF animations (its exporter has no ``animations`` at all), so a trajectory is
one file per configuration (``kinfk export --trajectory``).
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np
import trimesh

from ..errors import ConfigurationError
from ..urdf.read_options import ReadOptions
from .build import link_parts
from .part import Part, Triangles

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from ..robot import Robot

FORMATS = (".glb", ".gltf", ".obj", ".stl", ".ply")  # what trimesh writes that keeps triangles
SPHERE_SUBDIVISIONS = 3  # an icosphere of 642 vertices: within 0.3 % of the radius
CYLINDER_SECTIONS = 48  # a cylinder's rim within r (1 - cos(pi / 48)) = 0.2 % of its radius


def posed_scene(
    robot: Robot,
    q: Any,
    collision: bool = False,
    *,
    floating: Mapping[str, ArrayLike] | None = None,
    planar: Mapping[str, ArrayLike] | None = None,
    options: ReadOptions | None = None,
    warn: list[str] | None = None,
) -> trimesh.Scene:
    """The robot's visual (``collision``: collision) geometry at one configuration, with colours.

    Args:
        robot: the :class:`~kinfk.Robot`.
        q: one configuration, (dof,) or a mapping, as for :meth:`kinfk.Robot.fk`; ``floating`` and
            ``planar`` too.
        collision: the ``<collision>`` geometry instead of the ``<visual>`` one.
        options: where mesh files are looked for and may be read from (``packages``,
            ``package_dirs``, ``mesh_dirs``, ``trust_meshes`` of a
            :class:`~kinfk.urdf.read_options.ReadOptions`; None: the defaults: a mesh is read
            only below the robot's own tree and its packages' folders, :mod:`kinfk.urdf.meshes`,
            one outside them is a warning and left out).
        warn: where a mesh that cannot be read or found goes, one line each naming the file; None:
            a ``UserWarning`` each. The rest of the robot is in the scene either way.

    Returns:
        a ``trimesh.Scene`` in the root frame (metres): one node ``LINK/visual/i`` per visual (i its
        place among the link's ``<visual>`` elements) at ``T_root_link @ T_link_visual`` (4, 4).

    Raises:
        ConfigurationError: ``q`` is a batch, or as for :meth:`kinfk.Robot.fk`.
        UnknownNameError: as for :meth:`kinfk.Robot.fk`.
    """
    options = ReadOptions() if options is None else options
    poses = robot.fk(q, floating=floating, planar=planar)
    if poses.array.ndim != 3:
        raise ConfigurationError(f"a scene is one configuration, shape ({robot.dof},); got a batch of {len(poses.array)}")
    said: list[str] = [] if warn is None else warn
    search, access = options.search(), options.mesh_access
    scene = trimesh.Scene()
    kind = "collision" if collision else "visual"
    for link in robot.model.links:
        T_root_link = poses[link.name]
        for part in link_parts(robot.model, link, collision, search, said, access):
            index = part.name.rsplit("_", 1)[1]  # link_parts names them visual_i, i the element's place
            name = f"{link.name}/{kind}/{index}"
            scene.add_geometry(_trimesh(part), node_name=name, geom_name=name, transform=T_root_link @ part.T_link_part)
    if warn is None:
        for message in said:
            warnings.warn(message, UserWarning, stacklevel=3)
    return scene


def _trimesh(part: Part) -> trimesh.Trimesh:
    """The part's triangles in its own frame (shapes along z, as URDF and trimesh have them), with
    its colour."""
    geometry = part.geometry
    smooth = True
    if isinstance(geometry, Triangles):
        mesh = trimesh.Trimesh(np.array(geometry.vertices), np.array(geometry.faces), process=False)
        # every mesh file gets smooth normals, flat ones too, as before the parts were split from
        # the viewer (its flatShading never reached this module): what a reader shades is unchanged
    elif geometry.kind == "box":
        mesh, smooth = trimesh.creation.box(extents=list(geometry.size)), False
    elif geometry.kind == "sphere":
        mesh = trimesh.creation.icosphere(subdivisions=SPHERE_SUBDIVISIONS, radius=geometry.size[0])
    elif geometry.kind == "cylinder":
        radius, length = geometry.size
        mesh, smooth = trimesh.creation.cylinder(radius=radius, height=length, sections=CYLINDER_SECTIONS), False
    else:
        assert geometry.kind == "capsule", geometry.kind
        radius, length = geometry.size
        capsule = trimesh.creation.capsule(height=length, radius=radius)
        mesh = trimesh.Trimesh(capsule.vertices, capsule.faces, process=False)
    r, g, b, a = (min(max(float(c), 0.0), 1.0) for c in part.rgba)
    alpha = round(a * 255)
    colors = geometry.colors_rgb8 if isinstance(geometry, Triangles) else None
    if colors is not None:
        rgba8 = np.hstack([colors, np.full((len(colors), 1), alpha, dtype=np.uint8)])
        mesh.visual = trimesh.visual.ColorVisuals(mesh, vertex_colors=rgba8)
    else:
        rgb8 = [round(c * 255) for c in (r, g, b)]
        pbr = trimesh.visual.material.PBRMaterial(
            baseColorFactor=[*rgb8, alpha], alphaMode="BLEND" if alpha < 255 else "OPAQUE", metallicFactor=0.0
        )
        mesh.visual = trimesh.visual.TextureVisuals(material=pbr)
    if smooth:
        # trimesh writes normals it has worked out: smooth parts get them; flat ones (boxes and
        # cylinders, whose corners are shared by faces at right angles) get none, which glTF
        # readers must then draw flat (glTF 2.0, 3.7.2.1)
        _ = mesh.vertex_normals
    return mesh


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
