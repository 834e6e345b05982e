"""A ``yourdfpy.URDF`` object -> URDF text that kinfk's reader reads like the file it came from.

yourdfpy's own writer (``URDF.write_xml_string``) is not that text: measured on example-robot-data
(yourdfpy 0.0.60), it drops every ``<mimic>`` (8 files then have other independent joints), writes
mesh filenames through its filename handler (absolute paths instead of the ``package://`` written)
and raises TypeError on 3 files (icub, icub_reduced, romeo_laas_small). So this module writes the
text itself from yourdfpy's dataclasses, every number at full precision (``repr``), and kinfk's
reader then runs every element, tree and mimic check, as for a file. yourdfpy holds an origin as a
(4, 4) matrix; it is written as ``xyz`` and ``rpy`` (:func:`kinfk.transforms.as_rpy`), which moved
C_i by at most 4e-16 on example-robot-data. yourdfpy is never imported here: the caller checks the
object's type.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from lxml import etree

from .. import transforms
from ..errors import ArgumentError

_RIGID_TOL = 1e-9  # an origin must be rebuilt from its xyz and rpy to this (any matrix entry)


def urdf_text(urdf: Any) -> bytes:
    """The URDF document (UTF-8, one element per line) of a ``yourdfpy.URDF``'s ``robot``.

    Raises:
        ArgumentError: a value kinfk cannot write: an origin that is not a rigid (4, 4) transform,
            or a number that is not one; the message names the element.
    """
    robot = urdf.robot
    root = etree.Element("robot", _attrs(name=robot.name))
    for link in robot.links:
        _link(root, link)
    for joint in robot.joints:
        _joint(root, joint)
    for material in robot.materials:
        _material(root, material, "robot-level <material>")
    return bytes(etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True))


def _attrs(**values: str | None) -> dict[str, str]:
    """The attributes that have a value (yourdfpy's None: the attribute was not written)."""
    return {key: value for key, value in values.items() if value is not None}


def _number(value: Any, what: str) -> str | None:
    """A number as text that reads back to the same float; None stays None. yourdfpy keeps
    ``<dynamics>`` values as the strings it read: those are written as they are."""
    if value is None or isinstance(value, str):
        return value
    try:
        return repr(float(value))
    except (TypeError, ValueError):
        raise ArgumentError(f"{what}: {value!r} is not a number") from None


def _numbers(values: Any, what: str) -> str:
    return " ".join(str(_number(v, what)) for v in np.asarray(values, dtype=object).reshape(-1))


def _origin(parent: etree._Element, matrix: Any, what: str) -> None:
    """``<origin xyz rpy>`` of a (4, 4) T_parent_frame; nothing for None (identity, as read)."""
    if matrix is None:
        return
    try:
        T = np.array(matrix, dtype=float)
    except (TypeError, ValueError):
        raise ArgumentError(f"{what}: origin {matrix!r} is not a (4, 4) transform") from None
    if T.shape != (4, 4):
        raise ArgumentError(f"{what}: origin has shape {T.shape}; expected a (4, 4) transform")
    xyz, rpy = T[:3, 3], transforms.as_rpy(T[:3, :3])
    error = float(np.abs(transforms.from_xyz_rpy(xyz.tolist(), rpy.tolist()) - T).max())
    if not error <= _RIGID_TOL:  # also NaN
        raise ArgumentError(
            f"{what}: origin is not a rigid transform (rotation, translation, last row 0 0 0 1): "
            f"xyz and rpy rebuild it only to {error:.3g}; expected a rotation block R with R^T R = I, det R = 1"
        )
    etree.SubElement(parent, "origin", xyz=_numbers(xyz, what), rpy=_numbers(rpy, what))


def _material(parent: etree._Element, material: Any, what: str) -> None:
    if material is None:
        return
    el = etree.SubElement(parent, "material", _attrs(name=material.name))
    if material.color is not None:
        etree.SubElement(el, "color", rgba=_numbers(material.color.rgba, what))
    if material.texture is not None:
        etree.SubElement(el, "texture", _attrs(filename=material.texture.filename))


def _geometry(parent: etree._Element, geometry: Any, what: str) -> None:
    """``<geometry>`` with the one shape yourdfpy holds (none or several: written as they are,
    for the reader to report)."""
    if geometry is None:
        return
    el = etree.SubElement(parent, "geometry")
    if geometry.box is not None:
        etree.SubElement(el, "box", size=_numbers(geometry.box.size, what))
    if geometry.cylinder is not None:
        cylinder = geometry.cylinder
        etree.SubElement(el, "cylinder", _attrs(radius=_number(cylinder.radius, what), length=_number(cylinder.length, what)))
    if geometry.sphere is not None:
        etree.SubElement(el, "sphere", _attrs(radius=_number(geometry.sphere.radius, what)))
    if geometry.mesh is not None:
        mesh = geometry.mesh
        mesh_el = etree.SubElement(el, "mesh", _attrs(filename=mesh.filename))  # as written, not resolved
        if mesh.scale is not None:  # yourdfpy reads scale="2" as 2.0 and "2 2 2" as an array: write what it read
            mesh_el.set("scale", _numbers(mesh.scale, what))


def _link(root: etree._Element, link: Any) -> None:
    what = f"link '{link.name}'"
    el = etree.SubElement(root, "link", _attrs(name=link.name))
    inertial = link.inertial
    if inertial is not None:
        inertial_el = etree.SubElement(el, "inertial")
        _origin(inertial_el, inertial.origin, f"{what} <inertial>")
        if inertial.mass is not None:
            etree.SubElement(inertial_el, "mass", value=str(_number(inertial.mass, what)))
        if inertial.inertia is not None:
            inertia = np.asarray(inertial.inertia, dtype=float)  # yourdfpy's (3, 3); the upper triangle is written
            names = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
            entries = [inertia[i, j] for i, j in ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))]
            etree.SubElement(inertial_el, "inertia", {n: str(_number(v, what)) for n, v in zip(names, entries, strict=True)})
    for tag, items in (("visual", link.visuals), ("collision", link.collisions)):
        for item in items:
            item_el = etree.SubElement(el, tag, _attrs(name=item.name))
            _origin(item_el, item.origin, f"{what} <{tag}>")
            _geometry(item_el, item.geometry, f"{what} <{tag}>")
            if tag == "visual":
                _material(item_el, item.material, f"{what} <visual>")


def _joint(root: etree._Element, joint: Any) -> None:
    what = f"joint '{joint.name}'"
    el = etree.SubElement(root, "joint", _attrs(name=joint.name, type=joint.type))
    for tag, link in (("parent", joint.parent), ("child", joint.child)):
        etree.SubElement(el, tag, _attrs(link=link))
    _origin(el, joint.origin, what)
    if joint.axis is not None:
        etree.SubElement(el, "axis", xyz=_numbers(joint.axis, what))
    parts = (
        ("limit", joint.limit, ("effort", "velocity", "lower", "upper")),
        ("dynamics", joint.dynamics, ("damping", "friction")),
        ("calibration", joint.calibration, ("rising", "falling")),
        ("safety_controller", joint.safety_controller, ("soft_lower_limit", "soft_upper_limit", "k_position", "k_velocity")),
        ("mimic", joint.mimic, ("multiplier", "offset")),
    )
    for tag, part, names in parts:
        if part is None:
            continue
        values = {name: _number(getattr(part, name), f"{what} <{tag}>") for name in names}
        if tag == "mimic":
            values = {"joint": part.joint, **values}
        etree.SubElement(el, tag, _attrs(**values))
