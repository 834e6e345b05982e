"""A seeded, reproducible corpus of URDF mutations: every element and attribute of the URDF spec
removed, emptied, duplicated, given a wrong type, a negative, zero, NaN, infinite or huge value, a
wrong unit word, a wrong count of vector entries or odd whitespace.

The bases are three of ``robots/`` (ur5, the mimic gripper, the floating base) and two of this
module's own, :data:`SPEC` and :data:`SPEC_12`, which between them hold every element URDF defines
(materials with colour and texture; visual, collision and inertial with each geometry; calibration,
dynamics, safety_controller, limit, mimic; URDF 1.1's quat_xyzw and capsule, 1.2's acceleration).
Every element of the own bases is mutated; of a robot file's elements that are alike (the same path
with names left out, joints told apart by type) ``per_class`` are drawn with ``random.Random(seed)``.

Each :class:`Variant` has a stable id, ``base:target:mutation``, e.g.
``ur5:/robot/joint[@name='elbow_joint']/limit/@effort:nan``; :func:`corpus` with the same seed
gives the same variants, byte for byte. Not a test file: tests/oracles/test_mutation_corpus.py and
scripts/compare_validators.py judge it (see tests/mutation_judges.py).
"""

from __future__ import annotations

import copy
import pathlib
import random
import re
from collections.abc import Callable, Iterator
from dataclasses import dataclass

from lxml import etree

REPO = pathlib.Path(__file__).resolve().parents[1]
# The corpus the test judges; any other seed draws other instances of the same classes. Kept apart
# from conftest.SEED: docs/validators.md's counts were measured on this corpus (seed 23).
SEED = 23
PER_CLASS = 2  # instances drawn per class of alike elements in a robot file
# Placeholders for characters an XML serialiser would write as references: replaced in the text.
_TAB, _NEWLINE = "KINFKTAB", "KINFKNEWLINE"
_DUPLICATE = "kinfk-duplicate-attribute"

SPEC = """<?xml version="1.0"?>
<robot name="spec">
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
  <material name="skin"><texture filename="textures/skin.png"/></material>
  <link name="base">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.02"/>
    </inertial>
    <visual name="base_visual">
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><box size="0.2 0.2 0.1"/></geometry>
      <material name="grey"/>
    </visual>
    <collision name="base_collision">
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.1" length="0.1"/></geometry>
    </collision>
  </link>
  <link name="arm">
    <inertial>
      <mass value="1.0"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.001"/>
    </inertial>
    <visual>
      <geometry><sphere radius="0.05"/></geometry>
      <material name="red"><color rgba="1 0 0 1"/></material>
    </visual>
    <collision>
      <geometry><mesh filename="meshes/arm.stl" scale="0.001 0.001 0.001"/></geometry>
    </collision>
  </link>
  <link name="slider"/>
  <link name="follower"/>
  <link name="wheel"/>
  <link name="tool"/>
  <link name="free"/>
  <link name="plane"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="arm"/>
    <origin xyz="0 0 0.1" rpy="0 0 1.5707963267948966"/>
    <axis xyz="0 0 1"/>
    <calibration rising="0.1" falling="-0.1"/>
    <dynamics damping="0.5" friction="0.1"/>
    <limit lower="-1.57" upper="1.57" effort="10" velocity="2"/>
    <safety_controller soft_lower_limit="-1.5" soft_upper_limit="1.5" k_position="10" k_velocity="1"/>
  </joint>
  <joint name="slide" type="prismatic">
    <parent link="arm"/>
    <child link="slider"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.2" effort="5" velocity="0.5"/>
  </joint>
  <joint name="follow" type="prismatic">
    <parent link="arm"/>
    <child link="follower"/>
    <origin xyz="0 0.1 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.2" effort="5" velocity="0.5"/>
    <mimic joint="slide" multiplier="1.0" offset="0.0"/>
  </joint>
  <joint name="spin" type="continuous">
    <parent link="slider"/>
    <child link="wheel"/>
    <axis xyz="0 1 0"/>
    <limit effort="1" velocity="10"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="wheel"/>
    <child link="tool"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
  </joint>
  <joint name="free_joint" type="floating">
    <parent link="base"/>
    <child link="free"/>
  </joint>
  <joint name="plane_joint" type="planar">
    <parent link="base"/>
    <child link="plane"/>
    <axis xyz="0 0 1"/>
  </joint>
</robot>
"""

