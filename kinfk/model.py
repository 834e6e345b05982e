"""The robot model: frozen value types for links, joints and the tree they form.

A joint i is the lecture's parametrization ``T_parent_child = C_i @ M_i(phi_i)``: ``origin`` is the
constant offset C_i (4, 4), ``axis`` the unit axis in the child frame at phi = 0 (which equals the
parent frame rotated by C_i), and ``motion`` names M_i: ``R_x``, ``R_y``, ``R_z`` about a principal
axis, ``R_axis`` about any other unit axis, ``T_x``/``T_y``/``T_z``/``T_axis`` along it, or
``fixed``, ``planar`` (3 coordinates), ``floating`` (6).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import Field, dataclass, field, fields
from enum import Enum
from typing import TYPE_CHECKING, Any, ClassVar, Literal, get_args

import numpy as np

from .errors import Finding

if TYPE_CHECKING:
    from numpy.typing import ArrayLike, DTypeLike, NDArray


OneDofType = Literal["revolute", "continuous", "prismatic"]
JointType = Literal[OneDofType, "fixed", "floating", "planar"]  # URDF's six, in the order messages list them
GeometryKind = Literal["box", "cylinder", "sphere", "capsule", "mesh"]
PrincipalAxis = Literal["x", "y", "z"]
# The same values as tuples, for membership tests and messages: one source, the Literals above.
JOINT_TYPES: tuple[JointType, ...] = get_args(JointType)
ONE_DOF_TYPES: tuple[OneDofType, ...] = get_args(OneDofType)
GEOMETRY_KINDS: tuple[GeometryKind, ...] = get_args(GeometryKind)

_UNITS: tuple[tuple[tuple[float, float, float], PrincipalAxis], ...] = (
    ((1.0, 0.0, 0.0), "x"),
    ((0.0, 1.0, 0.0), "y"),
    ((0.0, 0.0, 1.0), "z"),
)
_PRINCIPAL: dict[tuple[float, ...], tuple[PrincipalAxis, float]] = {
    tuple(sign * v for v in unit): (letter, sign) for unit, letter in _UNITS for sign in (1.0, -1.0)
}


class Motion(str, Enum):
    """What M_i(phi) is for a joint (the lecture's R_x(phi), R_y(phi), R_z(phi) and relatives)."""

    FIXED = "fixed"
    R_X = "R_x"
    R_Y = "R_y"
    R_Z = "R_z"
    R_AXIS = "R_axis"
    T_X = "T_x"
    T_Y = "T_y"
    T_Z = "T_z"
    T_AXIS = "T_axis"
    PLANAR = "planar"
    FLOATING = "floating"

    def __str__(self) -> str:
        return self.value


# (joint type, principal axis letter or None) -> M_i: R_x, R_y, R_z about a principal axis, R_axis
# about any other, T_* for prismatic joints; fixed, planar and floating whatever their axis.
_MOTIONS: dict[tuple[str, str | None], Motion] = {
    (jtype, letter): Motion(jtype)
    if jtype in ("fixed", "planar", "floating")
    else Motion(f"{'T' if jtype == 'prismatic' else 'R'}_{letter or 'axis'}")
    for jtype in JOINT_TYPES
    for letter in ("x", "y", "z", None)
}


class _Rebuilt:
    """Pickles through ``__init__``, so ``__post_init__`` makes the arrays read-only again (the
    default pickling would restore them writeable)."""

    __dataclass_fields__: ClassVar[dict[str, Field[Any]]]  # each subclass is a dataclass

    def __reduce__(self) -> tuple[type, tuple[object, ...]]:
        return type(self), tuple(getattr(self, f.name) for f in fields(self))


def readonly(a: ArrayLike, dtype: DTypeLike = float) -> np.ndarray:
    """A read-only C-ordered copy of ``a`` as ``dtype``: the arrays of kinfk's values (a joint's
    origin, a compiled program, a drawn part) are shared by every robot, pose and scene using them."""
    # An origin or axis the reader made: a plain copy (np.array's argument handling costs more than the copy)
    out = a.copy() if type(a) is np.ndarray and dtype is float and a.dtype is _FLOAT64 else np.array(a, dtype=dtype, order="C")
    out.setflags(write=False)
    return out


_FLOAT64 = np.dtype(np.float64)  # a singleton: arrays of native float64 share it


@dataclass(frozen=True)
class Limit:
    """A joint's ``<limit>``: position bounds (None: unbounded, as for continuous joints), effort,
    velocity, and URDF 1.2's acceleration, deceleration and jerk (None when not given)."""

    lower: float | None
    upper: float | None
    effort: float
    velocity: float
    acceleration: float | None = None
    deceleration: float | None = None
    jerk: float | None = None


@dataclass(frozen=True)
class Mimic:
    """``<mimic>``: this joint's value is ``multiplier * value(joint) + offset``."""

    joint: str
    multiplier: float = 1.0
    offset: float = 0.0
    line: int = 0


@dataclass(frozen=True)
class Joint(_Rebuilt):
    """One URDF joint. ``origin`` is C_i = T_parent_jointframe (4, 4, read-only); ``axis`` is unit."""

    name: str
    type: JointType
    parent: str
    child: str
    origin: NDArray[np.float64]
    axis: NDArray[np.float64]
    limit: Limit | None = None
    mimic: Mimic | None = None
    line: int = 0

    def __post_init__(self) -> None:
        object.__setattr__(self, "origin", readonly(self.origin))
        object.__setattr__(self, "axis", readonly(self.axis))
        assert self.type in JOINT_TYPES, self.type
        assert self.origin.shape == (4, 4) and self.axis.shape == (3,)
        self._derive()

    @classmethod
    def read(
        cls, name: str, type: JointType, parent: str, child: str, origin: NDArray[np.float64], axis: NDArray[np.float64],
        limit: Limit | None, mimic: Mimic | None, line: int,
    ) -> Joint:  # fmt: skip
        """``Joint(...)`` for a reader that hands in a (4, 4) origin and a (3,) axis it checked itself
        (C-contiguous float64, ``type`` one of URDF's): the same joint, without the dataclass's
        per-field ``__init__``, run for every joint of every file loaded."""
        joint = object.__new__(cls)
        fields = {"name": name, "type": type, "parent": parent, "child": child, "origin": readonly(origin)}
        vars(joint).update(fields, axis=readonly(axis), limit=limit, mimic=mimic, line=line)
        joint._derive()
        return joint

    def _derive(self) -> None:
        # Derived once, as plain attributes (not fields: type and axis decide them), where a
        # functools.cached_property would take a lock on its first read (Python 3.11) for every
        # joint of every load.
        principal = _PRINCIPAL.get(tuple(self.axis.tolist()))
        vars(self).update(_principal_axis=principal, _motion=_MOTIONS[self.type, principal[0] if principal else None])

    @property
    def principal_axis(self) -> tuple[PrincipalAxis, float] | None:
        """``("x"|"y"|"z", +1.0|-1.0)`` when the axis is exactly a principal axis or its negative."""
        principal: tuple[PrincipalAxis, float] | None = vars(self)["_principal_axis"]
        return principal

    @property
    def motion(self) -> Motion:
        """Which M_i(phi) this joint applies after its constant offset C_i."""
        motion: Motion = vars(self)["_motion"]
        return motion

    @property
    def dof(self) -> int:
        """Coordinates the joint itself adds: 0 fixed, 1 revolute/continuous/prismatic, 3 planar, 6 floating."""
        return {"fixed": 0, "planar": 3, "floating": 6}.get(self.type, 1)


@dataclass(frozen=True)
class Material:
    """A ``<material>``: a colour (rgba, each 0..1) and/or a texture file name."""

    name: str
    rgba: tuple[float, float, float, float] | None = None
    texture: str | None = None
    line: int = 0


@dataclass(frozen=True)
class Geometry:
    """One shape: ``box`` (size x y z), ``cylinder`` / ``capsule`` (radius, length), ``sphere``
    (radius), or ``mesh`` (``filename`` as written in the URDF, ``scale`` x y z). Metres."""

    kind: GeometryKind
    size: tuple[float, ...] = ()
    filename: str | None = None
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)
    line: int = 0


