"""Bad input: every malformed file and every bad call raises a KinfkError subclass naming where.

The line a finding must point at carries the XML comment ``HERE`` (the loader ignores comments)."""

from __future__ import annotations

import math
import random

import numpy as np
import pytest

import kinfk

from conftest import ORACLE_TOL, ROBOTS, SEED

FILE = "bad.urdf"
HERE = "<!-- HERE -->"
J = "joint 'j'"
CANARY = "kinfk-canary-3f9a1c"  # content of a local file that must never surface in an error
ATTRS = {
    "origin": {"xyz": "0 0 0", "rpy": "0 0 0"},
    "axis": {"xyz": "0 0 1"},
    "limit": {"lower": "-1", "upper": "1", "effort": "1", "velocity": "1"},
}


# --- building blocks -----------------------------------------------------------------------------
def urdf(*body: str) -> str:
    return "\n".join(['<robot name="r">', *body, "</robot>"])


def links(*names: str) -> str:
    return "\n".join(f'<link name="{n}"/>' for n in names)


def el(tag: str, here: bool = False, **attrs: object) -> str:
    """``<tag .../>`` with the valid ATTRS of ``tag`` overridden by ``attrs`` (None drops one)."""
    values = {**ATTRS.get(tag, {}), **attrs}
    text = f"<{tag} " + " ".join(f'{k}="{v}"' for k, v in values.items() if v is not None) + "/>"
    return f"{text} {HERE}" if here else text


def joint(name: str, parent: str, child: str, jtype: str = "continuous", *inner: str, here: bool = False) -> str:
    head = f'<joint name="{name}" type="{jtype}">' + (f" {HERE}" if here else "")
    return "\n".join([head, f'  <parent link="{parent}"/>', f'  <child link="{child}"/>', *(f"  {x}" for x in inner), "</joint>"])


def ab(jtype: str = "continuous", *inner: str, here: bool = False) -> str:
    """Links a, b and joint j from a to b."""
    return urdf(links("a", "b"), joint("j", "a", "b", jtype, *inner, here=here))


def abc(*joints: str) -> str:
    return urdf(links("a", "b", "c"), *joints)


def follower(leader_type: str, jtype: str, *inner: str, here: bool = False) -> str:
    """Links a, b, c, joint elbow from a to b, and joint j from b to c (the one with a <mimic>)."""
    return abc(joint("elbow", "a", "b", leader_type), joint("j", "b", "c", jtype, *inner, here=here))


def marked_line(text: str) -> int:
    (marked,) = [n for n, line in enumerate(text.splitlines(), start=1) if HERE in line]  # exactly one per case
    return marked


def refuse(text: str, strict: bool = False) -> kinfk.InvalidRobotError:
    with pytest.raises(kinfk.InvalidRobotError) as info:
        kinfk.load_string(text, file=FILE, strict=strict)
    return info.value


def refuse_where_it_blocks(text: str, code: str) -> kinfk.InvalidRobotError:
    """The error ``strict=True`` refuses the file with; the lenient load refuses it too when that
    error blocks, and otherwise loads keeping it in ``robot.findings``."""
    err = refuse(text, strict=True)
    if err.findings[0].blocking:
        assert str(refuse(text)) == str(err)
    else:
        robot = kinfk.load_string(text, file=FILE)
        assert [str(f) for f in robot.findings if f.code == code] == [str(err.findings[0])]
    return err


def assert_finding(err: kinfk.InvalidRobotError, code: str, line: int, element: str) -> None:
    """The first finding has ``code`` at ``line`` on ``element``, and ``str(err)`` says so."""
    finding = err.findings[0]
    assert (finding.code, finding.severity, finding.location.line, finding.location.element) == (code, "error", line, element)
    assert finding.location.file == FILE
    assert str(err).startswith(f"{FILE}:{line}: {element}: ")


