"""Random damage to every shipped robot: ``check_file`` always answers with findings, ``kinfk.load``
either loads or raises a KinfkError, and the two agree (load succeeds exactly when check reports
no error, and refuses with check's errors).

Mutations: delete or duplicate an element, set an attribute to random text, a number, NaN or
``${x}``, swap a joint's parent and child, rename a link (often to another link's name), then
maybe truncate the text at a random byte, insert random bytes, change the XML declaration's
version or insert an element with an undeclared namespace prefix.
"""

from __future__ import annotations

import math
import pathlib
import re
import tempfile

import numpy as np
import pytest
from hypothesis import example, given, seed, settings
from hypothesis import strategies as st
from lxml import etree

import kinfk
from kinfk.check import check_file

from conftest import ROBOTS, SEED

ROBOT_FILES = sorted(ROBOTS.glob("*.urdf"))
MAX_EXAMPLES = 200  # per robot
PICK = st.integers(min_value=0, max_value=10**6)  # an index, taken modulo the number of candidates
# attribute names URDF uses, so a mutation can also add an attribute an element lacks
URDF_ATTRS = ("name", "type", "link", "joint", "xyz", "rpy", "lower", "upper", "effort", "velocity", "value", "size")
URDF_ATTRS += ("quat_xyzw", "version", "acceleration", "rpY")  # URDF 1.1/1.2 and a misspelling
XML_TEXT = st.text(alphabet=st.characters(codec="utf-8", exclude_categories=("Cs", "Cc", "Co", "Cn")), max_size=12)
SPECIAL = ("nan", "NaN", "inf", "-inf", "1e400", "${x}", "$(find pkg)", "", " ", "1_0", "0 0 0", "1 2", "0 0 0 0", "-1")
VALUES = st.one_of(
    XML_TEXT,
    st.sampled_from(SPECIAL),
    st.integers(min_value=-(10**6), max_value=10**6).map(str),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.lists(st.floats(allow_nan=True, allow_infinity=True).map(repr), min_size=1, max_size=4).map(" ".join),
)
TREE_MUTATIONS = st.one_of(
    st.tuples(st.just("delete"), PICK),
    st.tuples(st.just("duplicate"), PICK),
    st.tuples(st.just("attribute"), PICK, PICK, VALUES),
    st.tuples(st.just("swap"), PICK),
    st.tuples(st.just("rename"), PICK, st.one_of(PICK, XML_TEXT)),
)
BYTE_MUTATIONS = st.one_of(
    st.tuples(st.just("truncate"), PICK),
    st.tuples(st.just("insert"), PICK, st.binary(min_size=1, max_size=8)),
    # what libxml2 refuses and urdfdom reads: an odd declaration version, an undeclared prefix
    st.tuples(st.just("declaration"), PICK, st.sampled_from([b"0.0", b"1.1", b"2.0", b""])),
    st.tuples(st.just("prefix"), PICK, st.sampled_from([b"<drake:x/>", b'<link name="p:q" p:a="1"/>', b"<x:link/>"])),
)
BYTE_MUTATION = st.none() | st.none() | BYTE_MUTATIONS  # one file in three: most of these are no longer XML


def mutate_tree(root: etree._Element, mutation: tuple) -> None:
    kind, pick, *rest = mutation
    elements = [el for el in root.iter() if isinstance(el.tag, str)]  # not comments
    if kind in ("delete", "duplicate"):
        if len(elements) < 2:
            return
        el = elements[1:][pick % (len(elements) - 1)]  # never the root
        parent = el.getparent()
        if kind == "delete":
            parent.remove(el)
        else:
            parent.insert(parent.index(el) + 1, etree.fromstring(etree.tostring(el)))
    elif kind == "attribute":
        el = elements[pick % len(elements)]
        existing = rest[0] % 4 and el.attrib  # mostly an attribute the element has, sometimes a new one
        names = list(el.attrib) if existing else URDF_ATTRS
        el.set(names[rest[0] % len(names)], rest[1])
    elif kind == "swap":
        joints = root.findall("joint")
        parent, child = (joints[pick % len(joints)].find(tag) if joints else None for tag in ("parent", "child"))
        if parent is not None and child is not None:
            a, b = parent.get("link", ""), child.get("link", "")
            parent.set("link", b)
            child.set("link", a)
    else:
        links = root.findall("link")
        (new,) = rest
        if links:
            name = links[new % len(links)].get("name", "") if isinstance(new, int) else new
            links[pick % len(links)].set("name", name)


def mutate_bytes(data: bytes, mutation: tuple) -> bytes:
    kind, pick, *rest = mutation
    if kind == "declaration":
        return data.replace(b"version='1.0'", b"version='" + rest[0] + b"'", 1)
    if kind == "prefix":  # just after a start tag's end
        ends = [m.end() for m in re.finditer(rb"<(robot|link|joint)\b[^>]*[^/]>", data)]
        return data if not ends else data[: ends[pick % len(ends)]] + rest[0] + data[ends[pick % len(ends)] :]
    at = pick % (len(data) + 1)
    return data[:at] if kind == "truncate" else data[:at] + rest[0] + data[at:]


