"""URDF text with its mesh and texture file names made absolute ``file://`` URIs, for tools that
resolve neither ``package://`` nor paths relative to the file (pinocchio, pybullet), the rest of the
text left byte for byte as it was (comments, formatting, line numbers).

Every ``<mesh filename>`` of a ``<geometry>`` and every ``<texture filename>`` of a ``<material>``
written as ``package://NAME/...`` or as a relative path is resolved as ``kinfk check`` and the
viewer resolve it (:func:`kinfk.urdf.meshes.resolve`: ``--package``, ``--package-dir``, the folder
above the file, ``ROS_PACKAGE_PATH``, ...) and held to the same folders (below the robot's own
tree, the package folder the name resolved to, a ``--package``, ``--package-dir`` or
``--mesh-dir`` folder; no hidden file or folder; refused before it is looked for), unless
``access`` trusts every path. Names already absolute (``file:///...`` or ``/...``) are left as
written; ``file://meshes/x.stl`` is a relative path written as a URI, and rewritten as one. A
name that cannot be resolved or is outside those folders is a :class:`MeshPathError`,
or with ``keep`` a warning, and left as written.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from pathlib import Path

from lxml import etree

from ..errors import KinfkError, Location
from .meshes import TRUST_HINT, MeshAccess, file_uri_host, resolve
from .packages import PackageSearch
from .safexml import read_xml

# why these two: the only file names kinfk's readers take (kinfk.urdf.link); a <mesh> inside a
# <gazebo> block is another format's and is left alone
_REWRITTEN = {"mesh": "geometry", "texture": "material"}  # element -> the parent it must have
# Markup in document order: comments, CDATA, processing instructions and declarations are skipped
# (a filename="..." in a comment is not an attribute); group 1 is a start tag's name, group 2 its
# attributes. Quoted values may hold '>' and '/', never their own quote.
_MARKUP = re.compile(
    rb"<!--.*?-->|<!\[CDATA\[.*?\]\]>|<\?.*?\?>|<![^>]*>"
    rb"|<([^\s/>!?]+)((?:\s+[^\s=/>]+\s*=\s*(?:\"[^\"]*\"|'[^']*'))*)\s*/?>",
    re.S,
)
_ATTRIBUTE = re.compile(rb"([^\s=/>]+)\s*=\s*(\"[^\"]*\"|'[^']*')")


class MeshPathError(KinfkError):
    """A mesh or texture file name that cannot be made absolute: its package or file is not found,
    or it resolves outside the folders a sandboxed file may name. ``location`` names the file (as
    kinfk reads it: ``FILE#expanded`` for xacro), line and element."""

    def __init__(self, location: Location, uri: str, reason: str, hint: str) -> None:
        self.location, self.uri, self.reason, self.hint = location, uri, reason, hint
        super().__init__(f"{location}: '{uri}': {reason}; {hint}")


@dataclass(frozen=True)
class Rewritten:
    """What :func:`absolute_mesh_paths` did: the new text, how many names it made absolute, and the
    problems left as written (with ``keep``), each a :class:`MeshPathError`."""

    text: bytes
    count: int
    kept: tuple[MeshPathError, ...]


def absolute_mesh_paths(
    data: bytes,
    urdf_file: str,
    label: str,
    where: PackageSearch | None = None,
    *,
    access: MeshAccess | None = None,
    keep: bool = False,
) -> Rewritten:
    """``data`` (URDF bytes) with every relative or ``package://`` mesh and texture name replaced
    by the absolute ``file://`` URI of the file it resolves to, relative names resolved from
    ``urdf_file``'s folder (packages looked for by the search ``where``; None: no ``--package``
    nor ``--package-dir``); ``label`` names the text in messages. ``access``: the folders allowed
    besides the robot's (:class:`~kinfk.urdf.meshes.MeshAccess`; None: the robot's only).

    Raises:
        URDFSyntaxError: ``data`` is not safe, well-formed XML.
        MeshPathError: a name cannot be resolved or is outside the allowed folders; with ``keep``
            it is returned in ``kept`` instead, its name left as written.
    """
    root, _ = read_xml(data, label)
    elements = list(root.iter(etree.Element))
    tags = [m for m in _MARKUP.finditer(data) if m.group(1) is not None]
    if [_local(m.group(1).decode("utf-8", "replace")) for m in tags] != [_local(str(e.tag)) for e in elements]:
        raise MeshPathError(
            Location(label, 0, ""), "", "its elements cannot be located in its text", "save it as UTF-8 and try again"
        )
    where = PackageSearch() if where is None else where
    edits: list[tuple[int, int, bytes]] = []
    kept: list[MeshPathError] = []
    for element, tag in zip(elements, tags, strict=True):
        parent = element.getparent()
        name = _local(str(element.tag))
        if name not in _REWRITTEN or parent is None or _local(str(parent.tag)) != _REWRITTEN[name]:
            continue
        uri = element.get("filename")
        span = _value_span(tag)
        if not uri or span is None or _absolute(uri):
            continue
        location = Location(label, element.sourceline or 0, _element(element))
        try:
            path = _resolved(uri, urdf_file, where, access, location)
        except MeshPathError as err:
            if not keep:
                raise
            kept.append(err)
            continue
        value = path.resolve().as_uri().replace("&", "&amp;").replace('"', "&quot;").replace("'", "&apos;")
        edits.append((*span, value.encode("ascii")))  # as_uri percent-encodes: ASCII in any encoding
    out = bytearray(data)
    for start, end, new in reversed(edits):
        out[start:end] = new
    return Rewritten(bytes(out), len(edits), tuple(kept))


def _resolved(uri: str, urdf_file: str, where: PackageSearch, access: MeshAccess | None, location: Location) -> Path:
    resolution = resolve(uri, urdf_file, where, access)
    if resolution.refused:  # said before anything is looked for: the same whether or not it exists
        reason = f"outside the folders kinfk reads meshes from ({resolution.folders}; no hidden file or folder)"
        return _raise(location, uri, reason, TRUST_HINT)
    if resolution.error:
        return _raise(location, uri, f"cannot be looked for: {resolution.error}", "check the path and its folders' permissions")
    if resolution.path is not None:
        return resolution.path
    if resolution.package is not None and not resolution.looked:
        reason = f"package '{resolution.package}' not found ({resolution.searched or 'the URI names no package'})"
        return _raise(location, uri, reason, "pass --package NAME=PATH or --package-dir FOLDER (a folder holding it)")
    return _raise(location, uri, "file not found", "looked at " + ", ".join(resolution.looked))


def _raise(location: Location, uri: str, reason: str, hint: str) -> Path:
    raise MeshPathError(location, uri, reason, hint)


def _absolute(uri: str) -> bool:
    """Whether ``uri`` already names its file wherever the text goes: a well-formed ``file://``
    URI or an absolute path (``file://meshes/x.stl`` is a relative path: :func:`file_uri_host`)."""
    if uri.startswith("file://"):
        return file_uri_host(uri) is None
    return not uri.startswith("package://") and os.path.isabs(uri)


def _value_span(tag: re.Match[bytes]) -> tuple[int, int] | None:
    """Where the value of the tag's ``filename`` attribute sits in the text (inside its quotes)."""
    for attribute in _ATTRIBUTE.finditer(tag.group(2)):
        if attribute.group(1) == b"filename":
            start = tag.start(2) + attribute.start(2) + 1
            return start, tag.start(2) + attribute.end(2) - 1
    return None


def _element(element: etree._Element) -> str:
    """``link 'arm': <visual> <mesh>`` or ``material 'blue': <texture>``: the element, by its owner."""
    owner = element.getparent()
    while owner is not None and _local(str(owner.tag)) not in ("link", "material"):
        owner = owner.getparent()
    what = f"<{_local(str(element.tag))}>"
    if owner is None:
        return what
    inside = next((a for a in element.iterancestors() if _local(str(a.tag)) in ("visual", "collision")), None)
    part = f" <{_local(str(inside.tag))}>" if inside is not None and _local(str(owner.tag)) == "link" else ""
    return f"{_local(str(owner.tag))} '{owner.get('name', '')}':{part} {what}"


def _local(tag: str) -> str:
    """An element's name without its namespace (lxml's ``{uri}name``) or prefix (``xacro:name``)."""
    return tag.rpartition("}")[2].rpartition(":")[2]