# --- one malformed file per rule: (code, file, element named, words in the message) -------------
LIMIT = el("limit")
ZERO_AXIS = el("axis", True, xyz="0 0 0")
MIMIC_XYZ = ("mimic-undefined", follower("continuous", "continuous", el("mimic", True, joint="xyz")), J, "the name of a <joint>")
F_G = (
    joint("f", "b", "c", "continuous", el("mimic", True, joint="nowhere")),
    joint("g", "c", "d", "continuous", el("mimic", joint="f")),
)
MIMIC_CHAIN = urdf(links(*"abcd"), joint("i", "a", "b"), *F_G)  # g mimics f, whose leader is missing: f is to blame, not g
RULES = [
    ("root-not-robot", f'<sdf name="r"> {HERE}\n<link name="a"/>\n</sdf>', "<sdf>", "expected <robot>"),
    ("robot-name-missing", f'<robot> {HERE}\n<link name="a"/>\n</robot>', "<robot>", "no name"),
    ("no-links", f'<robot name="r"> {HERE}\n</robot>', "robot 'r'", "no <link>"),
    ("link-duplicate", urdf(links("a", "b"), f'<link name="a"/> {HERE}', joint("j", "a", "b")), "link 'a'", "first at line 2"),
    ("joint-duplicate", abc(joint("j", "a", "b"), joint("j", "b", "c", here=True)), J, "defined twice"),
    ("link-undefined", urdf(links("base_link", "b"), joint("j", "base_lnk", "b", here=True)), J, "did you mean 'base_link'?"),
    ("link-undefined", urdf(links("a", "arm_link"), joint("j", "a", "arm_lnk", here=True)), J, "did you mean 'arm_link'?"),
    ("link-two-parents", abc(joint("i", "a", "c"), joint("j", "b", "c", here=True)), J, "already has parent joint 'i'"),
    ("joint-self", urdf(links("a"), joint("j", "a", "a", here=True)), J, "same link 'a'"),
    ("tree-several-roots", urdf(links("a", "b"), f'<link name="c"/> {HERE}', joint("j", "a", "b")), "link 'c'", "2 root links"),
    ("joint-type-unknown", ab("hinge", here=True), J, "'hinge'"),
    ("joint-type-missing", ab("continuous", here=True).replace(' type="continuous"', ""), J, "no type"),
    ("attribute-missing", ab("fixed", here=True).replace('<parent link="a"/>', ""), J, "<parent> link"),
    ("attribute-missing", ab("fixed").replace('<child link="b"/>', f"<child/> {HERE}"), J, "<child> link"),
    ("attribute-missing", ab("fixed", here=True).replace(' name="j"', ""), "<joint>", "no name"),
    ("attribute-missing", urdf(links("a"), f"<link/> {HERE}"), "<link>", "no name"),
    ("limit-missing", ab("revolute", here=True), J, "revolute joint has no <limit>"),
    ("limit-missing", ab("prismatic", here=True), J, "prismatic joint has no <limit>"),
    ("attribute-missing", ab("revolute", el("limit", True, effort=None)), J, "no effort"),
    ("attribute-missing", ab("prismatic", el("limit", True, velocity=None)), J, "no velocity"),
    ("axis-zero", ab("revolute", LIMIT, ZERO_AXIS), J, "axis [0 0 0] has zero length"),
    ("axis-zero", ab("prismatic", LIMIT, ZERO_AXIS), J, "axis [0 0 0] has zero length"),
    ("axis-zero", ab("continuous", ZERO_AXIS), J, "axis [0 0 0] has zero length"),
    ("mimic-undefined", follower("continuous", "continuous", el("mimic", True, joint="elbw")), J, "did you mean 'elbow'?"),
    ("mimic-cycle", ab("continuous", el("mimic", True, joint="j")), J, "mimics itself"),
    ("mimic-leader-type", follower("fixed", "continuous", el("mimic", True, joint="elbow")), J, "the fixed joint 'elbow'"),
    ("mimic-joint-type", follower("continuous", "floating", el("mimic", True, joint="elbow")), J, "floating joint cannot"),
    ("attribute-missing", ab("continuous", el("mimic", True, multiplier=2)), J, "<mimic> has no joint"),
    MIMIC_XYZ,
    ("mimic-undefined", MIMIC_CHAIN, "joint 'f'", "mimics joint 'nowhere', which is not defined"),
]
VECTORS = (("origin", "xyz"), ("origin", "rpy"), ("axis", "xyz"))
BAD_NUMBERS = [
    *[("vector-size", tag, attr, value) for tag, attr in VECTORS for value in ("1 0", "1 0 0 0", "")],
    ("vector-size", "limit", "lower", "0 1"),
    *[("number-invalid", tag, attr, value) for tag, attr in VECTORS for value in ("a b c", "1,0,0")],
    ("number-invalid", "limit", "upper", "one"),
    *[("number-not-finite", tag, attr, value) for tag, attr in VECTORS for value in ("nan 0 0", "0 inf 0", "0 0 -inf")],
    *[("number-not-finite", "limit", attr, value) for attr in ATTRS["limit"] for value in ("nan", "inf", "-inf")],
    ("number-invalid", "origin", "xyz", "1_0 0 0"),  # Python's float() would read 10 (PEP 515)
]


