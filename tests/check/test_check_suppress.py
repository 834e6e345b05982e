"""Inline suppression: ``<!-- kinfk: ignore[CODE] -->`` on the line before an element silences that
rule's findings at the element's line, and nothing else; comments kinfk cannot read, or that
silence nothing, are findings of their own."""

from __future__ import annotations

import pathlib

import pytest

from kinfk.check import check_file, check_text

from conftest import REPO

# Two findings, on two lines: mass-not-positive at <mass> (line 6), axis-not-unit at <axis> (line 12).
ROBOT = """\
<robot name="r">
  <link name="a"/>
  <link name="b">
    <inertial>
      {mass_comment}
      <mass value="0"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>
    </inertial>
    <collision><geometry><sphere radius="0.1"/></geometry></collision>
  </link>
  <joint name="j" type="revolute"><parent link="a"/><child link="b"/>
    {axis_comment}<axis xyz="0 0 2"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
"""
BOTH = [(6, "mass-not-positive"), (12, "axis-not-unit")]


def robot(mass_comment: str = "", axis_comment: str = "") -> str:
    return ROBOT.format(mass_comment=mass_comment, axis_comment=axis_comment)


def codes(text: str, tmp_path: pathlib.Path) -> list[tuple[int, str]]:
    path = tmp_path / "robot.urdf"
    path.write_text(text)
    found = check_file(path)
    assert check_text(text, str(path)) == found  # text and file agree
    return [(f.location.line, f.code) for f in found]


def test_without_comments_both_findings_are_reported(tmp_path: pathlib.Path) -> None:
    assert codes(robot(), tmp_path) == BOTH


@pytest.mark.parametrize(
    "comment",
    [
        "<!-- kinfk: ignore[mass-not-positive] -->",
        "<!--kinfk:ignore[mass-not-positive]-->",
        "<!-- kinfk: ignore[mass-not-positive, axis-not-unit] -->",  # axis-not-unit is unused there
        "<!-- kinfk: ignore[mass-not-positive] a frame link on purpose -->",
        "<!-- kinfk: ignore -->",
    ],
    ids=["one-code", "no-spaces", "two-codes", "with-reason", "bare"],
)
def test_a_comment_silences_the_next_element_only(comment: str, tmp_path: pathlib.Path) -> None:
    found = codes(robot(mass_comment=comment), tmp_path)
    unused = [(5, "suppression-unused")] if "axis-not-unit" in comment else []
    assert found == [*unused, (12, "axis-not-unit")]


def test_the_line_is_the_one_a_finding_reports(tmp_path: pathlib.Path) -> None:
    """libxml2 reports an element at the line of the '>' ending its start tag; so does the comment's target."""
    text = robot(mass_comment="<!-- kinfk: ignore[mass-not-positive] -->").replace(
        '<mass value="0"/>', '<mass\n   value="0"\n   />'
    )
    assert codes(text, tmp_path) == [(14, "axis-not-unit")]
    comment = "<!-- kinfk: ignore[mass-not-positive, attribute-unknown] -->"
    text = robot(mass_comment=comment).replace('<mass value="0"/>', '<mass note=">"\n      value="0"/>')  # '>' in quotes
    assert codes(text, tmp_path) == [(13, "axis-not-unit")]


def test_comments_blank_lines_and_cdata_between_are_skipped(tmp_path: pathlib.Path) -> None:
    comment = "<!-- kinfk: ignore[mass-not-positive] -->\n\n      <!-- another comment -->\n      <?pi x?>"
    assert codes(robot(mass_comment=comment), tmp_path) == [(15, "axis-not-unit")]
    in_cdata = "<gazebo><![CDATA[ <!-- kinfk: ignore[mass-not-positive] --> ]]></gazebo>"
    assert [c for _, c in codes(robot().replace('<link name="a"/>', f'<link name="a"/>{in_cdata}'), tmp_path)] == [
        "mass-not-positive",
        "axis-not-unit",
    ]


