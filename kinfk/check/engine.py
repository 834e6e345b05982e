"""``kinfk check``'s engine: every finding for a robot file, including its mesh files.

The rules that need only the file run in :mod:`kinfk.urdf` (the same ones ``kinfk.load`` applies,
so load and check are one truth); this module adds what needs the file system around it: mesh
files resolved by :mod:`kinfk.urdf.meshes` must be in the robot's folders (``mesh-outside``, said
without looking whether the file exists), exist, be readable and be of a format trimesh loads.
Then the file's own ``kinfk: ignore`` comments (:mod:`.suppress`) silence what they name.
"""

from __future__ import annotations

import os
import time
from collections.abc import Collection, Iterable, Mapping
from pathlib import Path

from .. import urdf
from ..catalogue import finding
from ..errors import Finding, InputFileError, InvalidRobotError, Location
from ..model import Geometry, Link, RobotModel
from ..urdf import meshes
from ..urdf.findings import Findings
from ..urdf.packages import PackageSearch
from ..urdf.read_options import ReadOptions
from ..urdf.xacro.budget import DEADLINE_S
from ..urdf.xacro.located import SourceMap
from . import suppress

# A run's time budget (kinfk check DIR): a base and a rate for each byte of its robot files, so that
# N small xacro files that each run up to their expansion's time limit cannot take N times it.
BUDGET_BASE_S = 10.0
BUDGET_S_PER_MB = 100.0


def check_file(
    path: str | os.PathLike[str],
    packages: Mapping[str, str] | None = None,
    xacro_args: Mapping[str, str] | None = None,
    xacro: bool | None = None,
    *,
    trust_xacro: bool = False,
    xacro_env: Collection[str] = (),
    package_dirs: Iterable[str | os.PathLike[str]] = (),
    inline: bool = True,
    mesh_dirs: Iterable[str | os.PathLike[str]] = (),
    trust_meshes: bool = False,
    deadline: float | None = None,
) -> list[Finding]:
    """Every finding for the robot file at ``path`` (``.xacro``, or any file with ``xacro=True``,
    expanded first), in file order; never raises for a bad file.

    What ``kinfk check`` reports: the rules :func:`kinfk.load` applies (blocking or not) plus the
    mesh files, which must exist, be readable and be of a format trimesh loads.

    Args:
        path: the URDF or xacro file.
        packages: package name -> folder for ``package://`` meshes and ``$(find pkg)``, as for
            :func:`kinfk.load`.
        xacro_args: ``<xacro:arg>`` values, name -> value.
        xacro: True expands a file of any name, False reads even a ``.xacro`` file as URDF, None
            expands the files whose name ends in ``.xacro``.
        trust_xacro: xacro's full behaviour, for a file you trust (as for :func:`kinfk.load`).
        xacro_env: the environment variables a sandboxed file may read with ``$(env NAME)``.
        package_dirs: folders to crawl for packages, as for :func:`kinfk.load`.
        inline: False ignores the file's ``kinfk: ignore`` comments (``kinfk check --no-inline``).
        mesh_dirs: folders mesh files may also be read from (``--mesh-dir``): by default only
            the robot's own tree and its packages' folders are (:mod:`kinfk.urdf.meshes`).
        trust_meshes: read a mesh file wherever it is (``--trust-meshes``), for a file you trust.
        deadline: a whole run's :func:`time.monotonic` deadline (:func:`run_deadline`): past it the
            file is not checked, and a sandboxed xacro expansion stops at it if it comes before
            the expansion's own time limit. Either way the file is one ``check-budget`` finding.

    Returns:
        the :class:`~kinfk.Finding` values, sorted by line, without those the file's
        ``<!-- kinfk: ignore[CODE] -->`` comments silence (see :mod:`kinfk.check.suppress`); a file
        that cannot be read (or expanded, or was not for the run's budget) is one finding saying
        why (``file-unreadable``, ``xacro-error``, ``check-budget``, ...).

    Raises:
        ArgumentError: ``xacro_args`` names an argument the file does not declare (a mistake in
            the call, not in the file), or a ``package_dirs`` or ``mesh_dirs`` entry is not a folder.
    """
    options = ReadOptions.of(
        xacro_args=xacro_args, packages=packages, package_dirs=package_dirs, xacro=xacro,
        trust_xacro=trust_xacro, xacro_env=xacro_env, mesh_dirs=mesh_dirs, trust_meshes=trust_meshes,
    )  # fmt: skip
    return check_path(path, options, inline=inline, deadline=deadline)


