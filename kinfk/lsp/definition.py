"""Go to definition: ``<parent link>``, ``<child link>`` -> the ``<link>``; ``<mimic joint>`` -> the
``<joint>``; a ``<material name>`` reference -> the robot-level ``<material>``; a xacro macro
call ``<xacro:NAME>`` -> its ``<xacro:macro name="NAME">``, in the buffer or a file it includes
(a relative path, or ``$(find PKG)/...`` resolved as kinfk resolves packages); each looked for in
the buffer first, then in the files it includes.

Read from the text alone (nothing is expanded): a name built by xacro (``${prefix}base``) is found
only where the buffer spells it the same way. Included files are read only where a sandboxed
expansion may read them (:mod:`kinfk.urdf.xacro.files`): below the buffer's robot tree
(:func:`kinfk.urdf.packages.robot_tree`) and the package folders its ``$(find)`` names resolve to
(not the home folder, one above it or a top-level folder), never a hidden file or folder there.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from pathlib import Path

from ..urdf.meshes import Folders, open_regular
from ..urdf.packages import broad_folder, real_path, robot_tree
from ..urdf.read_options import ReadOptions
from ..urdf.safexml import MAX_FILE_BYTES
from .ranges import Span, Tag, Text

REFERENCES = {("parent", "link"): "link", ("child", "link"): "link", ("mimic", "joint"): "joint"}
FIND = re.compile(r"\$\(find\s+([^)\s]+)\)")
MAX_INCLUDES = 64  # files read while looking for a definition, includes of includes counted
MAX_INCLUDED_BYTES = MAX_FILE_BYTES  # all of them together, as one robot file may be


@dataclass(frozen=True)
class Target:
    """A definition: the file and the span of its start tag in that file's text."""

    path: str
    text: Text
    span: Span


def definition(text: Text, path: str, offset: int) -> Target | None:
    """Where the thing named by the start tag under ``offset`` is defined, if it is found."""
    tag = text.tag_at(offset)
    if tag is None:
        return None
    values = {a.name: a.value for a in text.attributes(tag)}
    for (name, attribute), kind in REFERENCES.items():
        if tag.name == name and attribute in values:
            return _search(text, path, kind, values[attribute])
    if tag.name == "material" and "name" in values:
        return _search(text, path, "material", values["name"])
    if tag.name.startswith("xacro:") and tag.name != "xacro:macro":
        return _search(text, path, "xacro:macro", tag.name.split(":", 1)[1])
    return None


def _defines(text: Text, tag: Tag, kind: str, name: str) -> bool:
    """Whether ``tag`` is the ``<kind name="name">`` that defines it; a ``<material>`` defines its
    name when it has a colour or texture inside (a reference is an empty ``<material name="x"/>``)."""
    if tag.name != kind or _value(text, tag, "name") != name:
        return False
    return kind != "material" or text.text[tag.span.end - 2] != "/"


def _value(text: Text, tag: Tag, attribute: str) -> str | None:
    for a in text.attributes(tag):
        if a.name == attribute:
            return a.value
    return None


def _search(text: Text, path: str, kind: str, name: str) -> Target | None:
    """The first start tag that defines ``name`` as a ``kind``: in this text, else in the files it includes, breadth first."""
    queue, seen = [(path, text)], {os.path.abspath(path)}
    left = MAX_INCLUDED_BYTES
    allowed = Folders((robot_tree(path),))  # widened by each package a $(find) resolves to
    while queue:
        here, body = queue.pop(0)
        for tag in body.tags:
            if _defines(body, tag, kind, name):
                return Target(here, body, tag.span)
        for tag in body.tags:
            if tag.name != "xacro:include" or len(seen) >= MAX_INCLUDES:
                continue
            resolved = _resolve(_value(body, tag, "filename") or "", here)
            if resolved is None:
                continue
            included, package = resolved
            allowed = allowed.adding(package)
            if os.path.abspath(included) in seen or not allowed.admits(Path(os.path.abspath(included))):
                continue  # read once; a file outside the robot's folders is not read at all
            seen.add(os.path.abspath(included))
            read = _read(included, left)
            if read is not None:
                left -= len(read)
                queue.append((included, Text(read, text.units)))
    return None


def _resolve(filename: str, here: str) -> tuple[str, Path | None] | None:
    """An include's file (relative to the including file, ``$(find PKG)`` by kinfk's package
    search) and the package folder it is in, when a ``$(find)`` named one that may be read from;
    None for anything else xacro would have to evaluate (``${...}``, ``$(arg ...)``)."""
    found = FIND.match(filename)
    package = None
    if found is not None:
        base = Path(here).resolve().parent
        roots = ReadOptions().search().roots(found.group(1), base)
        root = next(iter(roots), None)
        if root is None:
            return None
        real = real_path(root)
        package = None if real is None or broad_folder(real) else real
        filename = str(root) + filename[found.end() :]
    if "$" in filename:
        return None
    return os.path.join(os.path.dirname(here), filename), package


def _read(path: str, limit: int) -> str | None:
    """The text of the regular file at ``path`` if it has at most ``limit`` bytes."""
    try:
        with open_regular(Path(path)) as handle:  # a FIFO or a device is refused, not waited on
            data = handle.read(limit + 1)
    except (OSError, ValueError):
        return None
    return data.decode("utf-8", "replace") if len(data) <= limit else None
