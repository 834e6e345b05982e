"""Mesh file names in a URDF -> files on disk, the folders they may be read from, and a cheap
check that a file can be loaded.

Resolution, shared by ``kinfk check``, the viewer, ``kinfk export`` and ``kinfk expand``:

- ``package://NAME/rest`` (also ``package:///NAME/rest``): ``rest`` under the first folder of
  package NAME that holds it, in the order of :mod:`kinfk.urdf.packages` (by folder name or
  package.xml name; ``--package``, ``--package-dir``, above the URDF, ``ROS_PACKAGE_PATH``, ...).
- ``file://`` URIs and plain paths: absolute as written, relative to the URDF's folder (never
  to the working directory). A ``file://`` URI whose host is not empty or ``localhost``
  (``file://meshes/link.stl``: a relative path written as a URI, so ``meshes`` parses as a host)
  is read as the relative path it was meant to be, ``meshes/link.stl``, as yourdfpy reads it
  (:func:`file_uri_host` tells the reader to warn that it is not well-formed).

A robot file may be someone else's (a pull request's), so a mesh is read only from the folders
that are the robot's (:class:`Folders`): below the robot's own tree
(:func:`kinfk.urdf.packages.robot_tree`), below the package folder its ``package://`` name
resolved to, and below the folders the user named (``--package``, ``--package-dir``,
``--mesh-dir``: :class:`MeshAccess`), ``..`` and symlinks resolved, with no hidden file or folder
below that folder. Any other name is *refused* before anything looks at it, so a refusal reads
the same whether the file exists or not (a pull request cannot probe the runner's disk through
check's findings) and no output copies it; ``--trust-meshes`` reads any path. The files a mesh
names in turn (glTF buffers, OBJ materials, textures) are held to the same folders by the viewer
(:mod:`kinfk.view.mesh_files`), and only regular files are opened (:func:`open_regular`).

Nothing here imports trimesh: :func:`sniff` checks extension and content against the formats
trimesh loads, so ``kinfk check`` stays quick.
"""

from __future__ import annotations

import errno
import os
import stat
import urllib.parse
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO

from .packages import PackageSearch, real_path

# Formats trimesh loads (a subset of trimesh.available_formats(); tests hold it to that).
MESH_FORMATS = ("stl", "dae", "obj", "ply", "off", "glb", "gltf", "3mf")
NOT_REGULAR = "not a regular file"  # open_regular's refusal (a FIFO, a device, a folder)
TRUST_HINT = "--mesh-dir DIR adds a folder; --trust-meshes reads any path, for a robot file you trust"
# What git leaves in place of a file tracked by Git LFS when the clone did not fetch it (git-lfs's spec).
LFS_POINTER = b"version https://git-lfs.github.com/spec/v1"
LFS_REASON = "a Git LFS pointer, not the mesh: run `git lfs pull`"


@dataclass(frozen=True)
class MeshAccess:
    """What the user allows besides the robot's tree and its packages: the folders ``dirs``
    (``--mesh-dir``, ``mesh_dirs=``; resolved) and, with ``trust`` (``--trust-meshes``,
    ``trust_meshes=True``), any path at all: :attr:`kinfk.urdf.read_options.ReadOptions.mesh_access`."""

    dirs: tuple[Path, ...] = ()
    trust: bool = False


@dataclass(frozen=True)
class Folders:
    """Where a mesh file and the files it names may be read from: below one of ``roots``
    (resolved folders) with no hidden file or folder below it, or, with ``anywhere``
    (``--trust-meshes``), any path."""

    roots: tuple[Path, ...]
    anywhere: bool = False

    def admits(self, path: Path) -> bool:
        """Whether the absolute ``path`` may be read, decided from its name and the symlinks on
        its way (resolved), never from whether it exists."""
        if self.anywhere:
            return True
        real = real_path(path)
        return real is not None and any(real.is_relative_to(root) and not _hidden(real.relative_to(root)) for root in self.roots)

    def adding(self, folder: Path | None) -> Folders:
        """These folders and the resolved ``folder`` (a package's, for the meshes its name resolved in)."""
        return self if self.anywhere or folder is None else Folders(tuple(dict.fromkeys((*self.roots, folder))))

    def __str__(self) -> str:
        return "any folder (--trust-meshes)" if self.anywhere else ", ".join(map(str, self.roots))