def test_stacked_comments_each_apply(tmp_path: pathlib.Path) -> None:
    comment = "<!-- kinfk: ignore[mass-not-positive] -->\n      <!-- kinfk: ignore[axis-not-unit] -->"
    assert codes(robot(mass_comment=comment), tmp_path) == [(6, "suppression-unused"), (13, "axis-not-unit")]


def test_a_comment_after_an_element_applies_to_the_next_one(tmp_path: pathlib.Path) -> None:
    text = robot().replace('<axis xyz="0 0 2"/>', '<axis xyz="0 0 2"/> <!-- kinfk: ignore[axis-not-unit] -->')
    assert codes(text, tmp_path) == [*BOTH, (12, "suppression-unused")]  # it is about <limit> on line 13


def test_a_comment_before_an_end_tag_silences_nothing(tmp_path: pathlib.Path) -> None:
    text = robot().replace("  </joint>", "    <!-- kinfk: ignore -->\n  </joint>")
    path = tmp_path / "robot.urdf"
    path.write_text(text)
    found = check_file(path)
    assert [(f.location.line, f.code) for f in found] == [*BOTH, (14, "suppression-unused")]
    assert "an end tag follows it" in found[-1].message
    assert found[-1].severity == "info"


def test_an_unused_code_is_named(tmp_path: pathlib.Path) -> None:
    path = tmp_path / "robot.urdf"
    path.write_text(robot(axis_comment="<!-- kinfk: ignore[axis-not-unit, limit-inverted] -->\n    "))
    found = check_file(path)
    assert [(f.location.line, f.code) for f in found] == [(6, "mass-not-positive"), (12, "suppression-unused")]
    assert found[1].message == "<!-- kinfk: ignore[axis-not-unit, limit-inverted] -->: no limit-inverted finding at line 13"


@pytest.mark.parametrize(
    ("comment", "message", "silenced"),
    [
        ("kinfk: ignore[mass-not-positve]", "unknown rule 'mass-not-positve'; did you mean 'mass-not-positive'", False),
        ("kinfk: ignore[mass-not-positive, nope]", "unknown rule 'nope'", True),  # the known code still applies
        ("kinfk: ignore mass-not-positive", "codes go in brackets: kinfk: ignore[mass-not-positive]", False),
        ("kinfk: ignroe[mass-not-positive]", "'ignroe' is not a kinfk directive", False),
        ("kinfk: ignore[mass-not-positive", "no closing ']'", False),
        ("kinfk: ignore[]", "no code between the brackets", False),
    ],
    ids=["misspelt-code", "one-unknown", "no-brackets", "misspelt-directive", "unclosed", "empty"],
)
def test_a_comment_kinfk_cannot_read_is_a_finding(comment: str, message: str, silenced: bool, tmp_path: pathlib.Path) -> None:
    path = tmp_path / "robot.urdf"
    path.write_text(robot(mass_comment=f"<!-- {comment} -->"))
    found = check_file(path)
    (invalid,) = [f for f in found if f.code == "suppression-invalid"]
    assert (invalid.location.line, invalid.severity) == (5, "warning")
    assert message in invalid.message
    assert ("mass-not-positive" not in [f.code for f in found]) == silenced


def test_a_comment_cannot_silence_a_comment_finding(tmp_path: pathlib.Path) -> None:
    comment = "<!-- kinfk: ignore -->\n      <!-- kinfk: ignore[nope] -->"
    found = [c for _, c in codes(robot(mass_comment=comment), tmp_path)]
    assert found == ["suppression-invalid", "axis-not-unit"]  # the bare ignore silenced mass-not-positive, not the comment


def test_a_file_that_is_not_xml_keeps_its_one_finding(tmp_path: pathlib.Path) -> None:
    text = "<!-- kinfk: ignore -->\n<robot name='r'><link name='a'></robot>\n"
    assert [c for _, c in codes(text, tmp_path)] == ["xml-invalid"]