def damaged(path: pathlib.Path, tree_mutations: list[tuple], byte_mutation: tuple | None) -> bytes:
    root = etree.fromstring(path.read_bytes())
    for mutation in tree_mutations:
        mutate_tree(root, mutation)
    data = etree.tostring(root.getroottree(), xml_declaration=True, encoding="utf-8")
    return data if byte_mutation is None else mutate_bytes(data, byte_mutation)


def finding_key(f: kinfk.Finding) -> tuple[int, str, str, str]:
    return (f.location.line, f.code, f.location.element, f.message)


@pytest.mark.parametrize("source", ROBOT_FILES, ids=[p.name for p in ROBOT_FILES])
@seed(SEED)
@settings(max_examples=MAX_EXAMPLES, deadline=None)
@given(
    tree_mutations=st.lists(TREE_MUTATIONS, min_size=1, max_size=3),
    byte_mutation=BYTE_MUTATION,
)
@example(tree_mutations=[("attribute", 0, 0, "${x}")], byte_mutation=None)
@example(tree_mutations=[("swap", 0)], byte_mutation=None)
@example(tree_mutations=[("rename", 1, 0)], byte_mutation=None)
def test_check_and_load_agree_on_damaged_robots(
    source: pathlib.Path, tree_mutations: list[tuple], byte_mutation: tuple | None
) -> None:
    data = damaged(source, tree_mutations, byte_mutation)
    with tempfile.TemporaryDirectory() as folder:
        path = pathlib.Path(folder) / source.name
        path.write_bytes(data)
        findings = check_file(path)
        assert isinstance(findings, list)
        assert all(isinstance(f, kinfk.Finding) for f in findings)
        errors = [f for f in findings if f.severity == "error"]
        blocking = [f for f in errors if f.blocking]
        try:
            robot = kinfk.load(path)
        except kinfk.InvalidRobotError as err:  # the loader's refusal carries the same errors check reports
            assert blocking, f"load refused but check found no blocking error: {err}"
            assert sorted(map(finding_key, err.findings)) == sorted(map(finding_key, errors))
            return
        except kinfk.KinfkError as err:
            assert blocking, f"load refused but check found no blocking error: {err}"
            return
        assert blocking == [], "load succeeded although check reports a blocking error"
        meshes = ("mesh-missing", "mesh-unreadable", "mesh-format", "package-unresolved")
        assert sorted(map(finding_key, robot.findings)) == sorted(finding_key(f) for f in findings if f.code not in meshes)
        if errors:
            with pytest.raises(kinfk.InvalidRobotError):
                kinfk.load(path, strict=True)
    poses = robot.fk(np.zeros(robot.dof))
    assert set(poses) == set(robot.link_names)
    assert all(np.isfinite(T).all() for T in poses.values())


# --- numbers: what load accepts is a plain ASCII decimal ------------------------------------------
NUMBER_RE = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?", re.ASCII)  # C strtod in the "C" locale, decimal only
XML_SPACE = re.compile(r"[ \t\r\n]+")  # XML's whitespace, the only separator xs:list-like URDF vectors have
NUMBER_CHARS = "0123456789+-.eE_ \tnaifx"


def two_links(xyz: str) -> str:
    return (
        '<robot name="r"><link name="a"/><link name="b"/><joint name="j" type="fixed">'
        f'<parent link="a"/><child link="b"/><origin xyz="{xyz}"/></joint></robot>'
    )


def plain_finite_vector(text: str, count: int) -> bool:
    tokens = XML_SPACE.split(text.strip())
    return len(tokens) == count and all(NUMBER_RE.fullmatch(t) and math.isfinite(float(t)) for t in tokens)


@seed(SEED)
@settings(max_examples=MAX_EXAMPLES, deadline=None)
@given(st.text(alphabet=NUMBER_CHARS, max_size=14))
@example("1_0 0 0")
@example("1e400 0 0")
@example(".5 -1. +2e-3")
def test_origin_loads_exactly_when_it_is_three_plain_numbers(xyz: str) -> None:
    try:
        kinfk.load_string(two_links(xyz))
    except kinfk.InvalidRobotError as err:
        assert not plain_finite_vector(xyz, 3), err
        assert {f.code for f in err.findings} <= {"number-invalid", "vector-size", "number-not-finite"}
        return
    assert plain_finite_vector(xyz, 3)


# Non-ASCII digits and non-XML spaces: Python's float() and str.split() alone would take them;
# urdfdom refuses them.
@pytest.mark.parametrize("xyz", ["\u0661 0 0", "\uff11 0 0", "\u0967.\u0665 0 0", "1\u00a00 0", "1\u20030 0"])
def test_origin_refuses_non_ascii_numbers(xyz: str) -> None:
    with pytest.raises(kinfk.InvalidRobotError) as err:
        kinfk.load_string(two_links(xyz))
    assert [f.code for f in err.value.findings] == ["number-invalid"]