def folders(base: Path, where: PackageSearch, access: MeshAccess | None) -> Folders:
    """The :class:`Folders` of every mesh of a robot file in the resolved folder ``base``: its tree,
    the ``--package`` and ``--package-dir`` folders of the search ``where``, and ``access``'s
    folders (a ``package://`` mesh adds its package's folder)."""
    access = access or MeshAccess()
    if access.trust:
        return Folders((), anywhere=True)
    named = [Path(p).expanduser() for p in where.named.values()]
    found = [where.real(p) for p in (where.tree(base), *named, *where.package_dirs)]
    return Folders(tuple(dict.fromkeys([*(p for p in found if p is not None), *access.dirs])))


@dataclass(frozen=True)
class Resolution:
    """Where a mesh file name points: ``path`` (None when not found or refused) and every place
    looked at.

    ``looked`` holds the files tried; for a package found nowhere it is empty and ``searched``
    says where the package was looked for (``looked in ...``, see
    :meth:`kinfk.urdf.packages.PackageSearch.looked`). ``refused``: the name is outside
    ``folders`` (nothing was looked at); ``error``: looking for the file failed (``Permission
    denied``, ``File name too long``). ``folders``: where the file and the files it names may be
    read from (for a refused name: the folders it is not in).
    """

    uri: str
    path: Path | None
    looked: tuple[str, ...]
    package: str | None = None
    searched: str = ""
    refused: bool = False
    error: str = ""
    folders: Folders | None = None


def resolve(
    uri: str,
    urdf_file: str | os.PathLike[str],
    where: PackageSearch | None = None,
    access: MeshAccess | None = None,
) -> Resolution:
    """Resolve a URDF ``filename`` against the URDF at ``urdf_file``; ``where`` is the package
    search (:meth:`kinfk.urdf.read_options.ReadOptions.search`; None: no ``--package`` nor
    ``--package-dir``); ``access`` adds folders or lifts the limit (None: the robot's folders only)."""
    base = Path(urdf_file).resolve().parent
    where = PackageSearch() if where is None else where
    allowed = folders(base, where, access)  # base: the file resolved once per mesh, not twice
    if uri.startswith("package://"):
        # 'package:///NAME/rest' (an extra slash, as some exporters write) means NAME, as pinocchio reads it
        name, _, rest = uri[len("package://") :].lstrip("/").partition("/")
        return _in_package(uri, name, rest, base, where, allowed) if name else Resolution(uri, None, (), "")
    path = Path(file_uri_path(uri) if uri.startswith("file://") else uri)
    candidate = path if path.is_absolute() else base / path
    if not allowed.admits(candidate):
        return Resolution(uri, None, (), refused=True, folders=allowed)
    found = _look(candidate)
    if isinstance(found, str):
        return Resolution(uri, None, (str(candidate),), error=found)
    return Resolution(uri, candidate if found else None, (str(candidate),), folders=allowed)


def file_uri_host(uri: str) -> str | None:
    """The host a ``file://`` URI names where it means a path (``meshes`` of
    ``file://meshes/link.stl``), None for any other name: not a ``file://`` URI, or a well-formed
    one (``file:///abs/x.stl``, ``file://localhost/abs/x.stl``). Decided from the text alone."""
    host = _file_uri_parts(uri)[0] if uri.startswith("file://") else ""
    return host if host and host.lower() != "localhost" else None