# Errors that leave the kinematics defined: the file loads, the finding stays on the robot.
NOT_BLOCKING = {("robot-name-missing", "no name"), ("limit-missing", "has no <limit>"), ("attribute-missing", "no effort")}
NOT_BLOCKING |= {("attribute-missing", "no velocity")}
NOT_BLOCKING |= {("mimic-undefined", ""), ("mimic-leader-type", "")}  # read as an independent joint, as urdfdom reads it
NOT_BLOCKING |= {("mimic-joint-type", "")}  # the <mimic> is ignored, as urdfdom and pinocchio ignore it


@pytest.mark.parametrize(("code", "text", "element", "says"), RULES, ids=[r[0] for r in RULES])
def test_each_rule_names_its_code_line_and_element(code: str, text: str, element: str, says: str) -> None:
    err = refuse_where_it_blocks(text, code)
    assert_finding(err, code, marked_line(text), element)
    assert [f.code for f in err.findings] == [code]
    assert says in str(err)
    assert err.findings[0].blocking == (not any(code == c and words in says for c, words in NOT_BLOCKING))


@pytest.mark.parametrize(("code", "tag", "attr", "value"), BAD_NUMBERS)
def test_bad_numbers_are_refused_at_their_element(code: str, tag: str, attr: str, value: str) -> None:
    text = ab("revolute", *(el(t, True, **{attr: value}) if t == tag else el(t) for t in ATTRS))
    err = refuse_where_it_blocks(text, code)
    assert_finding(err, code, marked_line(text), J)
    assert f'{attr}="{value}"' in str(err)
    assert err.findings[0].blocking == (tag != "limit")  # a joint's origin and axis are its kinematics; its limit is not


def test_an_unreadable_bound_leaves_the_joint_unbounded_and_said_so() -> None:
    robot = kinfk.load_string(ab("revolute", el("limit", upper="one")), file=FILE)
    assert [f.code for f in robot.findings] == ["number-invalid"]
    lower, upper = robot.limits
    assert (lower[0], upper[0]) == (-1.0, math.inf)


def test_inverted_limits_load_as_no_limit_with_a_warning() -> None:
    """lower="1" upper="-1" is one simulator's way of writing "no limit" (measured in PyBullet's data)."""
    text = ab("prismatic", el("limit", True, lower=1, upper=-1))
    robot = kinfk.load_string(text, file=FILE, strict=True)  # a warning, not an error
    (w,) = robot.findings
    assert (w.code, w.severity, w.location.line, w.location.element) == ("limit-inverted", "warning", marked_line(text), J)
    assert "lower 1.0 > upper -1.0" in w.message and "no limit" in w.message
    assert [b.tolist() for b in robot.limits] == [[-math.inf], [math.inf]]
    np.testing.assert_allclose(robot.fk([2.5])["b"][:3, 3], [2.5, 0.0, 0.0], rtol=0, atol=ORACLE_TOL)  # x axis, 2.5 m