@dataclass(frozen=True)
class Visual(_Rebuilt):
    """A ``<visual>``: geometry placed at ``origin`` (T_link_visual, (4, 4)) with a material."""

    origin: NDArray[np.float64]
    geometry: Geometry
    material: Material | None = None
    name: str | None = None
    line: int = 0

    def __post_init__(self) -> None:
        object.__setattr__(self, "origin", readonly(self.origin))


@dataclass(frozen=True)
class Collision(_Rebuilt):
    """A ``<collision>``: geometry placed at ``origin`` (T_link_collision, (4, 4))."""

    origin: NDArray[np.float64]
    geometry: Geometry
    name: str | None = None
    line: int = 0

    def __post_init__(self) -> None:
        object.__setattr__(self, "origin", readonly(self.origin))


@dataclass(frozen=True)
class Inertial(_Rebuilt):
    """An ``<inertial>``: mass (kg), centre-of-mass frame ``origin`` (4, 4), inertia (3, 3) kg m^2."""

    mass: float
    origin: NDArray[np.float64]
    inertia: NDArray[np.float64]
    line: int = 0

    def __post_init__(self) -> None:
        object.__setattr__(self, "origin", readonly(self.origin))
        object.__setattr__(self, "inertia", readonly(self.inertia))


@dataclass(frozen=True)
class Link:
    """One URDF link: its name, where it is defined, and what it carries."""

    name: str
    line: int = 0
    inertial: Inertial | None = None
    visuals: tuple[Visual, ...] = ()
    collisions: tuple[Collision, ...] = ()


@dataclass(frozen=True)
class RobotModel:
    """A validated kinematic tree.

    ``joints`` are in topological order (every joint after the joint of its parent link, depth
    first, siblings in file order); ``joint_names`` are the independent 1-DoF joints in file order;
    ``findings`` holds every finding of the file (none of them blocking: errors that leave the
    poses defined, warnings, infos), in file order; ``materials`` the robot-level
    ``<material>`` definitions. ``mimic_of`` maps each mimic follower to a :class:`Mimic` of its independent leader (the
    follower's value is ``multiplier * value(leader) + offset``), chains of mimics already folded together.
    """

    name: str
    file: str
    root: str
    links: tuple[Link, ...]
    joints: tuple[Joint, ...]
    joint_names: tuple[str, ...]
    mimic_of: Mapping[str, Mimic] = field(default_factory=dict)
    findings: tuple[Finding, ...] = ()
    materials: Mapping[str, Material] = field(default_factory=dict)
