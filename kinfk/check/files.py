"""The robot files of a folder, for ``kinfk check DIR``.

A folder is walked depth first in name order (so the list is the same on every machine), and
yields:

- every ``*.urdf``;
- every ``*.xacro`` (``*.urdf.xacro`` included) that describes a robot, by the rule robot names
  (``kinfk robots``) use too, :mod:`kinfk.urdf.robot_file`: not a file of macros, properties or
  materials only (what a robot includes), nor MoveIt's ``*.srdf.xacro``. A ``.xacro`` file that
  is not well-formed XML counts, so that check reports why.

It skips hidden files and folders (``.git``, ``.venv``, an editor's ``.#robot.urdf``), virtual
environments (a folder holding ``pyvenv.cfg`` or ``conda-meta``), ``node_modules``,
``__pycache__``, folders marked ``COLCON_IGNORE``, ``CATKIN_IGNORE`` or ``AMENT_IGNORE`` (colcon's
``build/``, ``install/`` and ``log/`` are, so a workspace's copies of a robot are not checked
twice), and, inside a git work tree, what its ``.gitignore`` files and ``.git/info/exclude`` ignore
(read by :mod:`kinfk.check.gitignore`, which runs no git: a checked folder could configure git to
run a command). Symbolic links are followed within the folder's tree (the checkout holding it, as
:func:`kinfk.urdf.packages.robot_tree` says); a link out of it is not followed, nor is its target
looked at (a pull request's ``urdf/x.urdf -> ~/.ssh/id_rsa`` reads nothing), and is listed in
:attr:`Walk.outside`. Each folder and file is visited once (a link loop ends
there), and the walk is bounded: :data:`MAX_DEPTH` folders down, :data:`MAX_ENTRIES` names and
ignore patterns read, :data:`MAX_RULE_WORK` spent on ignore patterns (a hostile ``.gitignore``
holds many costly patterns).
"""

from __future__ import annotations

import os
import stat
from dataclasses import dataclass
from pathlib import Path

from ..errors import ArgumentError
from ..urdf.packages import tree_of
from ..urdf.robot_file import SUFFIXES
from ..urdf.robot_file import macro_file as macro_file
from .gitignore import Rules, folder_rules, start_rules

MAX_DEPTH = 32
MAX_ENTRIES = 1_000_000
MAX_RULE_WORK = 100_000_000  # steps reading and matching ignore patterns (a step: ~a microsecond)
SKIPPED_FOLDERS = frozenset({"node_modules", "__pycache__"})
FOLDER_MARKERS = ("pyvenv.cfg", "conda-meta", "COLCON_IGNORE", "CATKIN_IGNORE", "AMENT_IGNORE")


@dataclass(frozen=True)
class Walk:
    """What a folder holds: the robot files (paths starting with the folder as given), the
    ``.xacro`` files left out (:func:`macro_file`) and the symbolic links out of the folder's tree,
    not followed."""

    files: tuple[str, ...]
    macro_files: tuple[str, ...]
    outside: tuple[str, ...] = ()


def robot_files(folder: str) -> Walk:
    """The robot files below ``folder`` (see the module's docstring), sorted.

    Raises:
        ArgumentError: the folder holds more than :data:`MAX_ENTRIES` names and ignore patterns,
            goes deeper than :data:`MAX_DEPTH` folders, or its ignore rules cost more than
            :data:`MAX_RULE_WORK` (name a smaller folder).
    """
    files: list[str] = []
    macros: list[str] = []
    outside: list[str] = []
    tree = tree_of(Path(os.path.realpath(folder)))
    seen: set[tuple[int, int]] = set()
    entries = work = 0

    def spend(units: int) -> None:
        nonlocal work
        work += units
        if work > MAX_RULE_WORK:
            raise ArgumentError(
                f"{folder}: its ignore patterns take more than {MAX_RULE_WORK} steps to read and match; name the folder that holds the robots"
            )

    def ignored(rules: Rules | None, name: str, is_dir: bool) -> bool:
        if rules is None:
            return False
        spend(rules.match_work)
        return rules.ignored(name, is_dir)

    def walk(path: str, depth: int, parent: Rules | None) -> None:
        nonlocal entries
        if depth > MAX_DEPTH:
            raise ArgumentError(f"{folder}: more than {MAX_DEPTH} folders deep at {path}; name the folder that holds the robots")
        try:
            names = sorted(os.listdir(path))
        except OSError:
            return  # an unreadable folder holds nothing to check (a named FILE would say why)
        # the folder given, and each repository met, start their rules; others add to them
        rules = start_rules(path) if depth == 0 else folder_rules(parent, path, names)
        level = rules
        while level is not None:  # what was read: here, or at the top the chain above too
            entries += len(level.patterns)
            spend(level.read_work)
            level = level.parent if depth == 0 else None
        entries += len(names)
        if entries > MAX_ENTRIES:
            raise ArgumentError(
                f"{folder}: more than {MAX_ENTRIES} files, folders and ignore patterns; name the folder that holds the robots"
            )
        for name in names:
            if name.startswith("."):
                continue
            child = os.path.join(path, name)
            link = os.path.islink(child)
            if link and not Path(os.path.realpath(child)).is_relative_to(tree):
                outside.append(child)  # not stat'ed: whether its target exists is not the file's to learn
                continue
            try:
                info = os.stat(child)
            except OSError:
                continue  # a dangling link
            if (info.st_dev, info.st_ino) in seen:
                continue
            is_dir = stat.S_ISDIR(info.st_mode)
            robot = stat.S_ISREG(info.st_mode) and name.endswith(SUFFIXES)
            # git takes a link for a file, even one to a folder
            if (is_dir or robot) and ignored(rules, name, is_dir and not link):
                continue
            seen.add((info.st_dev, info.st_ino))
            if is_dir:
                if name not in SKIPPED_FOLDERS and not any(os.path.lexists(os.path.join(child, m)) for m in FOLDER_MARKERS):
                    walk(child, depth + 1, rules)
            elif robot:
                if name.endswith(".urdf"):
                    files.append(child)
                else:
                    (macros if macro_file(child) else files).append(child)

    top = os.stat(folder)
    seen.add((top.st_dev, top.st_ino))
    walk(folder, 0, None)
    shown = [_shown(folder, path) for path in files]
    return Walk(tuple(shown), tuple(_shown(folder, path) for path in macros), tuple(_shown(folder, path) for path in outside))


def _shown(folder: str, path: str) -> str:
    """``path`` as a user would write it: ``./robots/a.urdf`` is ``robots/a.urdf``."""
    return path[2:] if folder in (".", "./") and path.startswith("./") else path
