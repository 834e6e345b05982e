"""URDF text -> robot model: the robot element, its joints, materials and links.

:func:`analyse` collects every finding (element-level here, in :mod:`kinfk.urdf.link` and :mod:`kinfk.urdf.joint`,
structural in :mod:`kinfk.urdf.tree`) and never raises for a bad file; :func:`parse` and :func:`load`
refuse a file with any error, with the same findings ``kinfk check`` reports.
"""

from __future__ import annotations

import dataclasses
import os
import re
import stat
from dataclasses import dataclass
from typing import TYPE_CHECKING

from lxml import etree

from ..catalogue import finding
from ..errors import Finding, InputFileError, InvalidRobotError, Location
from ..model import Link, Material, RobotModel
from .document import Reader, may_hold_xacro
from .joint import read_joint
from .link import read_link, read_material
from .meshes import file_uri_host, file_uri_path
from .packages import PackageSearch
from .read_options import ReadOptions
from .safexml import MAX_FILE_BYTES, read_xml
from .tree import build_model
from .vocabulary import check_vocabulary

if TYPE_CHECKING:
    from .xacro.located import SourceMap
from .robot_text import RobotText

_VERSION_PART = re.compile(r"[ \t\n\r\f\v]*\+?[0-9]+")  # what urdfdom's integer parse takes
_VERSIONS = ((1, 0), (1, 1), (1, 2))  # what urdfdom 6 accepts
_FEATURES = {  # feature -> (the version that brings it, what happens in an older file; measured with urdfdom 6)
    "quat_xyzw": ((1, 1), "it is ignored and the rotation not applied, as urdfdom reads it"),
    "<capsule>": ((1, 1), "urdfdom drops the shape and yourdfpy refuses the file; kinfk keeps it"),
    "<limit> acceleration, deceleration or jerk": ((1, 2), "they are ignored, as urdfdom reads them"),
}