def test_a_limit_without_bounds_is_locked_at_zero_as_urdfdom_reads_it() -> None:
    text = ab("revolute", el("limit", True, lower=None, upper=None))
    robot = kinfk.load_string(text, file=FILE)
    (w,) = robot.findings
    assert (w.code, w.severity, w.location.line) == ("limit-bounds-missing", "warning", marked_line(text))
    assert "no lower and no upper" in w.message
    assert [b.tolist() for b in robot.limits] == [[0.0], [0.0]]


def test_a_cycle_is_refused_and_named() -> None:
    text = abc(joint("j1", "a", "b"), joint("j2", "b", "c"), joint("j3", "c", "a"))
    (finding,) = refuse(text).findings  # returning at all shows the cycle search terminates
    lines = {f"joint '{n}'": 1 + text.splitlines().index(f'<joint name="{n}" type="continuous">') for n in ("j1", "j2", "j3")}
    assert (finding.code, finding.location.line) == ("tree-cycle", lines[finding.location.element])
    assert all(f"{x} -> " in finding.message for x in "abc")


# --- mimics --------------------------------------------------------------------------------------
def test_a_mimic_cycle_is_refused_for_each_joint_on_it() -> None:
    j1 = joint("j1", "a", "b", "continuous", el("mimic", joint="j2"))
    j2 = joint("j2", "b", "c", "continuous", el("mimic", joint="j1"))
    err = refuse(abc(j1, j2))
    assert {(f.code, f.location.element) for f in err.findings} == {("mimic-cycle", "joint 'j1'"), ("mimic-cycle", "joint 'j2'")}
    assert "j1 -> j2 -> j1" in str(err)


def test_mimic_on_a_fixed_joint_loads_with_a_warning() -> None:
    text = follower("continuous", "fixed", el("mimic", True, joint="elbow"))
    robot = kinfk.load_string(text, file=FILE)
    (w,) = robot.findings
    assert (w.code, w.severity, w.location.line, w.location.element) == ("mimic-on-fixed", "warning", marked_line(text), J)
    assert robot.joint_names == ("elbow",)


def test_mimic_of_a_mimic_defined_before_its_leader_follows_the_leader() -> None:
    m1, o1, m2, o2 = 2.0, 0.5, -3.0, 0.25
    origin, limit = el("origin", xyz="0.1 0.2 0.3", rpy="0.1 -0.2 0.3"), el("limit", lower=-5, upper=5)
    spec = {  # joint: parent, child, type, axis, mimic
        "j1": ("a", "b", "revolute", el("axis", xyz="0 0 1"), ""),
        "j2": ("b", "c", "continuous", el("axis", xyz="0 0.6 0.8"), el("mimic", joint="j1", multiplier=m1, offset=o1)),
        "j3": ("c", "d", "prismatic", el("axis", xyz="1 0 0"), el("mimic", joint="j2", multiplier=m2, offset=o2)),
    }

    def robot(order: list[str], with_mimics: bool) -> kinfk.Robot:
        joints = [joint(n, *spec[n][:3], origin, spec[n][3], limit, spec[n][4] if with_mimics else "") for n in order]
        return kinfk.load_string(urdf(links(*"abcd"), *joints), file=FILE)

    followed, by_hand = robot(["j3", "j2", "j1"], with_mimics=True), robot(["j1", "j2", "j3"], with_mimics=False)
    assert followed.joint_names == ("j1",) and by_hand.joint_names == ("j1", "j2", "j3")
    for q in (0.0, 0.7, -1.3):
        Ts, expected = followed.fk([q]), by_hand.fk([q, m1 * q + o1, m2 * (m1 * q + o1) + o2])
        for link in "abcd":
            np.testing.assert_allclose(Ts[link], expected[link], rtol=0, atol=ORACLE_TOL)


