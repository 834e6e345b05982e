"""Loading a robot: a URDF or xacro file (:func:`load`) or URDF text (:func:`load_string`) -> :class:`~kinfk.Robot`."""

from __future__ import annotations

import os
from collections.abc import Collection, Iterable, Mapping

from . import urdf
from .robot import Robot
from .urdf.packages import PackageSearch


def load(
    path: str | os.PathLike[str],
    *,
    xacro_args: Mapping[str, str] | None = None,
    packages: Mapping[str, str] | None = None,
    package_dirs: Iterable[str | os.PathLike[str]] = (),
    strict: bool = False,
    xacro: bool | None = None,
    trust_xacro: bool = False,
    xacro_env: Collection[str] = (),
) -> Robot:
    """Load the robot file at ``path``: URDF, or ``.xacro`` expanded with the xacro package.

    Lenient by default: a file loads when its kinematics is defined, and every finding about the
    rest (inertials, geometry, limits, ...) is kept in ``robot.findings``. xacro runs without code
    execution, reading files only below the file's folder (or package) and the package folders
    (README, Safety); messages about its output name it ``PATH#expanded``.

    Args:
        path: the URDF or xacro file (an installed robot's: ``find_robot("panda")``).
        xacro_args: ``<xacro:arg>`` values, name -> value.
        packages: package name -> folder for ``$(find pkg)`` and ``package://``, looked at before
            ``package_dirs``, the package above the file, ``ROS_PACKAGE_PATH``,
            ``AMENT_PREFIX_PATH`` and installed description packages (:mod:`kinfk.urdf.packages`).
        package_dirs: folders to crawl for packages, as ROS_PACKAGE_PATH is (a package is found by
            its package.xml ``<name>`` or its folder's name), like pinocchio's ``package_dirs``.
        strict: refuse the file on any error, not only on a blocking one.
        xacro: True expands a file of any name, False reads even a ``.xacro`` file as URDF, None
            expands the files whose name ends in ``.xacro``.
        trust_xacro: xacro's full behaviour (any Python, file or variable), for a file you trust.
        xacro_env: the environment variables a sandboxed file may read with ``$(env NAME)``.

    Returns:
        the :class:`Robot`.

    Raises:
        InvalidRobotError: a blocking error leaves the poses undefined (with ``strict``: any
            error); every error found is in ``.findings``. :class:`~kinfk.URDFSyntaxError`, a
            subclass, when the file is not well-formed, safe XML or a xacro file cannot be expanded.
        InputFileError: the file is missing, a folder, not a regular file or not readable.
        ArgumentError: ``xacro_args`` names an argument the file does not declare, or a
            ``package_dirs`` entry is not a folder.
    """
    search = PackageSearch(packages, package_dirs)  # one crawl for every $(find) of the expansion
    return Robot(urdf.load(path, xacro_args, search, strict, xacro, trust_xacro=trust_xacro, xacro_env=xacro_env))


def load_string(text: str | bytes, file: str = "<string>", *, strict: bool = False) -> Robot:
    """Load a robot from URDF text (not xacro: expand it first, or :func:`load` the file).

    Args:
        text: the URDF document, str or bytes.
        file: the name used in error messages and findings.
        strict: refuse the text on any error, not only on a blocking one.

    Returns:
        the :class:`Robot`.

    Raises:
        InvalidRobotError: as for :func:`load` (:class:`~kinfk.URDFSyntaxError`: not well-formed, safe XML).
    """
    return Robot(urdf.parse(text, file, strict))
