"""URDF ``<link>`` contents and ``<material>`` definitions -> model values, with findings.

Shapes are checked for what a consumer needs (a known kind, positive sizes, a mesh file name);
inertials for what physics needs (positive mass, a positive definite inertia whose principal
moments satisfy the triangle inequality). Mesh files themselves are checked by :mod:`kinfk.urdf.meshes`.
"""

from __future__ import annotations

import numpy as np
from lxml import etree

from ..model import GEOMETRY_KINDS, Collision, Geometry, GeometryKind, Inertial, Link, Material, Visual
from ..numbers import written_range
from .document import Reader, children_by_tag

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
NEGLIGIBLE_MASS = 1e-6  # kg: a frame link's placeholder mass (1 mg), not a body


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
    shown = colliding = False  # whether it has a visual, a collision (neither: a frame link)
    for sub in el:
        tag = sub.tag
        if tag == "inertial" and inertial_el is None:
            inertial_el = sub
        elif tag == "visual" or tag == "collision":
            shown, colliding = shown or tag == "visual", colliding or tag == "collision"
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
    inertial = _inertial(reader, inertial_el, what, shown, colliding) if inertial_el is not None else None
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


def _inertial(reader: Reader, el: etree._Element, what: str, shown: bool, colliding: bool) -> Inertial | None:
    """An ``<inertial>`` of a link with a visual (``shown``) or a collision (``colliding``) or
    neither: a frame link, where a zero or negligible mass is the usual way to write a massless
    frame, and a link shown but never in contact (a sensor point, a skin), where a zero mass is
    an idiom too (``mass-zero-visual``, an info)."""
    parts = children_by_tag(el)
    origin = reader.origin(parts.get("origin"), what)
    mass = None
    if "mass" not in parts:
        reader.report("mass-missing", el, what, "<inertial> has no <mass>", 'expected <mass value="..."/>')
    else:
        mass = reader.number(parts["mass"], what, "value", required=True)
        if mass is not None and mass < 0.0:
            reader.report("mass-negative", parts["mass"], what, f"mass {mass} is negative", "expected a mass >= 0 kg")
        elif mass == 0.0 and colliding:
            reader.report("mass-not-positive", parts["mass"], what, "mass 0 on a link with a collision", "expected a mass > 0 kg")
        elif mass == 0.0 and shown:
            reader.report(
                "mass-zero-visual",
                parts["mass"],
                what,
                "mass 0 on a link with a visual and no collision",
                "fine for a marker or sensor point on a fixed joint; a moving body needs a mass > 0 kg in a simulator",
            )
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
    # A massless frame's all-zero inertia is moot, and so is a frame link's placeholder inertia
    # under a negligible mass (only a negative principal moment is still reported there).
    frame = not (shown or colliding) and mass <= NEGLIGIBLE_MASS
    if mass > 0.0 or any(read):
        _check_inertia(reader, inertia_el, what, inertia, frame)
    return Inertial(mass, origin, np.array(inertia), el.sourceline or 0)


def _check_inertia(reader: Reader, el: etree._Element, what: str, inertia: list[list[float]], frame: bool) -> None:
    """Positive definite (Sylvester: leading minors > 0), and principal moments I1 + I2 >= I3, which
    holds exactly when S = tr(I)/2 E - I, the body's second moment of mass, is positive semidefinite
    (all principal minors >= 0). Plain floats: eigenvalues are computed only to report a problem.
    A negative principal moment is impossible (an error, :func:`_surely_negative` says when the
    written digits prove one); a zero one degenerate (a warning, left out on a ``frame`` link:
    no geometry and a negligible mass, the massless-frame idiom)."""
    (a, d, e), (_, b, f), (_, _, c) = inertia  # ixx ixy ixz / iyy iyz / izz
    det = a * (b * c - f * f) - d * (d * c - f * e) + e * (d * f - b * e)
    if not (a > 0.0 and a * b - d * d > 0.0 and det > 0.0):
        moments, vectors = np.linalg.eigh(inertia)
        if _surely_negative(el, np.array(inertia), moments, vectors):
            reader.report("inertia-negative", el, what, f"inertia has principal moments {_list(moments)}", "expected all > 0")
        elif not frame:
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


def _surely_negative(el: etree._Element, inertia: np.ndarray, moments: np.ndarray, vectors: np.ndarray) -> bool:
    """Whether every inertia the written entries of ``el`` allow has a principal moment below
    -1e-15 kg m^2 (the floor that reads exporters' "-1.3e-20" as the zero it stands for).

    Each entry lies in its :func:`~kinfk.numbers.written_range` (rounded or truncated to the
    digits written; an integer is exact), so the inertia meant is W + D with W as written and
    each D_ij in [low_ij - W_ij, high_ij - W_ij]. For any unit vector x the smallest principal
    moment of W + D is at most x'(W + D)x (Rayleigh), whose largest value over the allowed D is
    x'Wx + sum_ij |x_i x_j| (up_ij where x_i x_j >= 0, down_ij elsewhere): each entry pushed to
    its end that raises it. When that is still below the floor for some x, no allowed inertia is
    positive semidefinite: the digits prove a negative moment. The x tried are the eigenvectors of
    W's negative moments and the three axes (a negative diagonal entry alone, ixx="-0.1", proves
    one: ixx = sum m (y^2 + z^2) >= 0). A relative 1e-9 of the largest moment covers the float
    error of the eigenvectors. The test is sufficient, not necessary: in doubt it says False, and
    the inertia is reported as not positive definite (a warning) instead.

    The allowance the rule had before, twice the root-sum-square of every entry's half unit
    (Weyl's bound), held "-0.1" with "1" and "1" to be rounding: it was as large as the entry.
    """
    if not (moments < 0.0).any():
        # W is positive semidefinite: each axis gives x'Wx = W_kk >= 0 and raises it to the top of
        # W_kk's range, never below the floor (the only x tried without a negative moment).
        return False
    ranges = [written_range(el.get(attr, "0").strip()) for attr in INERTIA_ATTRS]
    floor = _NEGLIGIBLE_MOMENT + _TRIANGLE_TOL * float(np.abs(moments).max())
    up, down = np.zeros((3, 3)), np.zeros((3, 3))
    for (low, high), (i, j) in zip(ranges, ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)), strict=True):
        up[i, j] = up[j, i] = high - inertia[i, j]
        down[i, j] = down[j, i] = inertia[i, j] - low
    directions = [vectors[:, k] for k in range(3) if moments[k] < 0.0] + list(np.eye(3))
    for x in directions:
        xx = np.outer(x, x)
        highest = float(x @ inertia @ x) + float(np.sum(np.where(xx >= 0.0, xx * up, -xx * down)))
        if highest < -floor:
            return True
    return False


def _list(values: np.ndarray) -> str:
    return "[" + " ".join(f"{v:.6g}" for v in values) + "]"


def _attrs(el: etree._Element) -> str:
    return " ".join(f'{k}="{v}"' for k, v in el.attrib.items())