# --- XML syntax, encodings and security ----------------------------------------------------------
UNREADABLE = {
    "empty": ("", 0),
    "whitespace": ("  \n\t\n", 0),
    "text": ("this is not xml", 1),
    "unclosed": ('<robot name="r">\n<link name="a">\n</robot>', 3),
    "bad-utf8": (b'<robot name="r\xff"><link name="a"/></robot>', 1),
    "encoding": ('<?xml version="1.0" encoding="no-such-encoding"?><robot name="r"><link name="a"/></robot>', 1),
    "nul": (b"\x00\x01\x02\xff\xfe", 1),
    **{f"garbage-{n}": (random.Random(SEED + n).randbytes(300), 1) for n in range(5)},
}


@pytest.mark.parametrize(("data", "line"), UNREADABLE.values(), ids=UNREADABLE.keys())
def test_unreadable_xml_is_a_syntax_error_with_file_and_line(data: str | bytes, line: int) -> None:
    with pytest.raises(kinfk.URDFSyntaxError) as info:
        kinfk.load_string(data, file=FILE)
    assert (info.value.file, info.value.line) == (FILE, line)
    assert str(info.value).startswith(f"{FILE}:{line}: " if line else f"{FILE}: ")


def test_truncated_and_corrupted_files_never_raise_anything_else() -> None:
    good = (ROBOTS / "planar_2r.urdf").read_bytes()
    rng = random.Random(SEED)
    variants = [good[:n] for n in range(0, len(good), 7)]
    variants += [good[:n] + bytes([rng.randrange(256)]) + good[n + 1 :] for n in (rng.randrange(len(good)) for _ in range(300))]
    for data in variants:
        try:
            kinfk.load_string(data, file=FILE)
        except kinfk.KinfkError as err:
            assert str(err).startswith(FILE)


LAUGHS = ['<!ENTITY lol "lol">'] + [f'<!ENTITY lol{i} "{("&lol" + str(i - 1 or "") + ";") * 10}">' for i in range(1, 10)]
LAUGH_USES = ['<robot name="&lol9;"><link name="a"/></robot>', '<robot name="r"><link name="a"/>&lol9;</robot>']


@pytest.mark.parametrize("use", LAUGH_USES, ids=["attribute", "content"])
def test_billion_laughs_is_refused(use: str) -> None:
    text = '<?xml version="1.0"?>\n<!DOCTYPE robot [\n' + "\n".join(LAUGHS) + f"\n]>\n{use}"
    with pytest.raises((kinfk.URDFSyntaxError, kinfk.InvalidRobotError)):
        kinfk.load_string(text, file=FILE)


XXE = {
    "general": '<!ENTITY x SYSTEM "{url}">',
    "parameter": '<!ENTITY % x SYSTEM "{url}"> %x;',
    "error-based": '<!ENTITY % f SYSTEM "{url}"><!ENTITY % e "<!ENTITY &#x25; x SYSTEM \'file:///no/%f;\'>"> %e; %x;',
}


@pytest.mark.parametrize("doctype", XXE.values(), ids=XXE.keys())
@pytest.mark.parametrize("use", ['<robot name="&x;"><link name="a"/></robot>', '<robot name="r"><link name="a"/>&x;</robot>'])
def test_external_entities_are_refused_and_never_read(tmp_path, doctype: str, use: str) -> None:
    canary, path = tmp_path / "canary.txt", tmp_path / "xxe.urdf"
    canary.write_text(CANARY)
    path.write_text(f'<?xml version="1.0"?>\n<!DOCTYPE robot [{doctype.format(url=canary.as_uri())}]>\n{use}\n')
    with pytest.raises(kinfk.KinfkError) as info:
        kinfk.load(path)
    assert str(info.value).startswith(str(path))
    assert CANARY not in str(info.value) + repr(info.value) + "".join(map(str, getattr(info.value, "findings", ())))


DTDS = {
    "external": '<!DOCTYPE robot SYSTEM "{url}">',
    "internal": "<!DOCTYPE robot [{attlist}]>",
}