def read_file(path: str | os.PathLike[str]) -> bytes:
    """The bytes of a robot file, or :class:`InputFileError` (missing, a directory, a FIFO or
    device, unreadable). Only regular files are read, and never more than the size limit: the file
    is opened without blocking (a FIFO would wait for a writer) and checked on the open descriptor."""
    name = os.fspath(path)
    try:
        fd = os.open(name, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except FileNotFoundError:
        raise InputFileError(name, "no such file") from None
    except IsADirectoryError:
        raise InputFileError(name, "is a directory, not a URDF file") from None
    except OSError as err:
        raise InputFileError(name, f"cannot be read: {err.strerror or err}") from None
    try:
        info = os.fstat(fd)
        if stat.S_ISDIR(info.st_mode):
            raise InputFileError(name, "is a directory, not a URDF file")
        if not stat.S_ISREG(info.st_mode):
            raise InputFileError(name, f"is not a regular file (a {_file_kind(info.st_mode)}); expected a URDF file")
        if info.st_size <= MAX_FILE_BYTES:
            with open(fd, "rb", closefd=False) as file:
                # The size first: read(MAX_FILE_BYTES + 1) alone allocates the whole limit each time.
                # Bounded even if the file grows meanwhile.
                data = file.read(info.st_size + 1)
                if len(data) > info.st_size:
                    data += file.read(MAX_FILE_BYTES + 1 - len(data))
    except InputFileError:
        raise
    except OSError as err:
        raise InputFileError(name, f"cannot be read: {err.strerror or err}") from None
    finally:
        os.close(fd)
    if info.st_size > MAX_FILE_BYTES or len(data) > MAX_FILE_BYTES:
        size = max(info.st_size, len(data) if info.st_size <= MAX_FILE_BYTES else 0)
        where = Location(name, 0, "")
        raise InvalidRobotError([finding("file-too-large", where, f"file is {size} bytes", f"expected at most {MAX_FILE_BYTES}")])
    return data


def _file_kind(mode: int) -> str:
    kinds = (
        (stat.S_ISFIFO, "FIFO"),
        (stat.S_ISCHR, "character device"),
        (stat.S_ISBLK, "block device"),
        (stat.S_ISSOCK, "socket"),
    )
    return next((kind for test, kind in kinds if test(mode)), "special file")


def load(path: str | os.PathLike[str], options: ReadOptions | None = None, strict: bool = False) -> RobotModel:
    """Read and validate the robot file at ``path``, read as ``options`` say (a ``.xacro`` file, or
    any with ``options.xacro``, is expanded first); see :func:`parse` for what is refused."""
    text = read_robot_file(path, options)
    return parse(text.data, text.label, strict, text.sources)


def read_robot_file(
    path: str | os.PathLike[str],
    options: ReadOptions | None = None,
    where: PackageSearch | None = None,
    *,
    data: bytes | None = None,
    deadline: float | None = None,
) -> RobotText:
    """The :class:`RobotText` of a robot file: its URDF bytes and the name messages use for them,
    the path itself, or for a file xacro expands (:meth:`ReadOptions.expands`) ``PATH#expanded``
    (line numbers then count in xacro's output) with the source map that moves its findings to the
    xacro source that wrote them (:func:`parse`'s and :func:`analyse`'s ``sources``). xacro runs sandboxed (see :mod:`kinfk.urdf.xacro.files`) unless
    ``options.trust_xacro``; ``where`` is the package search to use (None: a new one of
    ``options``; a caller that resolves meshes next hands its own, crawled once); ``data``: the
    file's content read elsewhere (stdin, ``path`` then its label: a xacro file's includes are
    relative to the working directory); ``deadline`` (absolute :func:`time.monotonic`) replaces
    the expansion's per-file time limit."""
    options = ReadOptions() if options is None else options
    name = os.fspath(path)
    if not options.expands(name):
        return RobotText(read_file(name) if data is None else data, name)
    from .xacro.files import expand_located  # the xacro machinery (and its sandbox) loads only for xacro files

    if data is None:
        read_file(name)  # the same one-line errors for a missing or unreadable file
    where = options.search() if where is None else where
    return expand_located(
        name, options.xacro_args, where, trust=options.trust_xacro, env=options.xacro_env, data=data, deadline=deadline
    )


def parse(data: bytes | str, file: str = "<string>", strict: bool = False, sources: SourceMap | None = None) -> RobotModel:
    """Parse URDF text (bytes or str); ``file`` names it in messages, ``sources`` (the text xacro
    made: :class:`RobotText`'s) puts each finding back at the xacro source that wrote it.

    Refuses (:class:`InvalidRobotError` with every error) a file whose kinematics is undefined,
    that is one with a blocking error; with ``strict``, a file with any error. Every other finding
    stays on the model (``model.findings``)."""
    raw = data.encode("utf-8") if isinstance(data, str) else data
    analysis = _analyse(raw, file, *read_xml(raw, file), sources)  # URDFSyntaxError when it is not XML to read
    errors = [f for f in analysis.findings if f.severity == "error"]
    if analysis.model is None or (strict and errors):
        raise InvalidRobotError(errors)
    return analysis.model


@dataclass(frozen=True)
class Analysis:
    """What reading a file found: the model (None when a blocking error leaves it undefined), every
    finding in file order, and the links that could be read (for checks that need them even in a
    broken file)."""

    model: RobotModel | None
    findings: tuple[Finding, ...]
    links: tuple[Link, ...] = ()


def analyse(data: bytes | str, file: str = "<string>", sources: SourceMap | None = None) -> Analysis:
    """Every finding for URDF text (at their xacro source with ``sources``, as for :func:`parse`);
    never raises for a bad file."""
    raw = data.encode("utf-8") if isinstance(data, str) else data
    try:
        root, xml_findings = read_xml(raw, file)
    except InvalidRobotError as err:
        return Analysis(None, tuple(sources.locate(err.findings)) if sources is not None else err.findings)
    return _analyse(raw, file, root, xml_findings, sources)


def _analyse(
    raw: bytes, file: str, root: etree._Element, xml_findings: list[Finding], sources: SourceMap | None = None
) -> Analysis:
    reader = _RobotReader(file, may_hold_xacro(raw, root))
    model = reader.robot(root)
    found = sorted(xml_findings + reader.merged_findings(), key=lambda f: f.location.line)
    findings = tuple(sources.locate(found) if sources is not None else found)
    if model is not None:
        model = dataclasses.replace(model, findings=findings)
    return Analysis(model, findings, tuple(reader.links))


class _RobotReader(Reader):
    def __init__(self, file: str, xacro: bool) -> None:
        super().__init__(file, xacro)
        self.links: list[Link] = []

    def robot(self, root: etree._Element) -> RobotModel | None:
        if root.tag != "robot":
            self.report("root-not-robot", root, f"<{root.tag}>", f"root element is <{root.tag}>", "expected <robot>")
            return None
        self.scan_xacro(root)
        check_vocabulary(self, root)
        name = root.get("name")
        if name is None:
            self.report("robot-name-missing", root, "<robot>", "robot has no name attribute", 'expected <robot name="...">')
        elif not name.strip():  # urdfdom 3 and 6 read it, with that name: not the refusal above
            said = " (white space only)" if name else ""
            hint = 'urdfdom reads it as it is; expected <robot name="..."> with a name tools can key on'
            self.report("robot-name-empty", root, "<robot>", f"robot name is empty{said}", hint)
        version = self.read_version(root)
        self.version = version or (1, 0)
        if version is None:  # refused (robot-version): what it declares is not a version
            self.declared = None
        elif root.get("version"):
            self.declared = f'declares version="{root.get("version")}"'
        parts: dict[object, list[etree._Element]] = {"material": [], "link": [], "joint": []}
        for el in root:  # one pass over the robot's children (a file's <gazebo> ones may outnumber its links)
            group = parts.get(el.tag)
            if group is not None:
                group.append(el)
        materials = self.materials(parts["material"])
        self.links = links = [read_link(self, el) for el in parts["link"]]
        joints = [read_joint(self, el) for el in parts["joint"]]
        if not links:
            self.report("no-links", root, f"robot '{name or ''}'", "robot has no <link> elements", "expected at least one")
        self.material_references(links, materials)
        self.file_uris(links)
        self.version_features(root, version)
        complete = [j for j in joints if j is not None]
        model, tree_findings = build_model(name or "", self.file, links, complete, structure=len(complete) == len(joints))
        self.findings.adopt(tree_findings)  # merged and limited by the tree's own collector
        if self.findings.blocking or model is None:
            return None
        return dataclasses.replace(model, materials=materials)

    def read_version(self, root: etree._Element) -> tuple[int, int] | None:
        """The ``<robot version>`` as (major, minor): absent is 1.0; None when urdfdom would refuse it.
        urdfdom reads "MAJOR.MINOR", each part an unsigned integer with optional leading space or
        '+' ("01.1" and " 1.01" are 1.1; "1", "1.0.0" and "1.1 " are refused), from 1.0 to 1.2."""
        text = root.get("version")
        if text is None:
            return (1, 0)
        parts = text.split(".")
        # int() of the significant digits, at most 20 (more is no version, and int() refuses past 4,300)
        parsed = (
            tuple(int(p.lstrip(" \t\n\r\f\v+0")[:20] or "0") for p in parts)
            if len(parts) == 2 and all(map(_VERSION_PART.fullmatch, parts))
            else None
        )
        if parsed not in _VERSIONS:
            self.report(
                "robot-version",
                root,
                "<robot>",
                f'<robot version="{text}"> is not a URDF version kinfk and urdfdom read',
                "expected 1.0, 1.1 or 1.2 (or no version attribute)",
            )
            return None
        return parsed

    def version_features(self, root: etree._Element, version: tuple[int, int] | None) -> None:
        """A URDF 1.1/1.2 feature in a file that declares an older version (or none)."""
        if version is None:
            return
        declared = self.declared or ""
        for feature, line in self.features.items():
            needed, effect = _FEATURES[feature]
            if version < needed:
                self.findings.add(
                    finding(
                        "urdf-version-feature",
                        Location(self.file, line, "<robot>"),
                        f"{feature} is URDF {needed[0]}.{needed[1]}, but the file {declared}: {effect}",
                        f'declare <robot version="{needed[0]}.{needed[1]}"> if that is what the file means',
                    )
                )

    def materials(self, elements: list[etree._Element]) -> dict[str, Material]:
        """The robot-level ``<material>`` definitions ``elements``, by name."""
        materials: dict[str, Material] = {}
        for el in elements:
            material = read_material(self, el, f"material '{el.get('name', '')}'")
            if not material.name:
                self.report(
                    "attribute-missing", el, "<material>", "material has no name attribute", 'expected <material name="...">'
                )
            elif material.name in materials:
                first = materials[material.name].line
                self.report(
                    "material-duplicate",
                    el,
                    f"material '{material.name}'",
                    f"material '{material.name}' is defined twice",
                    f"first at line {first}",
                )
            else:
                materials[material.name] = material
        return materials

    def file_uris(self, links: list[Link]) -> None:
        """A mesh named by a ``file://`` URI with a host (``file://meshes/link.stl``): read as the
        relative path it means (:func:`kinfk.urdf.meshes.file_uri_host`), and said, one finding
        per host."""
        for link in links:
            for geometry in [v.geometry for v in link.visuals] + [c.geometry for c in link.collisions]:
                uri = geometry.filename or ""
                host = file_uri_host(uri) if geometry.kind == "mesh" else None
                if host is None:
                    continue
                meant = file_uri_path(uri)
                beside = "" if os.path.isabs(meant) else " beside the URDF"
                self.report_line(
                    "mesh-uri-malformed",
                    geometry.line,
                    f"link '{link.name}'",
                    f"mesh '{uri}' is not a well-formed file URI: '{host}' is its host name, not a folder",
                    f'kinfk and yourdfpy read it as {meant}{beside}, pinocchio from the working directory; write filename="{meant}"',
                    cause=host,
                )

    def material_references(self, links: list[Link], materials: dict[str, Material]) -> None:
        """A visual's material without colour or texture must name a defined material."""
        defined = set(materials) | {
            v.material.name for link in links for v in link.visuals if v.material and (v.material.rgba or v.material.texture)
        }
        for link in links:
            for visual in link.visuals:
                material = visual.material
                if material is None or material.rgba or material.texture or material.name in defined:
                    continue
                self.report_line(
                    "material-undefined",
                    material.line,
                    f"link '{link.name}'",
                    f"material '{material.name}' is not defined",
                    "define it at robot level with <color rgba> or <texture>",
                    cause=material.name,
                )
