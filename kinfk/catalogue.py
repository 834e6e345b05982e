"""The rule catalogue: every finding kinfk can report, with a stable code, a severity and why.

``error`` means the file breaks URDF (``kinfk check`` exits 1); ``warning`` means something is
probably wrong or means something else to other tools (``--strict`` fails on it); ``info`` is worth
knowing (for example, many consumers drop floating joints).

Whether an error stops ``kinfk.load`` is the rule's ``blocks``: ``"yes"`` when it leaves the
kinematics undefined (unreadable XML, no tree, a joint that cannot be read), ``"no"`` when the
poses do not depend on it (inertials, geometry, limits, materials), and ``"kinematic"`` for rules
about attributes and numbers, which block only where they are part of the kinematics: a joint's
type, parent, child, origin, axis or mimic, and a link's name. Non-blocking findings stay on the
loaded robot (``robot.findings``).

What a run may leave out is the rule's too, so that a pull request's own ``kinfk.toml`` or comment
cannot pass a file ``kinfk.load`` refuses: a rule with an ``unchecked`` reason (its finding means
the file was not read, parsed or expanded) and every finding that blocks loading are reported
whatever ``select``, ``ignore``, ``per-file-ignores`` and ``kinfk: ignore`` comments say
(:func:`silenceable`); ``inline`` says why a comment cannot silence a rule ``--ignore`` can.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, get_args

from .errors import Finding, Location, Severity

Blocks = Literal["yes", "no", "kinematic"]  # whether a rule's finding stops loading (see above)
SEVERITIES: tuple[Severity, ...] = get_args(Severity)
BLOCKS: tuple[Blocks, ...] = get_args(Blocks)


BLOCKS_LOADING = "it blocks loading (kinfk.load refuses the file)"  # why a blocking finding cannot be left out


@dataclass(frozen=True)
class Rule:
    """One entry of the catalogue; ``blocks`` says whether its finding stops loading (see above)."""

    code: str
    severity: Severity
    title: str
    rationale: str
    blocks: Blocks = "no"
    unchecked: str = ""  # why its finding means the file was not checked ("": it does not)
    inline: str = ""  # why no kinfk: ignore comment can silence it, though --ignore can ("": one can)

    def __post_init__(self) -> None:
        assert self.severity in SEVERITIES and self.blocks in BLOCKS, self
        assert self.blocks == "no" or self.severity == "error", self  # only errors can stop loading
        assert not (self.unchecked and self.inline), self  # an unchecked file's rule is never silenced at all

    @property
    def always(self) -> str:
        """Why nothing can leave this rule out (selection, ignores, comments), "" when they can:
        its finding means the file was not checked, or every finding of it blocks loading. (A
        ``"kinematic"`` rule can be left out where its finding does not block, see :func:`silenceable`.)"""
        return self.unchecked or (BLOCKS_LOADING if self.blocks == "yes" else "")


# fmt: off
_RULES = [
    # --- the document ------------------------------------------------------------------------------
    Rule("file-unreadable", "error", "file cannot be read", "a missing file, a directory or no permission: nothing to check", "yes", unchecked="a file that cannot be read was not checked"),
    Rule("file-too-large", "error", "file over the size limit", "bounds memory (about 50 bytes per byte of file): no real URDF is anywhere near 64 MiB", "yes", unchecked="a file over the size limit is not read, so it was not checked"),
    Rule("check-budget", "error", "file left out by the run's time budget", "a run's time is bounded by its input (10 s and 100 s per MB of robot files, --time-budget to change it): N slow xacro files cannot take N times 10 s, and a file left out is reported, never passed", unchecked="the run's time budget ran out before the file was checked"),
    Rule("xml-invalid", "error", "not well-formed XML", "a parser that recovers from broken XML guesses what was meant; urdfdom refuses broken XML too (its TinyXML2 reads past a second root element, which kinfk refuses)", "yes", unchecked="a file that is not XML is not parsed, so it was not checked"),
    Rule("xml-doctype", "error", "DOCTYPE present", "DTDs bring entity expansion (billion laughs, XXE) and hidden default attributes", "yes", unchecked="a file with a DOCTYPE is not parsed, so it was not checked"),
    Rule("xml-trailing-nul", "warning", "NUL bytes after the document", "simulator bundles pad files so; urdfdom reads the text up to its first NUL and loads the robot, and so does kinfk; libxml2 (lxml, yourdfpy) refuses the file"),
    Rule("xml-declaration", "warning", "XML declaration libxml2 refuses", "a version other than 1.0, or whitespace before <?xml: libxml2 refuses the file; urdfdom and yourdfpy read it, and so does kinfk", inline="it is about line 1, where no comment can come first"),
    Rule("xml-namespace-undeclared", "warning", "namespace prefix never declared", "libxml2 calls it a namespace error; urdfdom ignores namespaces, so kinfk reads it as an extension"),
    Rule("xml-namespace-default", "warning", "default namespace on URDF elements", "urdfdom ignores namespaces and reads <robot xmlns=...> as plain URDF; namespace-aware tools find no <robot>"),
    Rule("xacro-error", "error", "xacro cannot expand the file", "an undefined property or argument, a bad expression, a missing include", "yes", unchecked="a xacro file that cannot be expanded was not checked"),
    Rule("xacro-unexpanded", "error", "unexpanded xacro", "${...}, $(...) and xacro: elements mean the file must be run through xacro first", "kinematic"),
    Rule("root-not-robot", "error", "root is not <robot>", "a URDF document is one <robot> element; urdfdom refuses any other root", "yes"),
    Rule("robot-name-missing", "error", "robot without a name", "the URDF spec requires <robot name>; urdfdom refuses the file and tools key on it"),
    Rule("robot-name-empty", "warning", "robot with an empty name", "urdfdom 3 and 6 (so pinocchio and ROS) read an empty <robot name> as the name '' (a missing one they refuse); the spec wants a name, and tools that key on it get none"),
    Rule("robot-version", "error", "unsupported URDF version", "urdfdom reads versions 1.0 to 1.2 and refuses the rest; a later version may mean something else", "yes"),
    Rule("no-links", "error", "robot without links", "there is nothing to pose; urdfdom refuses the file", "yes"),
    Rule("attribute-missing", "error", "required attribute missing", "the URDF spec requires it; a default would be a guess: urdfdom refuses the file for a missing link or joint name, parent or child link, limit effort or velocity, mimic joint or safety k_velocity, and drops a link's part that misses one", "kinematic"),
    Rule("number-invalid", "error", "not a number", "an attribute that must hold numbers holds something else: urdfdom refuses the file for a joint's number and drops the inertial, visual, collision or colour that holds one", "kinematic"),
    Rule("vector-size", "error", "wrong count of numbers", "xyz, rpy and axis take 3 numbers, quat_xyzw and rgba 4; a short vector is not padded silently: urdfdom refuses the file for a joint's vector and drops the inertial, visual or collision for a link's (a colour's it reads anyway)", "kinematic"),
    Rule("number-too-long", "error", "number attribute too long", "a number list of more than 1,000 characters is no URDF vector; refusing it bounds time and memory", "kinematic"),
    Rule("number-not-finite", "error", "NaN or infinity", "NaN and inf propagate into every pose below them; urdfdom reads neither (nor 1e400): it refuses the file for a joint's number and drops the part of a link that holds one", "kinematic"),
    Rule("number-separator", "warning", "whitespace urdfdom refuses in a number", "urdfdom splits number lists on spaces only and reads single numbers strictly: a TAB or line break in a list, or spaces after a number, make it refuse the file; kinfk and yourdfpy read it"),
    Rule("attribute-unknown", "warning", "attribute URDF does not define", "urdfdom and yourdfpy ignore it silently: a misspelt rpy loses a rotation"),
    Rule("element-unknown", "warning", "element URDF does not define", "urdfdom and yourdfpy ignore it silently: a misspelt <origin> loses an offset"),
    Rule("element-duplicate", "warning", "element given twice", "urdfdom and yourdfpy read the first and ignore the second without a word"),
    Rule("joint-attribute-unknown", "error", "joint attribute URDF does not define", "in a joint's <origin>, <axis>, <parent>, <child> or <mimic>: urdfdom and yourdfpy ignore it silently, and so does kinfk, so a misspelt xyz or rpy moves every link after the joint without a word; the file still loads"),
    Rule("joint-element-unknown", "error", "joint element URDF does not define", "in a <joint> or its <origin>, <axis>, <parent>, <child> or <mimic>: urdfdom and yourdfpy ignore it silently, and so does kinfk, so a misspelt <origin> or <axis> loses an offset or turns the motion about x; the file still loads"),
    Rule("joint-element-duplicate", "error", "joint <origin>, <axis>, <parent>, <child> or <mimic> given twice", "urdfdom and yourdfpy read the first and ignore the second without a word, and so does kinfk: which one the author meant is a guess, and the poses depend on it; the file still loads"),
    Rule("joint-quat-ignored", "error", "joint quat_xyzw in a URDF 1.0 file", "urdfdom reads quat_xyzw from URDF 1.1 on: in an older file a joint's quaternion is ignored, and so kinfk reads it, so the poses are not what the quaternion says; the file still loads"),
    # --- names and the tree ------------------------------------------------------------------------
    Rule("link-duplicate", "error", "duplicate link name", "joints refer to links by name; two links with one name are ambiguous, and urdfdom refuses the file", "yes"),
    Rule("joint-duplicate", "error", "duplicate joint name", "joint values are given by name; two joints with one name are ambiguous, and urdfdom refuses the file", "yes"),
    Rule("material-duplicate", "error", "duplicate material name", "links refer to materials by name; two definitions are ambiguous, and urdfdom refuses the file"),
    Rule("link-undefined", "error", "joint names an undefined link", "the joint connects nothing; urdfdom refuses the file (it compares names exactly, spaces included)", "yes"),
    Rule("link-implicit-root", "error", "root link used but not defined", "urdfdom refuses it; Drake (its world link) and yourdfpy take the undefined parent as the root, and so does kinfk"),
    Rule("joint-self", "error", "parent equals child", "a joint from a link to itself is a loop", "yes"),
    Rule("link-two-parents", "error", "link with two parents", "a tree has one parent per link; a second one makes the pose ambiguous", "yes"),
    Rule("tree-cycle", "error", "cycle", "a kinematic tree has no loops; solvers recurse forever on them", "yes"),
    Rule("tree-several-roots", "error", "several roots or unreachable links", "poses are relative to the one root; a second root has no pose, and urdfdom refuses the file", "yes"),
    # --- joints ------------------------------------------------------------------------------------
    Rule("joint-type-missing", "error", "joint without type", "the type decides how the joint moves; urdfdom refuses the file", "yes"),
    Rule("joint-type-unknown", "error", "unknown joint type", "treating an unknown type as fixed would be a guess; urdfdom refuses the file (it compares types exactly: ' revolute' and 'Revolute' are unknown)", "yes"),
    Rule("origin-rpy-and-quat", "error", "<origin> with both rpy and quat_xyzw", "two rotations for one frame: which one the author meant is a guess", "kinematic"),
    Rule("quat-zero", "error", "zero quaternion", "a quaternion of length 0 is no rotation", "kinematic"),
    Rule("quat-not-unit", "warning", "quaternion not of unit length", "it is normalised here (as urdfdom does); write a unit quaternion"),
    Rule("urdf-version-feature", "warning", "URDF 1.1 feature without version=\"1.1\"", "older urdfdom ignores quat_xyzw (the rotation is lost) and refuses <capsule>; declaring the version says what the file needs"),
    Rule("limit-missing", "error", "revolute or prismatic joint without <limit>", "the URDF spec requires it for these types (urdfdom refuses the file); kinfk leaves the joint unbounded"),
    Rule("limit-bounds-missing", "warning", "<limit> without lower or upper", "a missing bound is 0 (urdfdom's default): the joint is locked in several simulators; urdfdom refuses it in a file of version 1.2 (so pinocchio)"),
    Rule("limit-inverted", "warning", "lower limit above upper", "one simulator writes it for no limit, others refuse it (urdfdom in a file of version 1.2, so pinocchio); kinfk reads it as no limit"),
    Rule("limit-negative", "error", "negative effort, velocity or friction", "they are magnitudes: pinocchio refuses a negative effort, velocity or friction (its bounds cross), urdfdom a negative limit in a file of version 1.2"),
    Rule("dynamics-empty", "error", "<dynamics> without damping or friction", "urdfdom refuses the joint, so ROS and pinocchio refuse the file; the poses do not depend on it"),
    Rule("axis-zero", "error", "zero axis", "a zero axis gives NaN poses in one library and a non-rotation in another", "yes"),
    Rule("axis-not-unit", "warning", "axis not of unit length", "it is normalised here, but some tools scale the motion by its length"),
    Rule("mimic-undefined", "error", "mimic of an undefined joint", "urdfdom does not look the leader up: it (ROS, pinocchio without mimic) reads the joint as an ordinary one, and so does kinfk, its followers following it; pinocchio with mimic refuses the file"),
    Rule("mimic-cycle", "error", "mimic of itself or mimic cycle", "no joint in the loop has a value of its own", "yes"),
    Rule("mimic-leader-type", "error", "mimic of a joint that does not move", "a fixed, floating or planar leader has no single value to follow: urdfdom never reads <mimic>, so it (ROS, pinocchio without mimic) reads the joint as an ordinary one, and so does kinfk, its followers following it; pinocchio with mimic refuses the file"),
    Rule("mimic-joint-type", "error", "mimic on a floating or planar joint", "mimic gives one value; these joints take several: urdfdom and pinocchio (with mimic too) ignore the <mimic>, and so does kinfk"),
    Rule("mimic-type-mismatch", "warning", "mimic of a joint of another type", "a revolute following a prismatic joint mixes radians and metres"),
    Rule("mimic-on-fixed", "warning", "mimic on a fixed joint", "a fixed joint has nothing to move; the mimic is ignored"),
    Rule("mimic-portability", "warning", "mimic pinocchio cannot build", "pinocchio refuses a follower it reaches before its leader, a mimic of a mimic, and continuous-to-revolute mimics; kinfk folds them"),
    Rule("joint-floating", "info", "floating joint", "many consumers (yourdfpy, some simulators) drop or fix floating joints"),
    Rule("joint-planar", "info", "planar joint", "many consumers drop or fix planar joints"),
    # --- inertia -----------------------------------------------------------------------------------
    Rule("inertia-missing", "error", "<inertial> without <inertia>", "urdfdom complains and pinocchio goes on; other parsers invent a zero inertia"),
    Rule("mass-missing", "error", "<inertial> without <mass>", "urdfdom rejects it; other parsers invent a mass"),
    Rule("mass-negative", "error", "negative mass", "no body has a negative mass; simulators reject or explode on it"),
    Rule("mass-not-positive", "warning", "zero mass on a link with a collision", "a massless frame link is a common idiom, a massless body that collides is usually a mistake"),
    Rule("mass-zero-visual", "info", "zero mass on a link shown but not colliding", "a marker, sensor point or skin: urdfdom and pinocchio load it as a massless body, which is fine on a fixed joint; a simulator needs a mass on a moving one"),
    Rule("inertia-negative", "error", "negative principal moment of inertia", "no rigid body has one; negative beyond what rounding or truncating each entry to its written digits explains (a -1.3e-20 is an exporter's zero)"),
    Rule("inertia-not-positive-definite", "warning", "inertia with a zero principal moment", "a point mass or an all-zero placeholder; physics engines need a positive definite inertia (a link without geometry and with a mass <= 1e-6 kg is a massless frame: not reported)"),
    Rule("inertia-triangle", "warning", "inertia breaks the triangle inequality", "principal moments of a real body satisfy I1 + I2 >= I3"),
    # --- geometry, meshes, materials ---------------------------------------------------------------
    Rule("geometry-missing", "error", "visual or collision without geometry", "the URDF spec requires exactly one <geometry> shape"),
    Rule("geometry-unknown", "error", "unknown geometry shape", "expected box, cylinder, sphere, capsule or mesh"),
    Rule("geometry-size", "error", "negative size", "a box, cylinder, sphere or capsule has positive sizes"),
    Rule("geometry-zero", "warning", "zero size or scale", "a placeholder shape draws nothing and collides with nothing"),
    Rule("mesh-missing", "warning", "mesh file not found", "the robot poses, but nothing can draw or collide with that part"),
    Rule("mesh-unreadable", "warning", "mesh file unreadable", "the file exists but cannot be opened or is empty"),
    Rule("mesh-format", "warning", "mesh format not loadable", "trimesh, the viewer's loader, cannot read this format or content"),
    Rule("mesh-outside", "warning", "mesh outside the robot's folders", "a robot file may name only files of its own tree, its packages and the folders you name (--mesh-dir; --trust-meshes reads any): kinfk does not look whether it exists"),
    Rule("mesh-uri-malformed", "warning", "file:// URI with a host where a path was meant", "file://meshes/x.stl names the host 'meshes': kinfk and yourdfpy read it as meshes/x.stl beside the URDF, pinocchio from the working directory, a strict URI reader not at all"),
    Rule("package-unresolved", "warning", "package:// not found", "no --package, --package-dir, folder above the URDF, ROS_PACKAGE_PATH, AMENT_PREFIX_PATH or installed package holds it (by folder or package.xml name)"),
    Rule("material-undefined", "warning", "material used but not defined", "the part is drawn in a default colour; the name refers to nothing"),
    # --- kinfk's own comments ----------------------------------------------------------------------
    Rule("suppression-invalid", "warning", "kinfk: comment kinfk cannot read", "a misspelt directive or an unknown rule code silences nothing it was meant to", inline="it is about a kinfk: comment"),
    Rule("suppression-unused", "info", "kinfk: ignore that silences nothing", "the finding it was written for is gone (or was never at that line): the comment can go", inline="it is about a kinfk: comment"),
]
# fmt: on

RULES: dict[str, Rule] = {rule.code: rule for rule in _RULES}
# Errors that leave the poses defined but not what the file seems to say (urdfdom, and so kinfk,
# ignores a part of a joint's kinematics): the subcommands that print poses name these first.
POSE_RULES = frozenset(("joint-attribute-unknown", "joint-element-unknown", "joint-element-duplicate", "joint-quat-ignored"))
# The rules no kinfk: ignore comment can silence, and why (docs/rules.md's last column).
NOT_INLINE: dict[str, str] = {rule.code: rule.always or rule.inline for rule in _RULES if rule.always or rule.inline}


def silenceable(f: Finding) -> bool:
    """Whether ``select``, ``ignore`` or ``per-file-ignores`` (in a config file or on the command
    line) may leave ``f`` out: not when it means its file was not checked, nor when it blocks
    loading (a pull request's own config could otherwise pass a file ``kinfk.load`` refuses)."""
    return not (f.blocking or RULES[f.code].always)


def inline_silenceable(f: Finding) -> bool:
    """Whether a ``kinfk: ignore`` comment may silence ``f``: a :func:`silenceable` finding of a
    rule a comment can reach (see :data:`NOT_INLINE`)."""
    return silenceable(f) and f.code not in NOT_INLINE


def finding(code: str, location: Location, message: str, hint: str = "", *, kinematic: bool = False) -> Finding:
    """A :class:`Finding` for rule ``code``, with the catalogue's severity; ``kinematic`` says
    whether it is about a part of the kinematics (which decides it for ``blocks="kinematic"`` rules)."""
    rule = RULES[code]
    blocking = rule.blocks == "yes" or (rule.blocks == "kinematic" and kinematic)
    return Finding(code, rule.severity, location, message, hint, blocking)
