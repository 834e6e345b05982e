"""Loading a robot: a URDF or xacro file (:func:`load`), URDF text (:func:`load_string`) or a
``yourdfpy.URDF`` object (:func:`from_yourdfpy`) -> :class:`~kinfk.Robot`."""

from __future__ import annotations

import os
from collections.abc import Collection, Iterable, Mapping
from typing import Any

from . import urdf
from .errors import ArgumentError
from .robot import Robot
from .urdf.read_options import ReadOptions
from .urdf.robot_text import RobotText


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
    kernel: str | None = None,
    threads: int | None = None,
) -> Robot:
    """Load the robot file at ``path``: URDF, or ``.xacro`` expanded with the xacro package.

    Lenient by default: a file loads when its kinematics is defined, and every finding about the
    rest (inertials, geometry, limits, ...) is kept in ``robot.findings``. A file whose kinematics
    is written plainly (:mod:`kinfk.urdf.kinematics`) is posed from a first read of its joints, and
    the rest of it is read the first time ``robot.findings``, ``robot.model`` or ``robot.link()``
    is asked for (the same findings; ``strict`` reads it all at once). xacro runs without code
    execution, reading files only below the file's folder (or package) and the package folders
    (README, Safety); its findings are at the xacro source that wrote them, with the macro calls
    that made them, and ``robot.model.file`` names xacro's output ``PATH#expanded``.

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
        kernel: the robot's kernel, ``"compiled"`` or ``"numpy"``; None: ``KINFK_KERNEL``, else
            the compiled one where it was built (:attr:`Robot.kernel`).
        threads: the threads a large batch may run on; None: this machine's cores, at most 8
            (:attr:`Robot.threads`).

    Returns:
        the :class:`Robot`.

    Raises:
        InvalidRobotError: a blocking error leaves the poses undefined (with ``strict``: any
            error); every error found is in ``.findings``. :class:`~kinfk.URDFSyntaxError`, a
            subclass, when the file is not well-formed, safe XML or a xacro file cannot be expanded.
        InputFileError: the file is missing, a folder, not a regular file or not readable.
        ArgumentError: ``xacro_args`` names an argument the file does not declare, a
            ``package_dirs`` entry is not a folder, or ``kernel`` or ``threads`` is not as described.
    """
    options = ReadOptions.of(
        xacro_args=xacro_args, packages=packages, package_dirs=package_dirs,
        xacro=xacro, trust_xacro=trust_xacro, xacro_env=xacro_env,
    )  # fmt: skip
    return _robot(urdf.read_robot_file(path, options), strict, kernel, threads)


def _robot(text: RobotText, strict: bool, kernel: str | None, threads: int | None) -> Robot:
    """The robot of URDF text: a plainly written file's kinematics first, the rest read when
    asked for (:mod:`kinfk.urdf.kinematics`); any other file, and any with ``strict``, read in full now."""
    read = None if strict else urdf.read_plain(text)
    if read is None:
        return Robot(urdf.parse(text.data, text.label, strict, text.sources), kernel=kernel, threads=threads)
    return Robot(read[0], kernel=kernel, threads=threads, details=read[1])


def load_string(
    text: str | bytes, file: str = "<string>", *, strict: bool = False, kernel: str | None = None, threads: int | None = None
) -> Robot:
    """Load a robot from URDF text (not xacro: expand it first, or :func:`load` the file).

    Args:
        text: the URDF document, str or bytes.
        file: the name used in error messages and findings.
        strict: refuse the text on any error, not only on a blocking one.
        kernel, threads: the robot's solver settings, as for :func:`load`.

    Returns:
        the :class:`Robot`.

    Raises:
        InvalidRobotError: as for :func:`load` (:class:`~kinfk.URDFSyntaxError`: not well-formed, safe XML).
        ArgumentError: ``kernel`` or ``threads`` is not as :func:`load` describes.
    """
    return _robot(RobotText(text.encode("utf-8") if isinstance(text, str) else text, file), strict, kernel, threads)


def from_yourdfpy(urdf: Any, *, strict: bool = False, kernel: str | None = None, threads: int | None = None) -> Robot:
    """The robot a ``yourdfpy.URDF`` object describes, as it is now (edits made in memory count;
    no file is read): the same model as :func:`load` of the file it was loaded from.

    The object is written as URDF text (every number at full precision, origins as ``xyz`` and
    ``rpy`` of its matrices, mesh filenames as written) and read by kinfk's reader, so every check
    and finding of :func:`load` applies (``robot.findings``). Their line numbers count in that
    text, named ``<yourdfpy NAME>``; the element each names locates it. yourdfpy's own writer is
    not used: it drops ``<mimic>`` and rewrites mesh filenames. What yourdfpy dropped while
    parsing cannot be checked: ``<robot version>`` and URDF 1.1/1.2 features (``quat_xyzw``,
    ``<limit acceleration>``; a ``<capsule>`` yourdfpy refuses), unknown elements and attributes,
    a second ``<origin>``, ``<transmission>``, ``<gazebo>``, comments; and what it filled in: a
    missing ``<axis xyz>`` is 1 0 0, a missing ``<mass value>`` 0, a missing inertia entry 1
    (diagonal) or 0.

    Args:
        urdf: a ``yourdfpy.URDF`` (yourdfpy is imported only here, and only to check the type).
        strict: refuse the robot on any error, not only on a blocking one.
        kernel, threads: the robot's solver settings, as for :func:`load`.

    Returns:
        the :class:`Robot`.

    Raises:
        ArgumentError: ``urdf`` is not a ``yourdfpy.URDF`` (a ``ValueError`` subclass, as every
            kinfk argument error), one of its origins is not a rigid (4, 4) transform, or
            ``kernel`` or ``threads`` is not as :func:`load` describes.
        InvalidRobotError: as for :func:`load`: a blocking error leaves the poses undefined.
    """
    try:
        import yourdfpy  # optional: only a user who has a yourdfpy object calls this
    except ImportError:
        yourdfpy = None
    if yourdfpy is None or not isinstance(urdf, yourdfpy.URDF):
        kind = f"{type(urdf).__module__}.{type(urdf).__qualname__}"
        raise ArgumentError(f"from_yourdfpy expects a yourdfpy.URDF, got {kind}; for a file use kinfk.load(path)")
    from .urdf.from_yourdfpy import urdf_text
    from .urdf.reader import parse  # the parameter's name hides the module `urdf` here

    return Robot(parse(urdf_text(urdf), f"<yourdfpy {urdf.robot.name}>", strict), kernel=kernel, threads=threads)