@pytest.mark.parametrize("doctype", DTDS.values(), ids=DTDS.keys())
def test_a_dtd_cannot_supply_attributes(tmp_path, doctype: str) -> None:
    attlist = f'<!ATTLIST robot name CDATA "{CANARY}">'  # applied, a DTD would name the robot CANARY
    (tmp_path / "robot.dtd").write_text(attlist)
    text = doctype.format(url=(tmp_path / "robot.dtd").as_uri(), attlist=attlist) + '\n<robot><link name="a"/></robot>'
    with pytest.raises(kinfk.KinfkError) as info:
        kinfk.load_string(text, file=FILE)
    assert CANARY not in str(info.value)


def test_very_deep_nesting_is_a_kinfk_error_not_a_recursion_error() -> None:
    with pytest.raises(kinfk.KinfkError):
        kinfk.load_string('<robot name="r">' + "<a>" * 100_000 + "</a>" * 100_000 + "</robot>", file=FILE)


# --- accepted oddities ---------------------------------------------------------------------------
def test_extra_tags_comments_bom_tabs_and_scientific_notation_are_accepted() -> None:
    text = urdf(
        "<!-- a comment --><?some-instruction?>",
        links("a", "b"),
        '<gazebo reference="a"><material>Gazebo/Grey</material></gazebo>',
        '<transmission name="t"><type>transmission_interface/SimpleTransmission</type></transmission>',
        '<ros2_control name="hw" type="system"><hardware><plugin>mock</plugin></hardware></ros2_control>',
        joint("j", "a", "b", "revolute", '<origin\txyz="1e-1\t-2.5E+0  3e0"\trpy="0 0 1.5e-1"/>', '\t<axis xyz="0 0 1"/>', LIMIT),
    )
    bom = b"\xef\xbb\xbf"
    for data in (text, "\ufeff" + text, bom + text.encode(), bom + b'<?xml version="1.0" encoding="UTF-8"?>\n' + text.encode()):
        robot = kinfk.load_string(data, file=FILE)
        assert (robot.link_names, robot.joint_names) == (("a", "b"), ("j",))
        np.testing.assert_allclose(robot.joint("j").origin[:3, 3], [0.1, -2.5, 3.0], rtol=0, atol=ORACLE_TOL)
        c, s = math.cos(0.15), math.sin(0.15)
        np.testing.assert_allclose(robot.fk([0.0])["b"][:2, :2], [[c, -s], [s, c]], rtol=0, atol=ORACLE_TOL)


def test_a_non_unit_axis_is_normalised_and_a_fixed_joint_may_have_a_zero_one() -> None:
    limit = el("limit", lower=-4, upper=4)
    z = joint("z", "a", "b", "revolute", el("axis", xyz="0 0 2"), limit)
    tilted = joint("tilted", "b", "c", "revolute", el("axis", xyz="1 1 0"), limit)
    slide = joint("slide", "c", "d", "prismatic", el("axis", xyz="0 -3 0"), limit)
    fixed = joint("fixed", "d", "e", "fixed", el("axis", xyz="0 0 0"))
    robot = kinfk.load_string(urdf(links(*"abcde"), z, tilted, slide, fixed), file=FILE)
    assert [robot.joint(n).motion for n in ("z", "tilted", "slide")] == [kinfk.Motion.R_Z, kinfk.Motion.R_AXIS, kinfk.Motion.T_Y]
    u = np.array([1.0, 1.0, 0.0]) / math.sqrt(2)
    np.testing.assert_allclose(
        [robot.joint(n).axis for n in ("z", "tilted", "slide")], [[0, 0, 1], u, [0, -1, 0]], rtol=0, atol=ORACLE_TOL
    )
    a, b, t = 0.4, -1.1, 0.3
    K = np.array([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])
    R_z = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
    R_u = np.eye(3) + math.sin(b) * K + (1 - math.cos(b)) * K @ K  # Rodrigues about the unit axis
    Ts = robot.fk([a, b, t])
    np.testing.assert_allclose(Ts["b"][:3, :3], R_z, rtol=0, atol=ORACLE_TOL)
    np.testing.assert_allclose(Ts["c"][:3, :3], R_z @ R_u, rtol=0, atol=ORACLE_TOL)
    np.testing.assert_allclose(Ts["d"][:3, 3], R_z @ R_u @ [0, -t, 0], rtol=0, atol=ORACLE_TOL)
    np.testing.assert_array_equal(Ts["e"], Ts["d"])


