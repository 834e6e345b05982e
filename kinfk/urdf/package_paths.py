"""The folders the package search (:mod:`kinfk.urdf.packages`) takes from the environment rather
than from the robot file: ``ROS_PACKAGE_PATH`` entries, ``AMENT_PREFIX_PATH`` shares, the
``cmeel.prefix/share`` folders of installed wheels and importable Python packages.
"""

from __future__ import annotations

import importlib.util
import os
import site
import sys
from pathlib import Path


def unset_paths() -> str:
    """``; ROS_PACKAGE_PATH is not set`` (or both, or ``''``): what a "looked in" list lacks."""
    unset = [var for var in ("ROS_PACKAGE_PATH", "AMENT_PREFIX_PATH") if not os.environ.get(var)]
    return f"; {' and '.join(unset)} {'is' if len(unset) == 1 else 'are'} not set" if unset else ""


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


def python_package(name: str) -> list[Path]:
    """The folder of the regular Python package ``name``: with an ``__init__``, since any folder on
    ``sys.path`` (the working directory's, for ``python -m``) is a namespace package."""
    try:
        spec = importlib.util.find_spec(name) if name.isidentifier() else None
    except (ImportError, ValueError):  # e.g. '__main__' in a process started with -c
        spec = None
    if spec is None or not spec.submodule_search_locations or spec.origin is None:
        return []
    if not os.path.basename(spec.origin).startswith("__init__."):
        return []
    return [Path(p) for p in spec.submodule_search_locations]
