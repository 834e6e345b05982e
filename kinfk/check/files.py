"""The robot files of a folder, for ``kinfk check DIR``.

A folder is walked depth first in name order (so the list is the same on every machine), and
yields:

- every ``*.urdf``;
- every ``*.xacro`` (``*.urdf.xacro`` included) that describes a robot: its root is ``<robot>``
  and it has, at its top level (or inside ``xacro:if`` / ``xacro:unless`` there), a ``<link>``, a
  ``<joint>`` or a macro call, or it includes other files and defines no macro. A file of macros,
  properties or materials only is what a robot includes, not a robot (universal_robot's
  ``ur5.urdf.xacro`` holds the macro its ``ur5_robot.urdf.xacro`` calls), and ``*.srdf.xacro`` is
  MoveIt's. A ``.xacro`` file that is not well-formed XML counts, so that check reports why.

It skips hidden files and folders (``.git``, ``.venv``, an editor's ``.#robot.urdf``), virtual
environments (a folder holding ``pyvenv.cfg`` or ``conda-meta``), ``node_modules``,
``__pycache__``, folders marked ``COLCON_IGNORE``, ``CATKIN_IGNORE`` or ``AMENT_IGNORE`` (colcon's
``build/``, ``install/`` and ``log/`` are, so a workspace's copies of a robot are not checked
twice), and, inside a git work tree, what git ignores (``git ls-files --others --ignored
--exclude-standard``, once per repository met; skipped when git is missing). Symbolic links are
followed, each folder and file is visited once (a link loop ends there), and the walk is bounded:
:data:`MAX_DEPTH` folders down, :data:`MAX_ENTRIES` names read.
"""

from __future__ import annotations

import os
import stat
import subprocess
from collections.abc import Iterator
from dataclasses import dataclass

from lxml import etree

from ..errors import ArgumentError
from ..urdf.safexml import MAX_FILE_BYTES

MAX_DEPTH = 32
MAX_ENTRIES = 1_000_000
GIT_TIMEOUT_S = 30.0
SKIPPED_FOLDERS = frozenset({"node_modules", "__pycache__"})
FOLDER_MARKERS = ("pyvenv.cfg", "conda-meta", "COLCON_IGNORE", "CATKIN_IGNORE", "AMENT_IGNORE")
XACRO_NAMESPACES = ("http://www.ros.org/wiki/xacro", "http://ros.org/wiki/xacro")
# xacro elements that define rather than make robot parts; if/unless are looked into.
_DEFINITIONS = frozenset({"macro", "property", "arg", "include", "eval-comment"})
_SAFE = dict(resolve_entities=False, no_network=True, load_dtd=False, huge_tree=False)


@dataclass(frozen=True)
class Walk:
    """What a folder holds: the robot files (paths starting with the folder as given) and the
    ``.xacro`` files left out (:func:`macro_file`)."""

    files: tuple[str, ...]
    macro_files: tuple[str, ...]


def robot_files(folder: str) -> Walk:
    """The robot files below ``folder`` (see the module's docstring), sorted.

    Raises:
        ArgumentError: the folder holds more than :data:`MAX_ENTRIES` names or goes deeper than
            :data:`MAX_DEPTH` folders (name a smaller folder).
    """
    files: list[str] = []
    macros: list[str] = []
    seen: set[tuple[int, int]] = set()
    entries = 0

    def walk(path: str, depth: int, ignored: frozenset[str]) -> None:
        nonlocal entries
        if depth > MAX_DEPTH:
            raise ArgumentError(f"{folder}: more than {MAX_DEPTH} folders deep at {path}; name the folder that holds the robots")
        try:
            names = sorted(os.listdir(path))
        except OSError:
            return  # an unreadable folder holds nothing to check (a named FILE would say why)
        entries += len(names)
        if entries > MAX_ENTRIES:
            raise ArgumentError(f"{folder}: more than {MAX_ENTRIES} files and folders; name the folder that holds the robots")
        if depth == 0 or ".git" in names:  # the folder given, and each repository met
            ignored = ignored | git_ignored(path)
        for name in names:
            if name.startswith("."):
                continue
            child = os.path.join(path, name)
            if child in ignored:
                continue
            try:
                info = os.stat(child)
            except OSError:
                continue  # a dangling link
            if (info.st_dev, info.st_ino) in seen:
                continue
            seen.add((info.st_dev, info.st_ino))
            if stat.S_ISDIR(info.st_mode):
                if name not in SKIPPED_FOLDERS and not any(os.path.lexists(os.path.join(child, m)) for m in FOLDER_MARKERS):
                    walk(child, depth + 1, ignored)
            elif stat.S_ISREG(info.st_mode):
                if name.endswith(".urdf"):
                    files.append(child)
                elif name.endswith(".xacro"):
                    (macros if macro_file(child) else files).append(child)

    top = os.stat(folder)
    seen.add((top.st_dev, top.st_ino))
    walk(folder, 0, frozenset())
    shown = [_shown(folder, path) for path in files]
    return Walk(tuple(shown), tuple(_shown(folder, path) for path in macros))