SPEC_12 = """<?xml version="1.0"?>
<robot name="spec_12" version="1.2">
  <link name="base">
    <visual><geometry><capsule radius="0.05" length="0.2"/></geometry></visual>
  </link>
  <link name="arm"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="arm"/>
    <origin xyz="0 0 0.1" quat_xyzw="0 0 0.7071067811865476 0.7071067811865476"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="2" acceleration="5" deceleration="5" jerk="50"/>
  </joint>
</robot>
"""


@dataclass(frozen=True)
class Variant:
    """One mutated file: ``id`` is ``base:target:mutation`` (``target`` an XPath-like path)."""

    base: str
    target: str
    mutation: str
    text: str

    @property
    def id(self) -> str:
        return f"{self.base}:{self.target}:{self.mutation}"

    @property
    def mutation_class(self) -> str:
        """What the variant does, whichever base and which of alike elements: ``target:mutation``
        with names and positions left out, e.g. ``/robot/joint/limit/@effort:nan``."""
        return re.sub(r"\[[^\]]*\]", "", self.target) + ":" + self.mutation


def bases() -> dict[str, str]:
    """The base robots by name: their text, each loaded by every judge without an error."""
    robots = REPO / "robots"
    return {
        "spec": SPEC,
        "spec_12": SPEC_12,
        "ur5": (robots / "ur5.urdf").read_text(),
        "gripper": (robots / "gripper.urdf").read_text(),
        "floating_base": (robots / "floating_base.urdf").read_text(),
    }


OWN_BASES = ("spec", "spec_12")  # every element mutated, not drawn
_VECTORS = {"xyz": 3, "rpy": 3, "size": 3, "scale": 3, "rgba": 4, "quat_xyzw": 4}
_NAMES = {("link", "name"), ("joint", "name"), ("material", "name"), ("robot", "name"), ("visual", "name")}
_NAMES |= {("collision", "name")}
_REFERENCES = {("parent", "link"), ("child", "link"), ("mimic", "joint")}
_FILES = {("mesh", "filename"), ("texture", "filename")}
_JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")


def corpus(seed: int = SEED, per_class: int = PER_CLASS) -> list[Variant]:
    """Every variant of every base, in a fixed order; the same ``seed`` gives the same corpus."""
    rng = random.Random(seed)
    variants: list[Variant] = []
    for name, text in bases().items():
        variants += base_variants(name, text, rng, per_class)
    ids = [v.id for v in variants]
    assert len(set(ids)) == len(ids), "variant ids must be unique"
    return variants


def covering_sample(variants: list[Variant], seed: int = SEED) -> list[Variant]:
    """One variant of each mutation class for each URDF version of the bases (a file of version 1.2
    is read more strictly), drawn with ``random.Random(seed)``, in corpus order: every class the
    corpus holds, in a fraction of its size."""
    rng = random.Random(seed)
    versions = {name: etree.fromstring(text.encode()).get("version", "1.0") for name, text in bases().items()}
    members: dict[tuple[str, str], list[int]] = {}
    for index, variant in enumerate(variants):
        members.setdefault((variant.mutation_class, versions[variant.base]), []).append(index)
    return [variants[i] for i in sorted(rng.choice(group) for group in members.values())]


