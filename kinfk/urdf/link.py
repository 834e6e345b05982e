"""URDF ``<link>`` contents and ``<material>`` definitions -> model values, with findings.

Shapes are checked for what a consumer needs (a known kind, positive sizes, a mesh file name);
inertials for what physics needs (positive mass, a positive definite inertia whose principal
moments satisfy the triangle inequality). Mesh files themselves are checked by :mod:`kinfk.urdf.meshes`.
"""

from __future__ import annotations

import numpy as np
from lxml import etree

from ..model import GEOMETRY_KINDS, Collision, Geometry, GeometryKind, Inertial, Link, Material, Visual
from .document import Reader, children_by_tag, rounding

SHAPES: dict[GeometryKind, tuple[str, ...]] = {
    "box": ("size",),
    "cylinder": ("radius", "length"),
    "capsule": ("radius", "length"),
    "sphere": ("radius",),
    "mesh": (),
}
assert SHAPES.keys() == set(GEOMETRY_KINDS)
INERTIA_ATTRS = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
_TRIANGLE_TOL = 1e-9  # relative: exporters round principal moments of thin bodies
_NEGLIGIBLE_MOMENT = 1e-15  # kg m^2, below any real part's principal moment


def read_material(reader: Reader, el: etree._Element, what: str) -> Material:
    """A ``<material>`` (robot-level definition or inside a visual)."""
    parts = children_by_tag(el)
    rgba = None
    if "color" in parts:
        values = reader.floats(parts["color"], what, "rgba", 4, "")
        rgba = (values[0], values[1], values[2], values[3]) if values else None
    texture = parts["texture"].get("filename") if "texture" in parts else None
    return Material(el.get("name", ""), rgba, texture, el.sourceline or 0)


def read_link(reader: Reader, el: etree._Element) -> Link:
    """A ``<link>`` with its inertial, visuals and collisions."""
    name = el.get("name")
    what = f"link '{name}'" if name else "<link>"
    if not name:
        with reader.kinematics():  # joints cannot name it: the tree is undefined
            reader.report("attribute-missing", el, what, "link has no name attribute", 'expected <link name="...">')
    inertial_el = None
    visuals: list[Visual] = []
    collisions: list[Collision] = []
    frame = True  # no visual or collision: a massless frame link is an idiom
    for sub in el:
        tag = sub.tag
        if tag == "inertial" and inertial_el is None:
            inertial_el = sub
        elif tag == "visual" or tag == "collision":
            frame = False
            parts = children_by_tag(sub)
            origin = reader.origin(parts.get("origin"), what)
            geometry = _geometry(reader, sub, parts.get("geometry"), what)
            if origin is None or geometry is None:
                continue
            if tag == "visual":
                material_el = parts.get("material")
                material = read_material(reader, material_el, what) if material_el is not None else None
                visuals.append(Visual(origin, geometry, material, sub.get("name"), sub.sourceline or 0))
            else:
                collisions.append(Collision(origin, geometry, sub.get("name"), sub.sourceline or 0))
    inertial = _inertial(reader, inertial_el, what, frame) if inertial_el is not None else None
    return Link(name or "", el.sourceline or 0, inertial, tuple(visuals), tuple(collisions))


def _geometry(reader: Reader, el: etree._Element, geometry: etree._Element | None, what: str) -> Geometry | None:
    """The shape of ``el`` (a visual or collision) from its first ``<geometry>`` child, ``geometry``."""
    shapes = [s for s in geometry if isinstance(s.tag, str)] if geometry is not None else []
    if not shapes:
        reader.report(
            "geometry-missing",
            geometry if geometry is not None else el,
            what,
            f"<{el.tag}> has no geometry",
            "expected <geometry> with one of box, cylinder, sphere, capsule, mesh",
        )
        return None
    shape = shapes[0]
    kind: str = shape.tag  # a str: comments and processing instructions are left out above
    if kind not in SHAPES:  # narrows kind to a GeometryKind below
        reader.report(
            "geometry-unknown",
            shape,
            what,
            f"unknown geometry <{shape.tag}> in <{el.tag}>",
            "expected box, cylinder, sphere, capsule or mesh",
        )
        return None
    line = shape.sourceline or 0
    if kind == "capsule":
        reader.feature("<capsule>", shape)
    if kind == "mesh":
        filename = shape.get("filename")
        if not filename:
            reader.report("attribute-missing", shape, what, "<mesh> has no filename", 'expected <mesh filename="...">')
            return None
        scale = reader.floats(shape, what, "scale", 3, "1 1 1")
        if scale is None:
            return None
        if 0.0 in scale:  # a negative scale mirrors the mesh, which exporters use on purpose
            reader.report(
                "geometry-zero",
                shape,
                what,
                f'<mesh scale="{shape.get("scale")}"> has a zero factor; the mesh is flat',
                "expected non-zero scale factors",
            )
        return Geometry("mesh", (), filename, (scale[0], scale[1], scale[2]), line)
    size: list[float] = []
    for attr in SHAPES[kind]:
        if shape.get(attr) is None:
            reader.report(
                "attribute-missing", shape, what, f"<{shape.tag}> has no {attr}", f'expected <{shape.tag} {attr}="...">'
            )
            return None
        values = reader.floats(shape, what, attr, 3 if attr == "size" else 1, "")
        if values is None:
            return None
        size.extend(values)
    if any(v < 0.0 for v in size):
        reader.report("geometry-size", shape, what, f"<{shape.tag}> has a negative size: {_attrs(shape)}", "expected sizes > 0")
    elif 0.0 in size:
        reader.report(
            "geometry-zero",
            shape,
            what,
            f"<{shape.tag}> has a zero size: {_attrs(shape)}; it draws and collides with nothing",
            "remove the placeholder, or give it a size > 0",
        )
    return Geometry(kind, tuple(size), None, (1.0, 1.0, 1.0), line)


