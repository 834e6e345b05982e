"""Mesh file names in a URDF -> files on disk, and a cheap check that a file can be loaded.

Resolution, shared by ``kinfk check`` and the viewer:

- ``package://NAME/rest`` (also ``package:///NAME/rest``): ``rest`` under the first folder of
  package NAME that holds it, in the order of :mod:`kinfk.urdf.packages` (by folder name or
  package.xml name; ``--package``, ``--package-dir``, above the URDF, ``ROS_PACKAGE_PATH``, ...).
- ``file://`` URIs and plain paths: absolute as written, relative to the URDF's folder (never
  to the working directory).

Nothing here imports trimesh: :func:`sniff` checks extension and content against the formats
trimesh loads, so ``kinfk check`` stays quick.
"""

from __future__ import annotations

import os
import urllib.parse
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from .packages import search

# Formats trimesh loads (a subset of trimesh.available_formats(); tests hold it to that).
MESH_FORMATS = ("stl", "dae", "obj", "ply", "off", "glb", "gltf", "3mf")


@dataclass(frozen=True)
class Resolution:
    """Where a mesh file name points: ``path`` (None when not found) and every place looked at.

    ``looked`` holds the files tried; for a package found nowhere it is empty and ``searched``
    says where the package was looked for (``looked in ...``, see
    :meth:`kinfk.urdf.packages.PackageSearch.looked`).
    """

    uri: str
    path: Path | None
    looked: tuple[str, ...]
    package: str | None = None
    searched: str = ""


def resolve(uri: str, urdf_file: str | os.PathLike[str], packages: Mapping[str, str] | None = None) -> Resolution:
    """Resolve a URDF ``filename`` against the URDF at ``urdf_file``; ``packages`` is name -> folder
    or a :class:`~kinfk.urdf.packages.PackageSearch` (which also crawls its ``package_dirs``)."""
    base = Path(urdf_file).resolve().parent
    if uri.startswith("package://"):
        # 'package:///NAME/rest' (an extra slash, as some exporters write) means NAME, as pinocchio reads it
        name, _, rest = uri[len("package://") :].lstrip("/").partition("/")
        if not name:
            return Resolution(uri, None, (), "")
        looked = []
        where = search(packages)
        for root in where.roots(name, base):
            candidate = root / rest
            looked.append(str(candidate))
            if candidate.exists():
                return Resolution(uri, candidate, tuple(looked), name)
        return Resolution(uri, None, tuple(looked), name, "" if looked else where.looked(name, base))
    if uri.startswith("file://"):
        path = Path(urllib.parse.unquote(urllib.parse.urlparse(uri).path))
    else:
        path = Path(uri)
    candidate = path if path.is_absolute() else base / path
    return Resolution(uri, candidate if candidate.exists() else None, (str(candidate),))


def sniff(path: Path) -> str | None:
    """Why trimesh could not load ``path`` (a short reason), or None when it looks loadable.

    Checks the extension and the first bytes (and, for binary STL, the size the header promises);
    it does not parse the whole mesh.
    """
    ext = path.suffix.lower().lstrip(".")
    if ext not in MESH_FORMATS:
        return f"'.{ext}' is not a mesh format trimesh loads (expected one of {', '.join(MESH_FORMATS)})"
    try:
        size = path.stat().st_size
        with path.open("rb") as handle:
            head = handle.read(4096)
    except OSError as err:
        return f"cannot be opened: {err.strerror or err}"
    if size == 0:
        return "file is empty"
    text = head.lstrip(b"\xef\xbb\xbf \t\r\n").lower()
    if ext == "stl":  # binary STL: 80-byte header, triangle count, 50 bytes per triangle
        binary = size >= 84 and 84 + 50 * int.from_bytes(head[80:84], "little") == size
        ascii_stl = text.startswith(b"solid") and b"\x00" not in head  # binary headers may start with "solid" too
        return None if binary or ascii_stl else "neither ASCII STL nor a binary STL of the size its header gives"
    looks_right = {
        "dae": b"<collada" in text or _found(path, b"<collada"),
        "obj": b"\x00" not in head,  # OBJ is plain text
        "ply": text.startswith(b"ply"),
        "off": text[:4].rstrip().endswith(b"off"),
        "glb": head.startswith(b"glTF"),
        "gltf": text.startswith(b"{"),
        "3mf": head.startswith(b"PK"),  # a zip archive
    }
    return None if looks_right[ext] else f"content is not {ext.upper()}"


def _found(path: Path, needle: bytes, limit: int = 1 << 20) -> bool:
    """Whether ``needle`` (lower case) occurs in the first ``limit`` bytes (a long comment may come first)."""
    with path.open("rb") as handle:
        return needle in handle.read(limit).lower()
