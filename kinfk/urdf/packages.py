"""Where a ROS package's folder is: the one search that ``package://`` mesh names, xacro's
``$(find NAME)`` and robot names (``kinfk pose example-robot-data/panda``) all use.

Package NAME is looked for, in order: ``--package NAME=PATH``; a folder named NAME above the URDF
(or holding a folder named NAME); each ``ROS_PACKAGE_PATH`` entry (``entry/NAME`` or the entry
itself when it is called NAME); each ``AMENT_PREFIX_PATH`` prefix (``prefix/share/NAME``);
installed description packages (``cmeel.prefix/share/NAME`` in site-packages, as
example-robot-data ships, or an importable Python package called NAME).
"""

from __future__ import annotations

import importlib.util
import os
import site
import sys
from collections.abc import Mapping
from pathlib import Path


def package_roots(name: str, base: Path, packages: Mapping[str, str]) -> list[Path]:
    """Candidate folders for package ``name``, in the documented order (existing ones only)."""
    roots: list[Path] = []
    if name in packages:
        roots.append(Path(packages[name]).expanduser())
    for folder in (base, *base.parents):
        if folder.name == name:
            roots.append(folder)
        elif (folder / name).is_dir():
            roots.append(folder / name)
    for entry in ros_package_path():
        roots.append(entry if entry.name == name else entry / name)
    for share in ament_shares() + installed_shares():
        roots.append(share / name)
    try:
        spec = importlib.util.find_spec(name) if name.isidentifier() else None
    except (ImportError, ValueError):  # e.g. '__main__' in a process started with -c
        spec = None
    if spec is not None and spec.submodule_search_locations:
        roots.extend(Path(p) for p in spec.submodule_search_locations)
    unique: list[Path] = []
    for root in roots:
        if root not in unique and root.is_dir():
            unique.append(root)
    return unique


def ros_package_path() -> list[Path]:
    """The folders of ``ROS_PACKAGE_PATH``, in order."""
    return [Path(p) for p in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if p]


def ament_shares() -> list[Path]:
    """``PREFIX/share`` of every ``AMENT_PREFIX_PATH`` prefix, in order."""
    return [Path(p) / "share" for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]


def installed_shares() -> list[Path]:
    """``cmeel.prefix/share`` of every site-packages folder: where wheels such as
    example-robot-data install their ``share/NAME`` trees."""
    dirs = [Path(p) for p in sys.path if p.endswith("site-packages")]
    try:
        dirs += [Path(p) for p in site.getsitepackages()]
    except AttributeError:  # some virtualenv builds lack it
        pass
    return [d / "cmeel.prefix" / "share" for d in dict.fromkeys(dirs)]