def file_uri_path(uri: str) -> str:
    """The path a ``file://`` URI names, percent-decoded: the path of a well-formed one, and for
    one with a host (:func:`file_uri_host`) the host and path as one relative path, as yourdfpy
    reads it (``file://meshes/link.stl`` is ``meshes/link.stl``, ``file://..%2fx.stl`` is
    ``../x.stl``: :class:`Folders` then judges it like any relative name)."""
    host, path = _file_uri_parts(uri)
    return urllib.parse.unquote(host + path if file_uri_host(uri) else path)


def _file_uri_parts(uri: str) -> tuple[str, str]:
    """``(host, path)`` of ``file://host/path?query#fragment`` as written, split where urllib splits
    them (not urllib itself: it raises on a ``[`` in the host, which a name from a file may hold)."""
    rest = uri[len("file://") :]
    for mark in "?#":
        rest = rest.partition(mark)[0]
    host, slash, path = rest.partition("/")
    return host, slash + path


def _in_package(uri: str, name: str, rest: str, base: Path, where: PackageSearch, allowed: Folders) -> Resolution:
    """:func:`resolve` of ``package://name/rest``: the first package folder holding ``rest``, the
    file staying below that folder (or another allowed one)."""
    looked: list[str] = []
    refused = False
    for root in where.roots(name, base):
        candidate, own = root / rest, allowed.adding(where.real(root))
        if not own.admits(candidate):
            refused = True
            continue
        looked.append(str(candidate))
        found = _look(candidate)
        if isinstance(found, str):
            return Resolution(uri, None, tuple(looked), name, error=found)
        if found:
            return Resolution(uri, candidate, tuple(looked), name, folders=own)
    if refused:
        return Resolution(uri, None, (), name, refused=True, folders=allowed)
    return Resolution(uri, None, tuple(looked), name, "" if looked else where.looked(name, base))


def _look(path: Path) -> bool | str:
    """Whether ``path`` exists, or why that cannot be told (``Permission denied``, ``File name too long``)."""
    try:
        os.stat(path)
    except (FileNotFoundError, NotADirectoryError):
        return False
    except OSError as err:
        return err.strerror or str(err)
    except ValueError as err:  # a NUL in the name (file:///a%00b)
        return str(err)
    return True


def _hidden(relative: Path) -> bool:
    return any(part.startswith(".") for part in relative.parts)


def open_regular(path: Path) -> BinaryIO:
    """``path`` open for reading, when it is a regular file.

    Raises:
        OSError: it cannot be opened, or it is a FIFO, a device or a folder (``strerror``
            :data:`NOT_REGULAR`); opened without blocking, so a FIFO nobody writes to is refused,
            not waited on.
    """
    fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            raise OSError(errno.EINVAL, NOT_REGULAR, str(path))
        return os.fdopen(fd, "rb")
    except BaseException:
        os.close(fd)
        raise


def sniff(path: Path) -> str | None:
    """Why trimesh could not load ``path`` (a short reason), or None when it looks loadable.

    Checks the extension and the first bytes (and, for binary STL, the size the header promises);
    it does not parse the whole mesh. A Git LFS pointer is said to be one whatever its extension:
    fetching the file is the fix either way.
    """
    ext = path.suffix.lower().lstrip(".")
    try:
        with open_regular(path) as handle:
            size = os.fstat(handle.fileno()).st_size
            head = handle.read(4096)
    except OSError as err:
        return f"cannot be opened: {err.strerror or err}"
    if is_lfs_pointer(head):
        return LFS_REASON
    if ext not in MESH_FORMATS:
        return f"'.{ext}' is not a mesh format trimesh loads (expected one of {', '.join(MESH_FORMATS)})"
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


def is_lfs_pointer(head: bytes) -> bool:
    """Whether a file that starts with ``head`` is a Git LFS pointer (:data:`LFS_POINTER`)."""
    return head.startswith(LFS_POINTER)


def _found(path: Path, needle: bytes, limit: int = 1 << 20) -> bool:
    """Whether ``needle`` (lower case) occurs in the first ``limit`` bytes (a long comment may come first)."""
    with open_regular(path) as handle:
        return needle in handle.read(limit).lower()