def test_a_5000_link_chain_loads_and_solves() -> None:
    n, step = 5000, 0.001
    origin = el("origin", xyz=f"{step} 0 0")
    body = [links(*(f"l{i}" for i in range(n + 1)))]
    body += [joint(f"j{i}", f"l{i - 1}", f"l{i}", "continuous", origin, el("axis")) for i in range(1, n + 1)]
    robot = kinfk.load_string(urdf(*body), file=FILE)
    assert robot.dof == n
    np.testing.assert_allclose(robot.pose(f"l{n}", np.zeros(n))[:3, 3], [n * step, 0, 0], rtol=0, atol=1e-9)
    # Every joint at theta about z: the tip is step * sum_{k<n} e^{ik theta} = step (1 - e^{in theta}) / (1 - e^{i theta}).
    for theta in (0.3, 2 * math.pi / n):  # 2 pi / n closes the chain into a regular n-gon: the tip is back at the root
        tip = step * (1 - np.exp(1j * n * theta)) / (1 - np.exp(1j * theta))
        T = robot.fk(np.full(n, theta))[f"l{n}"]
        np.testing.assert_allclose(T[:3, 3], [tip.real, tip.imag, 0], rtol=0, atol=1e-9)
        c, s = math.cos(n * theta), math.sin(n * theta)
        np.testing.assert_allclose(T[:2, :2], [[c, -s], [s, c]], rtol=0, atol=1e-9)


# --- files ---------------------------------------------------------------------------------------
def test_a_missing_file_and_a_directory_are_input_file_errors(tmp_path) -> None:
    for path in (tmp_path / "missing.urdf", tmp_path):
        with pytest.raises(kinfk.InputFileError) as info:
            kinfk.load(path)
        assert str(info.value).startswith(str(path))


