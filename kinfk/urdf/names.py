"""Robot descriptions by name: the URDF and xacro files of installed description packages.

Where they are looked for: installed packages that ship a ``share`` tree (``cmeel.prefix/share``
in site-packages, as example-robot-data does), every ``ROS_PACKAGE_PATH`` entry and every
``AMENT_PREFIX_PATH`` prefix's ``share``. A robot is named ``PACKAGE/STEM`` (``STEM`` is the file
name without ``.urdf``/``.urdf.xacro``/``.xacro``), and by ``STEM`` alone when that is unique;
example-robot-data's files are under the package name ``example-robot-data``. A name that
matches several files is refused with all of them listed.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from ..errors import ArgumentError, UnknownNameError
from .packages import ament_shares, installed_shares, ros_package_path

SUFFIXES = (".urdf.xacro", ".urdf")  # a bare .xacro is usually a fragment (materials, macros)
_MAX_DEPTH = 6  # description packages keep their files a few folders down (robots/NAME/urdf/x.urdf)


@dataclass(frozen=True)
class Description:
    """One robot file found in ``package``; ``relative`` is its path inside the package without suffix."""

    package: str
    stem: str
    relative: str
    path: Path

    @property
    def file(self) -> str:
        """The path inside the package, suffix included."""
        return self.relative + self.path.name[len(self.stem) :]

    @property
    def names(self) -> tuple[str, ...]:
        """Every name it answers to, shortest first; the last is always unique."""
        return (self.stem, f"{self.package}/{self.stem}", f"{self.package}/{self.relative}", f"{self.package}/{self.file}")

    @property
    def name(self) -> str:
        return f"{self.package}/{self.stem}"


def share_folders() -> list[Path]:
    """Folders holding one folder per package, in the documented order (existing ones only)."""
    folders = [*installed_shares(), *ros_package_path(), *ament_shares()]
    return [f for f in dict.fromkeys(folders) if f.is_dir()]


def descriptions() -> list[Description]:
    """Every robot file in every package of :func:`share_folders`, sorted by name."""
    found: dict[Path, Description] = {}
    for share in share_folders():
        for package in sorted(p for p in share.iterdir() if p.is_dir()):
            for path in _robot_files(package):
                relative = _stem(path.relative_to(package).as_posix())
                found.setdefault(path.resolve(), Description(package.name, _stem(path.name), relative, path))
    return sorted(found.values(), key=lambda d: (d.name, str(d.path)))


def _robot_files(package: Path) -> list[Path]:
    files = []
    for root, dirs, names in os.walk(package):
        depth = len(Path(root).relative_to(package).parts)
        dirs[:] = sorted(d for d in dirs if not d.startswith(".")) if depth < _MAX_DEPTH else []
        files += [Path(root) / n for n in sorted(names) if n.endswith(SUFFIXES)]
    return files


def _stem(filename: str) -> str:
    for suffix in SUFFIXES:
        if filename.endswith(suffix):
            return filename[: -len(suffix)]
    return filename


def find_robot(name: str) -> Path:
    """The file of the robot called ``name`` (``STEM`` or ``PACKAGE/STEM``).

    Looked for in the installed description packages, ``ROS_PACKAGE_PATH`` and
    ``AMENT_PREFIX_PATH`` (this module's docstring); every call looks again.

    Args:
        name: ``STEM`` (the file name without ``.urdf``/``.urdf.xacro``) when it is unique, or
            ``PACKAGE/STEM``, ``PACKAGE/RELATIVE`` or ``PACKAGE/FILE`` (as ``kinfk robots`` lists).

    Returns:
        the path of the URDF or xacro file, for :func:`kinfk.load`.

    Raises:
        UnknownNameError: no robot file answers to ``name``; the message lists close matches.
        ArgumentError: the name is ambiguous; the message lists the full names to choose from.
    """
    known = descriptions()
    matches = [d for d in known if name in d.names]
    if len(matches) == 1:
        return matches[0].path
    if matches:
        choices = ", ".join(shortest_name(d, known) for d in matches[:8])
        raise ArgumentError(f"robot name '{name}' matches {len(matches)} files; name one of: {choices}")
    raise UnknownNameError("robot (or file)", name, sorted({n for d in known for n in d.names[:2]}))


def shortest_name(description: Description, known: list[Description]) -> str:
    """The shortest of ``description.names`` past the bare stem (which a new package could make
    ambiguous) that no other file in ``known`` answers to."""
    for candidate in description.names[1:]:
        if sum(candidate in d.names for d in known) == 1:
            return candidate
    return description.names[-1]
