"""URDF's own words: the attributes and children each URDF element takes, and which count once.

urdfdom and yourdfpy ignore an attribute or element they do not know, and read only the first of
two ``<origin>`` elements, without a word: a misspelt ``rpY`` or a second origin silently changes
the pose the author meant. :func:`check_vocabulary` makes each of those a finding (with the close
match, for a misspelling): an error of its own rule (``joint-attribute-unknown``,
``joint-element-unknown``, ``joint-element-duplicate``) where it is in what the poses are made of
(a ``<joint>``'s children, its ``<origin>``, ``<axis>``, ``<parent>``, ``<child>`` and ``<mimic>``),
a warning elsewhere (a link's, a visual's, a limit's, and ``<joint>``'s own attributes: a misspelt
name or type is missing, an error already). Extensions stay quiet: anything namespaced
or prefixed (``<drake:joint>``, ``drake:acceleration=``) and the well-known extension elements below.
"""

from __future__ import annotations

from lxml import etree

from ..errors import CloseMatches
from .document import Reader

# element -> (its attributes, its child elements, the children it may have once)
_JOINT_PARTS = ("origin", "parent", "child", "axis", "calibration", "dynamics", "limit", "safety_controller", "mimic")
_SHAPES = ("box", "cylinder", "sphere", "capsule", "mesh")
_SPEC: dict[str, tuple[tuple[str, ...], tuple[str, ...], tuple[str, ...]]] = {
    "robot": (("name", "version"), ("link", "joint", "material"), ()),
    "link": (("name",), ("inertial", "visual", "collision"), ("inertial",)),
    "joint": (("name", "type"), _JOINT_PARTS, _JOINT_PARTS),
    "origin": (("xyz", "rpy", "quat_xyzw"), (), ()),
    "parent": (("link",), (), ()),
    "child": (("link",), (), ()),
    "axis": (("xyz",), (), ()),
    "calibration": (("rising", "falling", "reference_position"), (), ()),
    "dynamics": (("damping", "friction"), (), ()),
    "limit": (("lower", "upper", "effort", "velocity", "acceleration", "deceleration", "jerk"), (), ()),
    "safety_controller": (("soft_lower_limit", "soft_upper_limit", "k_position", "k_velocity"), (), ()),
    "mimic": (("joint", "multiplier", "offset"), (), ()),
    "inertial": ((), ("origin", "mass", "inertia"), ("origin", "mass", "inertia")),
    "mass": (("value",), (), ()),
    "inertia": (("ixx", "ixy", "ixz", "iyy", "iyz", "izz"), (), ()),
    "visual": (("name",), ("origin", "geometry", "material"), ("origin", "geometry", "material")),
    "collision": (("name",), ("origin", "geometry"), ("origin", "geometry")),
    "geometry": ((), _SHAPES, ()),  # one shape: an unknown one is geometry-unknown, a second one a duplicate
    "box": (("size",), (), ()),
    "cylinder": (("radius", "length"), (), ()),
    "sphere": (("radius",), (), ()),
    "capsule": (("radius", "length"), (), ()),
    "mesh": (("filename", "scale"), (), ()),
    "material": (("name",), ("color", "texture"), ("color", "texture")),
    "color": (("rgba",), (), ()),
    "texture": (("filename",), (), ()),
}
URDF = {tag: tuple(frozenset(names) for names in spec) for tag, spec in _SPEC.items()}
POSE_PARTS = frozenset(("origin", "axis", "parent", "child", "mimic"))  # a joint's children the poses depend on
# Extension elements that real descriptions carry and their own tools read (Gazebo, ROS control,
# sensors, MuJoCo's and Drake's URDF extensions, PyBullet's contact and deformable elements, old
# ROS self-collision tags); kinfk leaves them alone. Measured on 1,700 URDFs from PyPI packages.
EXTENSIONS: dict[str, tuple[str, ...]] = {
    "robot": ("gazebo", "transmission", "ros2_control", "sensor", "mujoco", "frame", "deformable", "properties"),
    "link": (
        "gazebo", "contact", "self_collision_checking", "collision_checking", "self_filter", "kinematic", "gravity",
        "surface", "inertial_sphere", "sensor",
    ),
    "joint": ("gazebo", "joint_properties", "actuator", "hardware_interface"),
    "collision": ("verbose", "contact_coefficients", "surface"),
}  # fmt: skip


