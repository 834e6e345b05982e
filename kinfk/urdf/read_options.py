"""How to read a robot file: one frozen :class:`ReadOptions`, built once at the edge (the command
line's ``--xacro-arg``, ``--package``, ``--package-dir``, ``--xacro``, ``--trust-xacro``,
``--xacro-env``, ``--mesh-dir`` and ``--trust-meshes``, or the keywords of :func:`kinfk.load`,
:func:`kinfk.check.check_file` and the viewer) and handed down to everything that reads the file,
expands its xacro, looks for its packages or reads its meshes.
"""

from __future__ import annotations

import os
from collections.abc import Collection, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import TypeVar

from ..errors import ArgumentError
from .meshes import MeshAccess
from .packages import PackageSearch

_NONE: Mapping[str, str] = MappingProxyType({})
T = TypeVar("T")


@dataclass(frozen=True)
class ReadOptions:
    """How a robot file is read; every field has the default a plain ``kinfk.load(path)`` uses.

    Attributes:
        xacro_args: ``<xacro:arg>`` values, name -> value (``--xacro-arg NAME:=VALUE``).
        packages: package name -> folder for ``$(find NAME)`` and ``package://NAME``, looked at
            first (``--package NAME=PATH``; :mod:`kinfk.urdf.packages` gives the whole order);
            made absolute (``~`` expanded; a relative folder is relative to the current folder,
            not to the robot file: ``$(find NAME)`` then names the same folder from any file).
        package_dirs: folders to crawl for packages, as ROS_PACKAGE_PATH is (``--package-dir``;
            made absolute, as ``packages`` are).
        xacro: True expands a file of any name, False reads even a ``.xacro`` file as URDF, None
            expands the files whose name ends in ``.xacro``.
        trust_xacro: xacro's full behaviour (any Python, file or variable), for a file you trust.
        xacro_env: the environment variables a sandboxed file may read with ``$(env NAME)``.
        mesh_dirs: folders mesh files may also be read from (``--mesh-dir``; resolved): by default
            only the robot's own tree and its packages' folders are (:mod:`kinfk.urdf.meshes`).
        trust_meshes: read a mesh file wherever it is (``--trust-meshes``), for a file you trust.

    The value is checked when it is made, so a mistake is one error before any file is read;
    :meth:`of` makes one from the keywords' looser types (any mapping, lists of str or paths).

    Raises:
        ArgumentError: a ``package_dirs`` or ``mesh_dirs`` entry is not a folder, or
            ``package_dirs``, ``mesh_dirs`` or ``xacro_env`` is one string instead of a list.
    """

    xacro_args: Mapping[str, str] = field(default_factory=dict)
    packages: Mapping[str, str] = field(default_factory=dict)
    package_dirs: tuple[Path, ...] = ()
    xacro: bool | None = None
    trust_xacro: bool = False
    xacro_env: tuple[str, ...] = ()
    mesh_dirs: tuple[Path, ...] = ()
    trust_meshes: bool = False

    def __post_init__(self) -> None:
        fix = object.__setattr__  # frozen: the normalised fields are set once, here
        fix(self, "xacro_args", MappingProxyType({str(k): str(v) for k, v in self.xacro_args.items()}))
        fix(self, "packages", MappingProxyType({str(k): _absolute(v) for k, v in self.packages.items()}))
        fix(self, "package_dirs", _folders(self.package_dirs, "package_dirs", "--package-dir", "folders to crawl for packages"))
        fix(self, "mesh_dirs", _folders(self.mesh_dirs, "mesh_dirs", "--mesh-dir", "folders mesh files may be read from", True))
        fix(self, "xacro_env", tuple(str(name) for name in _listed(self.xacro_env, "xacro_env", "variable names")))
        fix(self, "trust_xacro", bool(self.trust_xacro))
        fix(self, "trust_meshes", bool(self.trust_meshes))

    @classmethod
    def of(
        cls,
        *,
        xacro_args: Mapping[str, str] | None = None,
        packages: Mapping[str, str] | None = None,
        package_dirs: Iterable[str | os.PathLike[str]] = (),
        xacro: bool | None = None,
        trust_xacro: bool = False,
        xacro_env: Collection[str] = (),
        mesh_dirs: Iterable[str | os.PathLike[str]] = (),
        trust_meshes: bool = False,
    ) -> ReadOptions:
        """The options of the keywords :func:`kinfk.load`, :func:`kinfk.check.check_file` and the
        viewer take (the attributes above, in any mapping, list or path type)."""
        if (
            cls is ReadOptions
            and xacro_args is None
            and packages is None
            and xacro is None
            and not (trust_xacro or trust_meshes)
            and all(type(given) is tuple and not given for given in (package_dirs, xacro_env, mesh_dirs))
        ):
            return _DEFAULT  # a plain kinfk.load(path): nothing to normalise
        return cls(
            xacro_args=xacro_args or _NONE,
            packages=packages or _NONE,
            package_dirs=tuple(Path(os.fspath(p)) for p in _listed(package_dirs, "package_dirs", "folders")),
            xacro=xacro,
            trust_xacro=trust_xacro,
            xacro_env=tuple(_listed(xacro_env, "xacro_env", "variable names")),
            mesh_dirs=tuple(Path(os.fspath(p)) for p in _listed(mesh_dirs, "mesh_dirs", "folders")),
            trust_meshes=trust_meshes,
        )

    def search(self) -> PackageSearch:
        """A new package search of :attr:`packages` and :attr:`package_dirs`: one per read (it
        keeps what it crawled, so the next read sees the folders as they are then)."""
        return PackageSearch(self.packages, self.package_dirs)

    @property
    def mesh_access(self) -> MeshAccess:
        """Where mesh files may be read besides the robot's tree and its packages."""
        return MeshAccess(self.mesh_dirs, self.trust_meshes)

    def expands(self, path: str) -> bool:
        """Whether the file ``path`` is expanded with xacro (:attr:`xacro`, else by its name)."""
        return path.endswith(".xacro") if self.xacro is None else self.xacro


def _listed(given: Iterable[T], keyword: str, what: str) -> Iterable[T]:
    """``given``, refused when it is one string or path where a list of them is meant."""
    if isinstance(given, (str, bytes, os.PathLike)):
        raise ArgumentError(f"{keyword}={os.fsdecode(given)!r}: expected a list of {what}, e.g. [{given!r}]")
    return given


def _absolute(folder: str | os.PathLike[str]) -> str:
    """``folder`` with ``~`` expanded, relative to the current folder made absolute (not resolved:
    a symlinked workspace keeps its name in messages). Made once, here: xacro reads a relative
    ``$(find NAME)`` against the including file's folder (``./a/b/urdf/a/b/...``)."""
    return os.path.abspath(os.path.expanduser(os.fspath(folder)))


def _folders(given: Iterable[Path], keyword: str, flag: str, what: str, resolve: bool = False) -> tuple[Path, ...]:
    """``given`` as folders (``~`` expanded, made absolute; resolved with ``resolve``), each once, in order."""
    found = []
    for folder in _listed(given, keyword, "folders"):
        path = Path(os.fspath(folder)).expanduser()
        if not os.path.isdir(path):
            raise ArgumentError(f"{flag} {path}: not a folder ({keyword}= takes {what})")
        found.append(path.resolve() if resolve else Path(_absolute(path)))
    return tuple(dict.fromkeys(found))


_DEFAULT = ReadOptions()  # frozen: shared by every read with the defaults