# --- bad calls -----------------------------------------------------------------------------------
P2R = kinfk.load(ROBOTS / "planar_2r.urdf")
FREE_CHAIN = [joint("base", "world", "body", "floating"), joint("slider", "body", "sled", "planar", el("axis"))]
FREE = kinfk.load_string(urdf(links("world", "body", "sled", "arm"), *FREE_CHAIN, joint("j", "sled", "arm")), file=FILE)
C, U = kinfk.ConfigurationError, kinfk.UnknownNameError
BAD_Q = [[0.0], [0.0] * 3, 0.0, np.zeros((2, 3)), np.zeros((2, 2, 2)), None]
BAD_CALLS = {  # id: (call, error, words in its message); P2R has joints shoulder, elbow; FREE has base, slider, j
    "floating-3x3": (lambda: FREE.fk([0.0], floating={"base": np.eye(3)}), C, "has shape (3, 3)"),
    "floating-flat": (lambda: FREE.fk([0.0], floating={"base": np.eye(4).ravel()}), C, "has shape (16,)"),
    "floating-nan": (lambda: FREE.fk([0.0], floating={"base": np.full((4, 4), np.nan)}), C, "expected finite"),
    "floating-4d": (lambda: FREE.fk([0.0], floating={"base": np.zeros((2, 4, 4, 1))}), C, "has shape (2, 4, 4, 1)"),
    "floating-revolute": (lambda: FREE.fk([0.0], floating={"j": np.eye(4)}), C, "joint 'j' is continuous, not floating"),
    "floating-planar": (lambda: FREE.fk([0.0], floating={"slider": np.eye(4)}), C, "is planar, not floating"),
    "floating-unknown": (lambda: FREE.fk([0.0], floating={"bse": np.eye(4)}), U, "unknown joint 'bse'; did you mean 'base'?"),
    "floating-text": (lambda: FREE.fk([0.0], floating={"base": "eye"}), C, "floating joint 'base' is not numbers"),
    "planar-floating": (lambda: FREE.fk([0.0], planar={"base": [0, 0, 0]}), C, "is floating, not planar"),
    "planar-2": (lambda: FREE.fk([0.0], planar={"slider": [1, 2]}), C, "has shape (2,)"),
    "planar-4": (lambda: FREE.fk([0.0], planar={"slider": [1, 2, 3, 4]}), C, "has shape (4,)"),
    "planar-2x2": (lambda: FREE.fk([0.0], planar={"slider": np.zeros((2, 2))}), C, "has shape (2, 2)"),
    "planar-inf": (lambda: FREE.fk([0.0], planar={"slider": [0, math.inf, 0]}), C, "expected finite"),
    "batch-sizes": (lambda: FREE.fk(np.zeros((2, 1)), planar={"slider": np.zeros((3, 3))}), C, "batch sizes [2, 3]"),
    "q-unknown": (lambda: P2R.fk({"shouldr": 0, "elbow": 0}), U, "unknown joint 'shouldr'; did you mean 'shoulder'?"),
    "q-missing": (lambda: P2R.fk({"shoulder": 0.0}), C, "no value for joint 'elbow'"),
    "q-map-nan": (lambda: P2R.fk({"shoulder": math.nan, "elbow": 0.0}), C, "NaN"),
    "q-map-ragged": (lambda: P2R.fk({"shoulder": [0, 1], "elbow": [0, 1, 2]}), C, "different lengths"),
    "q-map-2d": (lambda: P2R.fk({"shoulder": np.eye(2), "elbow": 0}), C, "1-D arrays"),
    "q-map-text": (lambda: P2R.fk({"shoulder": "zero", "elbow": 0}), C, "q['shoulder'] is not numbers"),
    **{f"q-shape-{n}": (lambda q=q: P2R.fk(q), C, "q has shape") for n, q in enumerate(BAD_Q)},
    "q-nan": (lambda: P2R.fk([0.0, math.nan]), C, "NaN"),
    "q-inf": (lambda: P2R.fk([math.inf, 0.0]), C, "infinite"),
    "q-strings": (lambda: P2R.fk(["a", "b"]), C, "q is not numbers"),
    "pose-unknown": (lambda: P2R.pose("nope", [0, 0]), U, "unknown link 'nope'; valid names: base, link1, link2, tool"),
    "transform-unknown": (lambda: P2R.transform("tol", "base", [0, 0]), U, "did you mean 'tool'?"),
    "joint-unknown": (lambda: P2R.joint("elbo"), U, "did you mean 'elbow'?"),
}


@pytest.mark.parametrize(("call", "error", "says"), BAD_CALLS.values(), ids=BAD_CALLS.keys())
def test_bad_calls_raise_configuration_or_unknown_name_errors(call, error: type[kinfk.KinfkError], says: str) -> None:
    FREE.fk([0.0], floating={"base": np.eye(4)}, planar={"slider": [1, 2, 3]})  # the right shapes are accepted
    with pytest.raises(error) as info:
        call()
    assert says in str(info.value)
    assert isinstance(info.value, {C: ValueError, U: LookupError}[error])  # so plain `except LookupError` works too


def test_a_non_rigid_floating_transform_or_a_non_string_name_is_refused() -> None:
    robot = kinfk.load(ROBOTS / "floating_base.urdf")
    q = np.zeros(robot.dof)
    with pytest.raises(kinfk.ConfigurationError, match="not a rigid transform"):
        robot.fk(q, floating={"base_joint": 2 * np.eye(4)})
    with pytest.raises(kinfk.UnknownNameError, match="unknown joint '1'"):
        robot.fk(q, floating={1: np.eye(4)})  # type: ignore[dict-item]