def _inertial(reader: Reader, el: etree._Element, what: str, frame: bool) -> Inertial | None:
    """An ``<inertial>``; ``frame`` says the link has no visual or collision, where a zero mass
    is the usual way to write a massless frame."""
    parts = children_by_tag(el)
    origin = reader.origin(parts.get("origin"), what)
    mass = None
    if "mass" not in parts:
        reader.report("mass-missing", el, what, "<inertial> has no <mass>", 'expected <mass value="..."/>')
    else:
        mass = reader.number(parts["mass"], what, "value", required=True)
        if mass is not None and mass < 0.0:
            reader.report("mass-negative", parts["mass"], what, f"mass {mass} is negative", "expected a mass >= 0 kg")
        elif mass == 0.0 and not frame:
            reader.report("mass-not-positive", parts["mass"], what, "mass 0 on a link with geometry", "expected a mass > 0 kg")
    if "inertia" not in parts:
        reader.report("inertia-missing", el, what, "<inertial> has no <inertia>", 'expected <inertia ixx="..." ixy="..." .../>')
        return None
    inertia_el = parts["inertia"]
    values = [reader.number(inertia_el, what, attr, required=True) for attr in INERTIA_ATTRS]
    read = [float(v) for v in values if v is not None]
    if origin is None or mass is None or len(read) < len(values):
        return None
    ixx, ixy, ixz, iyy, iyz, izz = read
    inertia = [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]
    if mass > 0.0 or any(read):  # a massless frame's all-zero inertia is moot
        _check_inertia(reader, inertia_el, what, inertia)
    return Inertial(mass, origin, np.array(inertia), el.sourceline or 0)


def _check_inertia(reader: Reader, el: etree._Element, what: str, inertia: list[list[float]]) -> None:
    """Positive definite (Sylvester: leading minors > 0), and principal moments I1 + I2 >= I3, which
    holds exactly when S = tr(I)/2 E - I, the body's second moment of mass, is positive semidefinite
    (all principal minors >= 0). Plain floats: eigenvalues are computed only to report a problem.
    A negative principal moment is impossible (an error); a zero one degenerate (a warning)."""
    (a, d, e), (_, b, f), (_, _, c) = inertia  # ixx ixy ixz / iyy iyz / izz
    det = a * (b * c - f * f) - d * (d * c - f * e) + e * (d * f - b * e)
    if not (a > 0.0 and a * b - d * d > 0.0 and det > 0.0):
        moments = np.linalg.eigvalsh(inertia)
        # Negative beyond what rounding the written entries explains (an eigenvalue moves by at most
        # the perturbation's norm, Weyl), beyond float noise, and beyond any real part's moment
        # (1e-15 kg m^2: a 1 mg speck of 1 mm): exporters write "-1.3e-20" for a zero.
        noise = 2.0 * rounding(el.get(attr, "") for attr in INERTIA_ATTRS) + _TRIANGLE_TOL * float(np.abs(moments).max())
        if moments.min() < -(noise + _NEGLIGIBLE_MOMENT):
            reader.report("inertia-negative", el, what, f"inertia has principal moments {_list(moments)}", "expected all > 0")
        else:
            reader.report(
                "inertia-not-positive-definite",
                el,
                what,
                f"inertia has principal moments {_list(moments)}, not all positive",
                "expected all > 0; a placeholder body needs a small positive inertia in physics engines",
            )
        return
    half = (a + b + c) / 2.0
    sa, sb, sc = half - a, half - b, half - c  # diagonal of S; off-diagonal entries are -d, -e, -f
    tol = _TRIANGLE_TOL * half
    minors = (sa, sb, sc, sa * sb - d * d, sa * sc - e * e, sb * sc - f * f)
    det_s = sa * sb * sc - sa * f * f - sb * e * e - sc * d * d - 2.0 * d * e * f  # det of S, off-diagonals -d, -e, -f
    if min(minors[:3]) < -tol or min(minors[3:]) < -tol * half or det_s < -tol * half * half:
        moments = np.linalg.eigvalsh(inertia)
        reader.report(
            "inertia-triangle",
            el,
            what,
            f"principal moments {_list(moments)} break I1 + I2 >= I3",
            "no rigid body has this inertia",
        )


def _list(values: np.ndarray) -> str:
    return "[" + " ".join(f"{v:.6g}" for v in values) + "]"


def _attrs(el: etree._Element) -> str:
    return " ".join(f'{k}="{v}"' for k, v in el.attrib.items())
