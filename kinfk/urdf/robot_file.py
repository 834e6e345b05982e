"""Which files are robots: the one rule ``kinfk check DIR`` (:mod:`kinfk.check.files`) and robot
names (:mod:`kinfk.urdf.names`, ``kinfk robots``) share.

A robot file is every ``*.urdf``, and every ``*.xacro`` (``*.urdf.xacro`` included) that
describes a robot: its root is ``<robot>`` and it has, at its top level (or inside ``xacro:if`` /
``xacro:unless`` there), a ``<link>``, a ``<joint>`` or a macro call, or it includes other files
and defines no macro. A file of macros, properties or materials only is what a robot includes, not
a robot (universal_robot's ``ur5.urdf.xacro`` holds the macro its ``ur5_robot.urdf.xacro`` calls;
example-robot-data's hector ``quadrotor_base.urdf.xacro`` holds the macro its
``quadrotor_base.xacro`` calls), and ``*.srdf.xacro`` is MoveIt's. A ``.xacro`` file that is not
well-formed XML counts, so that check reports why.
"""

from __future__ import annotations

import os
from collections.abc import Iterator

from lxml import etree

from .safexml import MAX_FILE_BYTES

SUFFIXES = (".urdf", ".xacro")
XACRO_NAMESPACES = ("http://www.ros.org/wiki/xacro", "http://ros.org/wiki/xacro")
# xacro elements that define rather than make robot parts; if/unless are looked into.
_DEFINITIONS = frozenset({"macro", "property", "arg", "include", "eval-comment"})
_SAFE = dict(resolve_entities=False, no_network=True, load_dtd=False, huge_tree=False)


def is_robot_file(path: str | os.PathLike[str]) -> bool:
    """Whether the file at ``path`` is a robot (the module's docstring): a ``.urdf``, or a
    ``.xacro`` that is not :func:`macro_file`. A missing ``.urdf`` counts (check says why)."""
    name = os.fspath(path)
    return name.endswith(".urdf") or (name.endswith(".xacro") and not macro_file(name))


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