def check_path(
    path: str | os.PathLike[str], options: ReadOptions, *, inline: bool = True, deadline: float | None = None
) -> list[Finding]:
    """:func:`check_file` of the file at ``path`` read as ``options`` say (the command line's
    :class:`~kinfk.urdf.read_options.ReadOptions`, made once for every file of a run)."""
    where = options.search()  # one crawl for the file's $(find)s and meshes
    name = os.fspath(path)
    if deadline is not None and time.monotonic() >= deadline:
        return [_over_budget(name, "the run's time budget ran out before it")]
    # The run's deadline stops an expansion only when it comes before the expansion's own limit.
    shared = deadline if deadline is not None and deadline < time.monotonic() + DEADLINE_S else None
    try:
        text = urdf.read_robot_file(name, options, where, deadline=shared)
    except InputFileError as err:
        return [finding("file-unreadable", Location(name, 0, ""), err.reason)]
    except InvalidRobotError as err:
        if shared is not None and time.monotonic() >= shared and [f.code for f in err.findings] == ["xacro-error"]:
            return [_over_budget(name, "the run's time budget ran out while xacro expanded it")]
        return list(err.findings)
    return _check_data(text.data, text.label, name, where, inline, options.mesh_access, text.sources)


def run_deadline(total_bytes: int, seconds: float | None = None) -> float:
    """The :func:`time.monotonic` time a run that checks ``total_bytes`` of robot files (those
    named, those below the folders named, macro files included) must end by: from now,
    :data:`BUDGET_BASE_S` plus :data:`BUDGET_S_PER_MB` for each 10^6 bytes, or ``seconds``
    when given (``kinfk check --time-budget``)."""
    budget = BUDGET_BASE_S + BUDGET_S_PER_MB * total_bytes / 1e6 if seconds is None else seconds
    return time.monotonic() + budget


def _over_budget(name: str, why: str) -> Finding:
    return finding(
        "check-budget",
        Location(name, 0, ""),
        f"not checked: {why}",
        f"a run has {BUDGET_BASE_S:g} s plus {BUDGET_S_PER_MB:g} s per MB of its robot files unless --time-budget"
        " SECONDS says otherwise; check fewer files at a time, or give the run more time",
    )


def load_and_check(path: str | os.PathLike[str], options: ReadOptions) -> tuple[RobotModel, list[Finding]]:
    """The robot file's model as :func:`kinfk.load` reads it and its findings as :func:`check_file`
    gives them, both read as ``options`` say, from one read (and one xacro expansion) of the file:
    what ``kinfk view --watch`` needs after every save.

    Returns:
        ``(model, findings)``: the model (``kinfk.Robot(model)`` is the robot ``kinfk.load`` gives)
        and the findings, sorted by line, after the file's suppression comments.

    Raises:
        InputFileError, InvalidRobotError, ArgumentError: as :func:`kinfk.load`.
    """
    where = options.search()
    name = os.fspath(path)
    text = urdf.read_robot_file(name, options, where)
    model = urdf.parse(text.data, text.label, sources=text.sources)
    return model, _check_data(text.data, text.label, name, where, access=options.mesh_access, sources=text.sources)


def check_text(
    data: bytes | str,
    label: str = "<stdin>",
    options: ReadOptions | None = None,
    *,
    inline: bool = True,
    deadline: float | None = None,
) -> list[Finding]:
    """Every finding for URDF text (say, read from stdin), as :func:`check_file` gives them for a
    file named ``label``: findings name it, and relative mesh paths (and packages "above the
    URDF") are resolved from its folder, for ``<stdin>`` the working directory. xacro is not
    expanded: run xacro first (``xacro robot.xacro | kinfk check -``). ``options``: where
    packages and meshes are looked for (:class:`~kinfk.urdf.read_options.ReadOptions`, its xacro
    fields unused; None: the defaults); ``inline`` and ``deadline`` as for :func:`check_file`."""
    if deadline is not None and time.monotonic() >= deadline:
        return [_over_budget(label, "the run's time budget ran out before it")]
    options = ReadOptions() if options is None else options
    raw = data.encode("utf-8") if isinstance(data, str) else data
    return _check_data(raw, label, label, options.search(), inline, options.mesh_access)


def _check_data(
    data: bytes,
    label: str,
    path: str,
    where: PackageSearch,
    inline: bool = True,
    access: meshes.MeshAccess | None = None,
    sources: SourceMap | None = None,
) -> list[Finding]:
    """The findings of URDF ``data`` named ``label`` (meshes resolved from ``path``, packages by
    the search ``where``, and named by it), after the file's own suppression comments (none read
    when not ``inline``). With ``sources`` (the text xacro made: its :class:`~kinfk.urdf.robot_text.RobotText`'s),
    they are at the xacro source that wrote them, and the comments of those source files apply."""
    analysis = urdf.analyse(data, label, sources)
    meshes_found = mesh_findings(path, analysis.links, where, access)
    if sources is not None:
        found = sorted([*analysis.findings, *sources.locate(meshes_found)], key=sources.order)
        kept = suppress.apply_sources(found, sources.texts, inline=inline, made=sources.made() if sources.texts else None)
        return sorted(kept, key=sources.order)
    found = list(analysis.findings) + meshes_found
    return suppress.apply(sorted(found, key=lambda f: f.location.line), data, label, inline=inline)