def base_variants(base: str, text: str, rng: random.Random, per_class: int) -> list[Variant]:
    """The variants of one base: the document's own, then each drawn element's and attribute's."""
    root = etree.fromstring(text.encode())
    elements = [el for el in root.iter() if isinstance(el.tag, str)]
    paths = {el: _path(el) for el in elements}
    classes: dict[str, list[int]] = {}
    for index, el in enumerate(elements):
        classes.setdefault(_class(el), []).append(index)
    chosen: list[int] = []
    for members in classes.values():
        chosen += members if base in OWN_BASES else sorted(rng.sample(members, min(per_class, len(members))))
    out = list(_document_variants(base, text))
    for index in sorted(chosen):
        el = elements[index]
        for mutation, edit in _element_mutations(el):
            out.append(Variant(base, paths[el], mutation, _apply(text, index, edit)))
        for attr in el.keys():
            for mutation, edit in _attribute_mutations(el, attr, base in OWN_BASES):
                out.append(Variant(base, f"{paths[el]}/@{attr}", mutation, _apply(text, index, edit)))
    return out


Edit = Callable[[etree._Element], None]


def _apply(text: str, index: int, edit: Edit) -> str:
    root = etree.fromstring(text.encode())
    el = [e for e in root.iter() if isinstance(e.tag, str)][index]
    edit(el)
    out = '<?xml version="1.0"?>\n' + etree.tostring(root, encoding="unicode") + "\n"
    out = out.replace(_TAB, "\t").replace(_NEWLINE, "\n")
    if _DUPLICATE in out:  # a second copy of the attribute: not well-formed XML
        head, tail = out.split(f'{_DUPLICATE}="', 1)
        value, tail = tail.split('"', 1)
        name, _, value = value.partition("=")
        out = f'{head}{name}="{value}"{tail}'
    return out


def _path(el: etree._Element) -> str:
    parts = []
    while el is not None:
        parent = el.getparent()
        step = el.tag
        if el.tag in ("link", "joint", "material") and el.get("name") and parent is not None and parent.tag == "robot":
            step += f"[@name='{el.get('name')}']"
        elif parent is not None:
            same = [s for s in parent if s.tag == el.tag]
            if len(same) > 1:
                step += f"[{same.index(el) + 1}]"
        parts.append(step)
        el = parent
    return "/" + "/".join(reversed(parts))


def _class(el: etree._Element) -> str:
    """What makes elements alike: their tags up to the root, a joint's type, whether a link is a frame."""
    parts = []
    while el is not None:
        tag = el.tag
        if tag == "joint":
            tag += f"({el.get('type')})"
        elif tag == "link":
            tag += "(frame)" if len(el) == 0 else ""
        parts.append(tag)
        el = el.getparent()
    return "/".join(reversed(parts))


# --- mutations -----------------------------------------------------------------------------------
def _document_variants(base: str, text: str) -> Iterator[Variant]:
    """Mutations of the document around the robot: its declaration, root and end."""
    body = text.split("?>", 1)[1] if text.startswith("<?xml") else text
    edits = {
        "no-declaration": body.lstrip(),
        "declaration-1.1": '<?xml version="1.1"?>' + body,
        "space-before-declaration": " " + text,
        "byte-order-mark": "\ufeff" + text,
        "root-renamed": text.replace("<robot", "<sdf", 1).replace("</robot>", "</sdf>"),
        "unclosed-root": text.replace("</robot>", ""),
        "text-after-root": text + "garbage\n",
        "second-root": text + '<robot name="again"/>\n',
        "doctype": text.replace("<robot", "<!DOCTYPE robot>\n<robot", 1),
        "robot-emptied": '<?xml version="1.0"?>\n<robot name="r"/>\n',
    }
    for mutation, new in edits.items():
        yield Variant(base, "/", mutation, new)


def _element_mutations(el: etree._Element) -> Iterator[tuple[str, Edit]]:
    if el.getparent() is not None:
        yield "removed", lambda e: e.getparent().remove(e)
        yield "duplicated", lambda e: e.addnext(copy.deepcopy(e))
        yield "misspelt", lambda e: setattr(e, "tag", e.tag[:-1] if len(e.tag) > 4 else e.tag + "s")
    yield "emptied", _empty
    if len(el):
        yield "children-removed", lambda e: [e.remove(s) for s in list(e)]
    if el.tag == "geometry":
        yield "second-shape", lambda e: e.append(etree.Element("sphere", radius="0.1"))
    if el.tag == "joint":
        for jtype in _JOINT_TYPES:
            if jtype != el.get("type"):
                yield f"type={jtype}", lambda e, t=jtype: e.set("type", t)