def check_vocabulary(reader: Reader, root: etree._Element) -> None:
    """Warnings for every unknown attribute and child of URDF's elements under ``root`` (a
    ``<robot>``), and for every second occurrence of a child that counts once."""
    hints: dict[tuple[str, str], str] = {}  # (parent, name) -> its suggestion: files repeat a misspelling on every joint
    _check_attributes(reader, root, "<robot>", hints)
    stack: list[tuple[etree._Element, str, bool]] = [(root, "<robot>", False)]  # (element, owner, in a joint's pose part)
    while stack:
        el, owner, posed = stack.pop()
        parent = el.tag
        joint = parent == "joint"
        posed = posed or joint  # an element below a joint, or in one of its pose parts, changes the poses
        children = URDF[parent][1]
        table = _CHILDREN[parent]
        first: dict[str, etree._Element] = {}  # of the children that count once (and a geometry's shape)
        geometry = parent == "geometry"
        below: list[tuple[etree._Element, str, bool]] = []  # pushed in reverse: popped in document order
        for sub in el:
            tag = sub.tag
            known = table.get(tag)
            if known is None or geometry:
                if tag.__class__ is not str or tag[0] == "{":
                    continue  # comments are removed already; namespaced elements are extensions
                if geometry and first:
                    (shape,) = first.values()
                    reader.report(
                        "element-duplicate",
                        sub,
                        owner,
                        f"<geometry> has a second shape <{tag}>; the first, <{shape.tag}> (line {shape.sourceline}), is used",
                        "give one shape per <geometry>",
                    )
                    continue
                if known is None:
                    if not geometry and tag not in EXTENSIONS.get(parent, ()):  # an unknown shape is geometry-unknown
                        code = "joint-element-unknown" if posed else "element-unknown"
                        hint = hints.get((parent, f"<{tag}>"))  # a repeated element: its hint is known
                        if hint is None and reader.wants(code):  # else it is only counted
                            hint = hints[(parent, f"<{tag}>")] = _suggest(tag, children, "element")
                        reader.report(
                            code,
                            sub,
                            owner,
                            f"<{parent}> has a child <{tag}> that URDF does not define; it is ignored",
                            hint or "",
                            cause=(parent, tag),
                        )
                    continue
                first[tag] = sub
            elif known[1]:
                if tag in first:
                    reader.report(
                        "joint-element-duplicate" if joint and tag in POSE_PARTS else "element-duplicate",
                        sub,
                        owner,
                        f"<{parent}> has a second <{tag}>; the first (line {first[tag].sourceline}) is used, as urdfdom and yourdfpy read it",
                        f"remove one of the two <{tag}> elements",
                    )
                    continue
                first[tag] = sub
            inner = _owner(sub, owner) if known[2] else owner
            if not known[0].issuperset(sub.keys()):  # inline: this runs for every element
                # <joint>'s own attributes are name and type: a misspelt one is missing, an error already,
                # and another (Isaac Sim's dont_collapse) changes no pose, so it stays attribute-unknown
                _check_attributes(reader, sub, inner, hints, joint and tag in POSE_PARTS)
            if len(sub):  # leaves (origin, axis, ...) have nothing more to look at
                below.append((sub, inner, posed and (tag in POSE_PARTS)))
        stack.extend(reversed(below))  # so the first of repeated findings is the first in the file


_NAMED = frozenset(("link", "joint", "material"))
# parent -> {child URDF defines there: (the child's attributes, whether it counts once, whether it is named)}
_CHILDREN = {
    parent: {child: (URDF[child][0], child in once, child in _NAMED) for child in children}
    for parent, (_, children, once) in URDF.items()
}


def _check_attributes(
    reader: Reader, el: etree._Element, owner: str, hints: dict[tuple[str, str], str], pose_part: bool = False
) -> None:
    """One finding for the attributes of ``el`` URDF does not define (namespaced ones are extensions);
    elements with the same unknown attributes are merged into one. ``pose_part``: ``el`` is a
    ``<joint>`` or one of its :data:`POSE_PARTS` (the finding is ``joint-attribute-unknown``)."""
    tag = el.tag
    attributes = URDF[tag][0]
    unknown = [a for a in el.keys() if a not in attributes and a[0] != "{"]
    if unknown:
        names = ", ".join(f"'{a}'" for a in unknown)
        code = "joint-attribute-unknown" if pose_part else "attribute-unknown"
        hint = hints.get((tag, unknown[0]))
        if hint is None and reader.wants(code):  # else it is only counted
            hint = hints[(tag, unknown[0])] = _suggest(unknown[0], attributes, "attribute")
        reader.report(
            code,
            el,
            owner,
            f"<{tag}> has {'attributes' if len(unknown) > 1 else 'an attribute'} {names} that URDF does not define; ignored",
            hint or "",
            cause=(tag, tuple(unknown)),
        )


def _owner(el: etree._Element, outer: str) -> str:
    """How findings name the element: ``link 'base'``, ``joint 'elbow'``, ``material 'grey'``."""
    if el.tag in ("link", "joint") or (el.tag == "material" and outer == "<robot>"):
        name = el.get("name")
        return f"{el.tag} '{name}'" if name else f"<{el.tag}>"
    return outer


def _suggest(name: str, valid: frozenset[str], kind: str) -> str:
    close = CloseMatches()(name, sorted(valid), n=1, cutoff=0.6)
    if close:
        return f"did you mean '{close[0]}'?"
    if not valid:
        return f"this element takes no {kind}s"
    return f"expected one of {', '.join(sorted(valid))}, or a namespaced extension"
