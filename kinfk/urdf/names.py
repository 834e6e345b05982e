"""Robot descriptions by name: the URDF and xacro files of installed description packages.

Where they are looked for (the package search of :mod:`kinfk.urdf.packages`): the packages a crawl
of each ``package_dirs`` folder (``--package-dir``) finds, installed packages that ship a ``share``
tree (``cmeel.prefix/share`` in site-packages, as example-robot-data does), the packages a crawl of
each ``ROS_PACKAGE_PATH`` entry finds and, as before crawling, each subfolder of such an entry or
``package_dirs`` folder, and every ``AMENT_PREFIX_PATH`` prefix's ``share``. A robot is named
``PACKAGE/STEM`` (``STEM`` is the file name without ``.urdf``/``.urdf.xacro``/``.xacro``), and by
``STEM`` alone when that is unique. The robot files are those ``kinfk check DIR`` checks
(:mod:`kinfk.urdf.robot_file`): every ``.urdf``, and every ``.xacro`` but files of macros,
properties or materials only (what a robot includes) and MoveIt's ``.srdf.xacro``. A crawled
package is named by its package.xml ``<name>``, a share's by its folder, and each answers to the
other name too: example-robot-data's files are ``example-robot-data/...`` (its folder) and
``example_robot_descriptions/...`` (its package.xml).
A name that matches several files is refused with all of them listed.
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from ..errors import ArgumentError, UnknownNameError
from . import packages
from .packages import IGNORE_MARKERS, PackageSearch, listing, unset_paths
from .read_options import ReadOptions
from .robot_file import is_robot_file

SUFFIXES = (".urdf.xacro", ".urdf", ".xacro")  # stripped from a file name to make its STEM, longest first
_MAX_DEPTH = 6  # description packages keep their files a few folders down (robots/NAME/urdf/x.urdf)
GET_SOME = (
    "pip install example-robot-data installs dozens (panda, ur5_robot, talos_full_v2, solo12, ...), "
    "--package-dir DIR or ROS_PACKAGE_PATH adds a workspace's; or give the path of a URDF or xacro file"
)


@dataclass(frozen=True)
class Description:
    """One robot file found in ``package``; ``relative`` is its path inside the package without
    suffix; ``aliases`` are the package's other names (its folder's or its package.xml's)."""

    package: str
    stem: str
    relative: str
    path: Path
    aliases: tuple[str, ...] = ()

    @property
    def file(self) -> str:
        """The path inside the package, suffix included."""
        return self.relative + self.path.name[len(self.stem) :]

    @property
    def names(self) -> tuple[str, ...]:
        """Every name it answers to, shortest first with ``package``, then with each alias."""
        return (
            self.stem,
            *(f"{package}/{tail}" for package in (self.package, *self.aliases) for tail in (self.stem, self.relative, self.file)),
        )

    @property
    def name(self) -> str:
        return f"{self.package}/{self.stem}"


def package_folders(search: PackageSearch | None = None) -> list[tuple[Path, str, tuple[str, ...]]]:
    """``(folder, name, aliases)`` of every package robot names come from, in the documented order."""
    search = PackageSearch() if search is None else search
    found: list[tuple[Path, str, tuple[str, ...]]] = []

    def shares(folders: Iterable[Path]) -> None:
        for share in folders:
            for sub in packages._subfolders(share):
                if any((sub / marker).exists() for marker in IGNORE_MARKERS):
                    continue
                manifest = search.manifest_name(sub)
                found.append((sub, sub.name, (manifest,) if manifest and manifest != sub.name else ()))

    def crawls(roots: Iterable[Path]) -> None:
        for root in roots:
            for package in search.crawl(root).packages:
                found.append((package.path, package.names[0], package.names[1:]))
        # A plain folder of URDFs below a crawled folder stays a package, as before crawling; the
        # files of a package it holds are named by that package (found first).
        shares(root for root in roots if not any((root / m).exists() for m in ("package.xml", *IGNORE_MARKERS)))

    crawls(search.package_dirs)
    shares(packages.installed_shares())
    crawls(packages.ros_package_path())
    shares(packages.ament_shares())
    return found


