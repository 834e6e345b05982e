"""The files a mesh file names in turn (a glTF's ``.bin`` buffers and images, an OBJ's ``.mtl`` and
its textures, a DAE's or PLY's images), read for trimesh only from the folders the mesh itself may
be read from (:class:`kinfk.urdf.meshes.Folders`) and only when they are regular files.

trimesh asks its ``resolver`` for each such name. Its own ``FilePathResolver`` reads any name
below the mesh's folder with a plain ``open``: a FIFO there blocks ``kinfk view`` and ``kinfk
export`` for ever, and a texture next to a mesh the user allowed with ``--mesh-dir`` is refused
when it sits one folder up. :class:`ConfinedResolver` tries the same spellings of a name as
trimesh's does (as written, without a leading ``/``, the bare file name; a ``file://`` URI as the
path it names), each only when the folders admit it, decided before anything looks at the file: a
name outside them reads the same, ``FileNotFoundError``, whether or not the file exists, so no
output can tell.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path

import trimesh

from ..urdf.meshes import Folders, file_uri_path, open_regular


class ConfinedResolver(trimesh.resolvers.Resolver):
    """A trimesh resolver for the files a mesh in ``folder`` names, read only where ``folders``
    admits them and only when they are regular files.

    Args:
        folder: the folder of the mesh file (names are relative to it).
        folders: where the mesh may be read from, and so what it names.
    """

    def __init__(self, folder: Path, folders: Folders) -> None:
        self.folder, self.folders = Path(os.path.abspath(folder)), folders

    def get(self, name: str) -> bytes:
        """The bytes of the file ``name`` names.

        Raises:
            FileNotFoundError: no spelling of it is an admitted regular file (trimesh's OBJ reader
                then goes on without the material, as for a missing one).
        """
        clean = str(name).strip()
        # a file:// URI (an exporter's 'file://textures/a.png') is the path it names, decoded as
        # for a URDF's mesh (kinfk.urdf.meshes.file_uri_path); each spelling is still admitted first
        path_name = file_uri_path(clean) if clean.startswith("file://") else clean
        for spelling in dict.fromkeys((path_name, path_name.lstrip("/"), os.path.basename(path_name))):
            path = self.folder / spelling if spelling else None
            if path is None or not self.folders.admits(path):
                continue
            try:
                with open_regular(path) as handle:
                    return handle.read()
            except (OSError, ValueError):  # missing, a FIFO, device or folder, a NUL: the next spelling
                continue
        raise FileNotFoundError(f"'{clean}': no regular file of that name in the folders kinfk reads meshes from")

    def namespaced(self, namespace: str) -> ConfinedResolver:
        """The resolver for names relative to the subfolder ``namespace``, held to the same folders."""
        return ConfinedResolver(self.folder / namespace, self.folders)

    def keys(self) -> Iterator[str]:
        """No listing: trimesh's loaders ask for names, and a listing would walk the folder."""
        return iter(())

    def write(self, name: str, data: str | bytes) -> None:
        """Not done: loading a mesh writes nothing."""
        raise NotImplementedError("kinfk reads meshes; it writes no files next to them")