def mesh_findings(
    urdf_file: str, links: tuple[Link, ...], search: PackageSearch, access: meshes.MeshAccess | None = None
) -> list[Finding]:
    """Findings for every mesh a link's visuals or collisions name (each file checked once), read
    only in the folders ``access`` allows (:func:`kinfk.urdf.meshes.folders`). The meshes of one
    package that cannot be found, or of one folder that does not exist, are one finding with a
    count: they have one cause (and, as every finding of a file, at most MAX_PER_RULE of a rule are
    reported one by one: :class:`kinfk.urdf.findings.Findings`)."""
    found = Findings()
    verdicts: dict[str, tuple[str, str, str, object] | None] = {}
    for link in links:
        for geometry in [v.geometry for v in link.visuals] + [c.geometry for c in link.collisions]:
            if geometry.kind != "mesh" or geometry.filename is None:
                continue
            if geometry.filename not in verdicts:
                verdicts[geometry.filename] = _verdict(geometry, urdf_file, search, access)
            verdict = verdicts[geometry.filename]
            if verdict is not None:
                code, message, hint, cause = verdict
                found.add(finding(code, Location(urdf_file, geometry.line, f"link '{link.name}'"), message, hint), cause)
    return found.merged()


def _verdict(
    geometry: Geometry, urdf_file: str, search: PackageSearch, access: meshes.MeshAccess | None
) -> tuple[str, str, str, object] | None:
    """``(code, message, hint, cause)`` for a mesh that is not fine; ``cause`` is shared by the
    meshes that fail for one reason (None: a reason of its own)."""
    uri = geometry.filename or ""
    resolution = meshes.resolve(uri, urdf_file, search, access)
    if resolution.refused:  # the same words whether or not the file exists: nothing looked
        where = f"they are read below {resolution.folders} and the package folders package:// names resolve to"
        return (
            "mesh-outside",
            f"mesh '{uri}' is outside the folders kinfk reads meshes from",
            f"{where}; {meshes.TRUST_HINT}",
            ("outside", os.path.dirname(uri)),  # the meshes of one folder are one finding, as missing ones are
        )
    if resolution.error:
        return (
            "mesh-unreadable",
            f"mesh '{uri}' cannot be looked for: {resolution.error}",
            "check the path and its folders' permissions",
            None,
        )
    if resolution.path is None:
        if resolution.package is not None and not resolution.looked:
            hint = (
                f"pass --package {resolution.package}=PATH or --package-dir FOLDER (a folder holding it), or set ROS_PACKAGE_PATH"
            )
            return (
                "package-unresolved",
                f"mesh '{uri}': package '{resolution.package}' not found ({resolution.searched or 'the URI names no package'})",
                hint,
                ("package", resolution.package),
            )
        folders = {str(Path(p).parent) for p in resolution.looked}
        missing = sorted(f for f in folders if not os.path.isdir(f))
        cause = ("folder", tuple(missing)) if missing and len(missing) == len(folders) else None
        where = f" (no folder {', '.join(missing)})" if cause else ""
        return "mesh-missing", f"mesh '{uri}' not found{where}", "looked at " + ", ".join(resolution.looked), cause
    path = resolution.path
    try:
        with meshes.open_regular(path) as handle:  # a FIFO or a device is refused, not waited on
            size = os.fstat(handle.fileno()).st_size
    except (OSError, ValueError) as err:
        why = getattr(err, "strerror", None) or str(err)
        return (
            "mesh-unreadable",
            f"mesh '{uri}' at {path} is not a readable file ({why})",
            "check the path and its permissions",
            None,
        )
    if size == 0:
        return "mesh-unreadable", f"mesh '{uri}' at {path} is empty", "export the mesh again", None
    reason = meshes.sniff(path)
    if reason is not None:
        lfs = reason == meshes.LFS_REASON
        hint = "git lfs pull fetches the files LFS tracks (git lfs install first)" if lfs else "convert it to STL, DAE or OBJ"
        return "mesh-format", f"mesh '{uri}' at {path}: {reason}", hint, ("format", reason)  # one reason, one finding
    return None
