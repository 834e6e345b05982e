"""A link's ``<visual>`` (or ``<collision>``) elements -> :class:`~kinfk.parts.part.Part` values.

Pure conversion, no kinematics and no drawing backend: each element becomes a shape or triangles
placed by its own ``origin`` in the link frame, in the URDF material's colour (or the mesh file's
own). Mesh files are read by :mod:`kinfk.parts.mesh_files` (through trimesh, imported only when a
mesh is read), once per file and scale however many elements name them, only from the robot's
folders (a mesh outside them is refused unread: :mod:`kinfk.urdf.meshes`). A mesh that cannot be
drawn is one line in ``warn``; the rest of the robot draws.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from pathlib import Path

from ..model import Collision, Geometry, Link, Material, RobotModel, Visual
from ..urdf import meshes
from ..urdf.packages import PackageSearch
from . import texture
from .part import COLLISION_RGBA, DEFAULT_RGBA, Part, Shape, Triangles

RGBA = tuple[float, float, float, float]


def link_parts(
    model: RobotModel,
    link: Link,
    collision: bool,
    search: PackageSearch,
    warn: list[str],
    access: meshes.MeshAccess | None = None,
) -> list[Part]:
    """The parts of ``link``'s visuals (``collision``: collisions), in URDF order; a mesh that
    cannot be drawn is left out and said in ``warn``, one line naming the file.

    Args:
        model: the robot the link belongs to (its file, for mesh paths; its named materials).
        link: one of ``model.links``.
        collision: the ``<collision>`` elements instead of the ``<visual>`` ones.
        search: the package search for ``package://`` names (:meth:`kinfk.urdf.read_options.ReadOptions.search`).
        warn: where a mesh that cannot be drawn goes.
        access: the folders mesh files may be read from besides the robot's (None: only the robot's).
    """
    items: Sequence[Visual | Collision] = link.collisions if collision else link.visuals
    kind = "collision" if collision else "visual"
    parts = []
    for i, item in enumerate(items):
        rgba = _rgba(model, link.name, item.material, search, access, warn) if isinstance(item, Visual) else COLLISION_RGBA
        made = _geometry(model.file, link.name, item.geometry, rgba, search, access, warn)
        if made is not None:
            geometry, color = made
            parts.append(Part(f"{kind}_{i}", geometry, color, item.origin))
    return parts


def _rgba(
    model: RobotModel,
    link: str,
    material: Material | None,
    search: PackageSearch,
    access: meshes.MeshAccess | None,
    warn: list[str],
) -> RGBA:
    """A visual's colour: its material's ``<color>``, else its ``<texture>``'s mean colour (opaque),
    each first as the visual gives it, then as the robot-level material of that name does; else
    the default grey (a texture that cannot be read is a line in ``warn``)."""
    if material is None:
        return DEFAULT_RGBA
    defined = model.materials.get(material.name)
    if material.rgba is not None:
        return material.rgba
    if defined is not None and defined.rgba is not None and material.texture is None:
        return defined.rgba
    named = material if material.texture is not None else defined
    if named is None or named.texture is None:
        return DEFAULT_RGBA
    mean = texture.mean_rgb(named.texture, model.file, search, access)
    if isinstance(mean, str):
        warn.append(f"{model.file}:{named.line}: link '{link}': texture '{named.texture}' {mean}; drawn in the default grey")
        return DEFAULT_RGBA
    return (*mean, 1.0)


def _geometry(
    urdf_file: str,
    link: str,
    geometry: Geometry,
    rgba: RGBA,
    search: PackageSearch,
    access: meshes.MeshAccess | None,
    warn: list[str],
) -> tuple[Shape | Triangles, RGBA] | None:
    if geometry.kind in ("box", "sphere", "cylinder", "capsule"):
        return Shape(geometry.kind, tuple(float(s) for s in geometry.size)), rgba
    assert geometry.kind == "mesh" and geometry.filename is not None
    resolution = meshes.resolve(geometry.filename, urdf_file, search, access)
    where = f"{urdf_file}:{geometry.line}: link '{link}': mesh '{geometry.filename}'"
    if resolution.refused:  # as check says it: the same whether or not the file exists
        warn.append(f"{where} is outside the folders kinfk reads meshes from ({meshes.TRUST_HINT}); not drawn")
        return None
    if resolution.error:
        warn.append(f"{where} cannot be looked for ({resolution.error}); not drawn")
        return None
    if resolution.path is None:
        looked = ", ".join(resolution.looked) or f"no folder of package '{resolution.package}'; {resolution.searched}"
        warn.append(f"{where} not found (looked at {looked}); not drawn")
        return None
    made = mesh_triangles(resolution.path, geometry.scale, resolution.folders)
    if isinstance(made, str):
        warn.append(f"{urdf_file}:{geometry.line}: link '{link}': mesh {resolution.path}: {made}; not drawn")
        return None
    triangles, color = made
    if triangles.colors_rgb8 is not None:
        return triangles, (1.0, 1.0, 1.0, rgba[3])
    if color is None:
        return triangles, rgba
    red, green, blue = color
    return triangles, (red, green, blue, rgba[3])  # the file's own colour wins, the URDF's alpha stays


def mesh_triangles(
    path: Path, scale: tuple[float, float, float], folders: meshes.Folders | None = None
) -> tuple[Triangles, tuple[float, float, float] | None] | str:
    """The triangles of the mesh file ``path`` at ``scale`` (with the file's colours as
    :func:`kinfk.parts.mesh_files.load_mesh` read them) and the file's one colour (None: none, or
    one per vertex), one object for every element naming the
    same file at the same scale (read once; read again when the file changes on disk), or a
    one-line reason it cannot be drawn. ``folders``: where the files it names may be read from."""
    from .mesh_files import one_line  # trimesh: only once a mesh is read

    try:
        stat, resolved = path.stat(), path.resolve()
    except (OSError, RuntimeError, ValueError) as err:  # RuntimeError: a symlink loop
        return f"cannot be read ({one_line(err)})"
    key = (str(resolved), stat.st_mtime_ns, stat.st_size, stat.st_ino, tuple(float(c) for c in scale))
    return _cached_triangles(key, folders)  # the folders too: what the file names may be read or not


@functools.lru_cache(maxsize=64)
def _cached_triangles(
    key: tuple[str, int, int, int, tuple[float, ...]], folders: meshes.Folders | None
) -> tuple[Triangles, tuple[float, float, float] | None] | str:
    from .mesh_files import load_mesh

    path, scale = Path(key[0]), key[4]
    arrays = load_mesh(path, (scale[0], scale[1], scale[2]), folders)
    if isinstance(arrays, str):
        return arrays
    color = None if arrays.color is None else (float(arrays.color[0]), float(arrays.color[1]), float(arrays.color[2]))
    # only the Triangles' read-only copies are cached, not the loader's arrays beside them
    return Triangles(arrays.vertices, arrays.faces, arrays.colors, arrays.flat), color