def test_other_comments_mentioning_kinfk_are_not_directives(tmp_path: pathlib.Path) -> None:
    assert codes(robot(mass_comment="<!-- checked with kinfk: see the README -->"), tmp_path) == BOTH


def test_a_merged_finding_is_silenced_at_its_first_line(tmp_path: pathlib.Path) -> None:
    visuals = "".join(f'<visual><geometry><mesh filename="nowhere/m{i}.stl"/></geometry></visual>\n' for i in range(3))
    text = f'<robot name="r">\n<link name="a">\n<!-- kinfk: ignore[mesh-missing] -->\n{visuals}</link>\n</robot>\n'
    path = tmp_path / "robot.urdf"
    path.write_text(text.replace("<!-- kinfk: ignore[mesh-missing] -->\n", ""))
    (merged,) = check_file(path)
    assert merged.code == "mesh-missing" and "2 more like it" in merged.message
    path.write_text(text)
    assert check_file(path) == []


XACRO = """\
<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:macro name="part" params="n">
    <link name="${n}">
      <inertial>
        <!-- kinfk: ignore[mass-not-positive] -->
        <mass value="0"/>
        <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>
      </inertial>
      <collision><geometry><sphere radius="0.1"/></geometry></collision>
    </link>
  </xacro:macro>
  <xacro:part n="a"/>
  <xacro:part n="b"/>
  <joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint>
</robot>
"""


def test_xacro_keeps_a_comment_inside_a_macro_for_every_call(tmp_path: pathlib.Path) -> None:
    path = tmp_path / "robot.urdf.xacro"
    path.write_text(XACRO)
    assert check_file(path) == []
    path.write_text(XACRO.replace("        <!-- kinfk: ignore[mass-not-positive] -->\n", ""))
    # one source line (the <mass> of the macro, line 5 without the comment) made twice: one finding, both calls
    (found,) = check_file(path)
    assert (found.code, found.location.file, found.location.line) == ("mass-not-positive", str(path), 5)
    assert [[(c.macro, c.line, c.args) for c in chain] for chain in found.location.calls] == [
        [("part", 11, "n=a")],
        [("part", 12, "n=b")],
    ]


def test_xacro_a_comment_before_a_macro_call_silences_what_that_call_makes(tmp_path: pathlib.Path) -> None:
    """A comment in the xacro source applies to what that source makes: before a call, to that call's elements."""
    path = tmp_path / "robot.urdf.xacro"
    moved = XACRO.replace("        <!-- kinfk: ignore[mass-not-positive] -->\n", "").replace(
        '  <xacro:part n="a"/>', '  <!-- kinfk: ignore -->\n  <xacro:part n="a"/>'
    )
    path.write_text(moved)
    (found,) = check_file(path)  # the call of line 12 is silenced, the one of line 13 is not
    assert found.code == "mass-not-positive"
    assert [[c.line for c in chain] for chain in found.location.calls] == [[13]]
    path.write_text(moved.replace('  <xacro:part n="b"/>', '  <!-- kinfk: ignore[mass-not-positive] -->\n  <xacro:part n="b"/>'))
    assert check_file(path) == []


def test_the_shipped_robots_have_no_kinfk_comments() -> None:
    assert not [p for p in (REPO / "robots").glob("*.urdf") if b"kinfk:" in p.read_bytes()]


def test_a_long_comment_is_quoted_short(tmp_path: pathlib.Path) -> None:
    path = tmp_path / "robot.urdf"
    path.write_text(robot(mass_comment=f"<!-- kinfk: ignore[{'x' * 5000}] -->"))
    (invalid,) = [f for f in check_file(path) if f.code == "suppression-invalid"]
    assert invalid.message.startswith("<!-- kinfk: ignore[xxx") and "... -->" in invalid.message
    assert len(invalid.message) < 400