def _shown(folder: str, path: str) -> str:
    """``path`` as a user would write it: ``./robots/a.urdf`` is ``robots/a.urdf``."""
    return path[2:] if folder in (".", "./") and path.startswith("./") else path


def git_ignored(folder: str) -> frozenset[str]:
    """The files and folders below ``folder`` that git ignores (paths joined to ``folder``; a
    folder ignored as a whole is listed alone), empty outside a work tree or without git."""
    try:
        result = subprocess.run(
            ["git", "ls-files", "--others", "--ignored", "--exclude-standard", "--directory", "-z"],
            cwd=folder,
            capture_output=True,
            timeout=GIT_TIMEOUT_S,
            check=False,
        )
    except (OSError, subprocess.SubprocessError):
        return frozenset()
    if result.returncode != 0:
        return frozenset()
    listed = (os.fsdecode(p).rstrip("/") for p in result.stdout.split(b"\0") if p)
    return frozenset(os.path.join(folder, *p.split("/")) for p in listed if p and not p.startswith("../"))


def macro_file(path: str) -> bool:
    """Whether ``path`` is a ``.xacro`` file that is not a robot: MoveIt's ``*.srdf.xacro``, or one
    of macros, properties or materials (:func:`describes_robot`)."""
    if not path.endswith(".xacro") or not os.path.isfile(path):
        return False
    return path.endswith(".srdf.xacro") or not describes_robot(path)


def describes_robot(path: str) -> bool:
    """Whether the ``.xacro`` file at ``path`` is a robot rather than what one includes (see the
    module's docstring); a file that cannot be read as XML counts as a robot."""
    try:
        if os.path.getsize(path) > MAX_FILE_BYTES:
            return True  # check says so
        parser = etree.XMLParser(remove_comments=True, remove_pis=True, **_SAFE)
        root = etree.parse(path, parser).getroot()
    except (etree.XMLSyntaxError, OSError, ValueError):
        return True
    if root.tag != "robot":
        return False
    includes = macros = False
    for el in _top_level(root):
        name, xacro = _name(el)
        if name in ("link", "joint") and not xacro:
            return True
        if xacro and name not in _DEFINITIONS:
            return True  # a macro call (or xacro:call, xacro:element)
        includes |= xacro and name == "include"
        macros |= xacro and name == "macro"
    return includes and not macros


def _top_level(parent: etree._Element) -> Iterator[etree._Element]:
    """The elements below ``parent``, looking into ``xacro:if`` and ``xacro:unless``."""
    for el in parent:
        if isinstance(el.tag, str):
            name, xacro = _name(el)
            if xacro and name in ("if", "unless"):
                yield from _top_level(el)
            else:
                yield el


def _name(el: etree._Element) -> tuple[str, bool]:
    """The local name of ``el`` and whether it is a xacro element."""
    tag = str(el.tag)
    if tag.startswith("{"):
        uri, _, local = tag[1:].partition("}")
        return local, uri in XACRO_NAMESPACES or el.prefix == "xacro"
    return tag, False