def places(search: PackageSearch | None = None) -> list[str]:
    """Where :func:`descriptions` looks, in its order, for messages: each crawled folder with its
    package count, each share folder that exists."""
    search = PackageSearch() if search is None else search
    where = [str(search.crawl(root)) for root in search.package_dirs]
    where += [str(share) for share in packages.installed_shares() if share.is_dir()]
    where += [str(search.crawl(root)) for root in packages.ros_package_path()]
    where += [str(share) for share in packages.ament_shares() if share.is_dir()]
    return list(dict.fromkeys(where))


def looked(search: PackageSearch | None = None) -> str:
    """``looked in A, B and N more; ROS_PACKAGE_PATH is not set``: where robot names come from."""
    where = places(search)
    if not where:
        return f"nothing to look in: no cmeel.prefix/share in site-packages, no --package-dir{unset_paths()}"
    return f"looked in {listing(where)}{unset_paths()}"


def descriptions(search: PackageSearch | None = None) -> list[Description]:
    """Every robot file in every package of :func:`package_folders`, sorted by name (a file two
    packages hold, a package in a crawled folder's subfolder, is named by the first)."""
    found: dict[Path, Description] = {}
    for package, name, aliases in package_folders(search):
        for path in _robot_files(package):
            relative = _stem(path.relative_to(package).as_posix())
            found.setdefault(path.resolve(), Description(name, _stem(path.name), relative, path, aliases))
    return sorted(found.values(), key=lambda d: (d.name, str(d.path)))


def _robot_files(package: Path) -> list[Path]:
    files = []
    for root, dirs, names in os.walk(package):
        depth = len(Path(root).relative_to(package).parts)
        dirs[:] = sorted(d for d in dirs if not d.startswith(".")) if depth < _MAX_DEPTH else []
        files += [Path(root) / n for n in sorted(names) if is_robot_file(os.path.join(root, n))]
    return files


def _stem(filename: str) -> str:
    for suffix in SUFFIXES:
        if filename.endswith(suffix):
            return filename[: -len(suffix)]
    return filename


def find_robot(name: str, *, package_dirs: Iterable[str | os.PathLike[str]] = ()) -> Path:
    """The file of the robot called ``name`` (``STEM`` or ``PACKAGE/STEM``).

    Looked for in the packages of ``package_dirs``, the installed description packages,
    ``ROS_PACKAGE_PATH`` and ``AMENT_PREFIX_PATH`` (this module's docstring); every call looks again.

    Args:
        name: ``STEM`` (the file name without ``.urdf``/``.urdf.xacro``/``.xacro``) when it is unique, or
            ``PACKAGE/STEM``, ``PACKAGE/RELATIVE`` or ``PACKAGE/FILE`` (as ``kinfk robots`` lists).
        package_dirs: folders to crawl for packages, as ``--package-dir``.

    Returns:
        the path of the URDF or xacro file, for :func:`kinfk.load`.

    Raises:
        UnknownNameError: no robot file answers to ``name``; the message lists close matches (or,
            with no description anywhere, how to get some) and where it looked.
        ArgumentError: the name is ambiguous; the message lists the full names to choose from.
            Also: a ``package_dirs`` entry is not a folder.
    """
    search = ReadOptions.of(package_dirs=package_dirs).search()
    known = descriptions(search)
    matches = [d for d in known if name in d.names]
    if len(matches) == 1:
        return matches[0].path
    if matches:
        choices = ", ".join(shortest_name(d, known) for d in matches[:8])
        raise ArgumentError(f"robot name '{name}' matches {len(matches)} files; name one of: {choices}")
    if not known:
        raise UnknownNameError("robot (or file)", name, (), empty=none_installed(search))
    valid = sorted({n for d in known for n in d.names[:2]})
    raise UnknownNameError("robot (or file)", name, valid, looked=looked(search))


def none_installed(search: PackageSearch | None = None) -> str:
    """What to say when there are no robot descriptions at all: where kinfk looked, how to get some."""
    return f"no robot descriptions are installed ({looked(search)}); {GET_SOME}"


def shortest_name(description: Description, known: list[Description]) -> str:
    """The shortest of ``description.names`` past the bare stem (which a new package could make
    ambiguous) that no other file in ``known`` answers to."""
    for candidate in description.names[1:]:
        if sum(candidate in d.names for d in known) == 1:
            return candidate
    return description.names[-1]