def _empty(el: etree._Element) -> None:
    el.attrib.clear()
    for sub in list(el):
        el.remove(sub)


def _set(attr: str, value: str | None) -> Edit:
    def edit(el: etree._Element) -> None:
        if value is None:
            del el.attrib[attr]
        else:
            el.set(attr, value)

    return edit


def _attribute_mutations(el: etree._Element, attr: str, own: bool) -> Iterator[tuple[str, Edit]]:
    value = el.get(attr, "")
    key = (el.tag, attr)
    for mutation, new in _values(key, value):
        yield mutation, _set(attr, new)
    if own:  # XML allows no attribute twice: a few variants show both parsers refuse it
        yield "duplicated", _set(_DUPLICATE, f"{attr}={value}")


def _values(key: tuple[str, str], value: str) -> Iterator[tuple[str, str | None]]:
    tag, attr = key
    yield "removed", None
    yield "empty", ""
    yield "blank", " "
    if key in _NAMES or key in _REFERENCES or key in _FILES or attr == "type":
        yield from _word_values(key, value)
    elif attr == "version":
        for text in ("1.0", "1.1", "1.2", "2.0", "1", "1.0.0", " 1.0", "1.0 ", "01.1", "abc"):
            yield f"={text!r}", text
    else:
        yield from _number_values(value, _VECTORS.get(attr, 3 if (tag, attr) == ("axis", "xyz") else 1))


def _word_values(key: tuple[str, str], value: str) -> Iterator[tuple[str, str]]:
    yield "undefined-word", "nowhere"
    yield "lead-space", " " + value
    yield "trail-space", value + " "
    yield "non-ascii", value + "\u00e9"
    if key[1] == "type":
        yield "capitalised", value.capitalize()
        yield "unknown-word", "hinge"
    if key == ("robot", "name"):
        return
    if key in _NAMES and key[0] in ("link", "joint"):
        yield "name-of-another", {"link": "base", "joint": "shoulder"}[key[0]] if value not in ("base", "shoulder") else "arm"


def _number_values(value: str, count: int) -> Iterator[tuple[str, str]]:
    words = value.split() or ["0"] * count
    first, rest = words[0], words[1:]

    def joined(head: str) -> str:
        return " ".join([head, *rest])

    yield "word", "abc" if count == 1 else " ".join(["abc"] * count)
    yield "list" if count == 1 else "word-in-list", f"{first} {first}" if count == 1 else joined("x")
    if count > 1:
        yield "short", " ".join(words[:-1])
        yield "one", first
    yield "long", " ".join([*words, "0"])
    yield "negated", " ".join(w[1:] if w.startswith("-") else "-" + w for w in words)
    yield "zero", " ".join(["0"] * count)
    yield "nan", joined("nan")
    yield "inf", joined("inf")
    yield "-inf", joined("-inf")
    yield "huge", joined("1e308")
    yield "overflow", joined("1e400")
    yield "unit-deg", joined("90deg")
    yield "unit-m", joined(first + "m")
    yield "lead-space", " " + value
    yield "trail-space", value + " "
    yield "trail-tab", value + _TAB
    yield "hex", joined("0x1")
    yield "plus", joined("+" + first.lstrip("+-"))
    yield "comma-decimal", joined(first.replace(".", ",") if "." in first else first + ",5")
    yield "unicode-minus", joined("\u2212" + first.lstrip("+-"))
    if count > 1:
        yield "double-space", "  ".join(words)
        yield "tab-separated", _TAB.join(words)
        yield "tab-reference", "\t".join(words)  # serialised as &#9;
        yield "newline-separated", _NEWLINE.join(words)
        yield "comma-separated", ",".join(words)
        yield "bracketed", "[" + " ".join(words) + "]"
