"""A xacro file's findings at the source line that wrote them (issue 26 item 1): the top file, an
included file, a macro body; with the macro calls that instantiated it; one finding for one source
line made by several calls. Expected lines are found in the text written here, by its markers,
not by kinfk."""

from __future__ import annotations

import pathlib

import pytest
from xacro_package import PARTS, PARTS_FILE, TOP, TOP_FILE, line_of, write

import kinfk
from kinfk.check import check_file
from kinfk.errors import InvalidRobotError
from kinfk.urdf.read_options import ReadOptions
from kinfk.urdf.reader import read_robot_file


@pytest.fixture
def package(tmp_path: pathlib.Path, monkeypatch: pytest.MonkeyPatch) -> pathlib.Path:
    write(tmp_path)
    monkeypatch.chdir(tmp_path)
    return pathlib.Path(TOP_FILE)


def calls(f: kinfk.Finding) -> list[list[tuple[str, str, int, str]]]:
    return [[(c.macro, c.file, c.line, c.args) for c in chain] for chain in f.location.calls]


def test_a_defect_in_a_macro_of_an_included_file_is_at_its_line_with_both_calls(package: pathlib.Path) -> None:
    (typo,) = [f for f in check_file(package) if f.code == "joint-attribute-unknown"]
    assert (typo.location.file, typo.location.line) == (PARTS_FILE, line_of(PARTS, "TYPO"))
    assert calls(typo) == [
        [("seg", TOP_FILE, line_of(TOP, "CALL1"), "n=1, parent=l0")],
        [("seg", TOP_FILE, line_of(TOP, "CALL2"), "n=2, parent=l1")],
    ]
    assert "more like it" not in typo.message  # the second call is a call site, not a repeat
    expanded = read_robot_file(package).data
    assert "rpY" in expanded.decode().splitlines()[typo.location.expanded - 1]


def test_robot_findings_carry_the_same_locations(package: pathlib.Path) -> None:
    robot = kinfk.load(package)
    checked = {(f.code, f.location) for f in check_file(package, inline=False)}
    assert {(f.code, f.location) for f in robot.findings} <= checked
    (typo,) = [f for f in robot.findings if f.code == "joint-attribute-unknown"]
    assert (typo.location.file, typo.location.line, len(typo.location.calls)) == (PARTS_FILE, line_of(PARTS, "TYPO"), 2)


def test_an_attribute_on_a_line_of_its_own_is_at_that_line(package: pathlib.Path) -> None:
    """effort="${-n}" is on the line before the ``>`` of its <limit>: the finding about it is there."""
    (effort,) = [f for f in check_file(package) if "effort" in f.message]
    assert (effort.location.file, effort.location.line) == (PARTS_FILE, line_of(PARTS, 'effort="${-n}"'))
    assert len(effort.location.calls) == 2


def test_the_comment_in_the_macro_file_silences_what_every_call_makes(package: pathlib.Path) -> None:
    assert "mass-not-positive" not in [f.code for f in check_file(package)]
    (mass,) = [f for f in check_file(package, inline=False) if f.code == "mass-not-positive"]
    assert (mass.location.file, mass.location.line) == (PARTS_FILE, line_of(PARTS, "<mass "))


def test_nested_calls_are_a_chain_outermost_first(package: pathlib.Path) -> None:
    package.write_text(
        TOP.replace('  <xacro:seg n="2" parent="l1"/> <!-- CALL2 -->\n', '  <xacro:pair a="2" b="3"/> <!-- PAIR -->\n')
    )
    top = package.read_text()
    (typo,) = [f for f in check_file(package) if f.code == "joint-attribute-unknown"]
    assert (typo.location.file, typo.location.line) == (PARTS_FILE, line_of(PARTS, "TYPO"))
    pair = ("pair", TOP_FILE, line_of(top, "PAIR"), "a=2, b=3")
    inner = line_of(PARTS, "INNER")
    assert calls(typo) == [
        [("seg", TOP_FILE, line_of(top, "CALL1"), "n=1, parent=l0")],
        [pair, ("seg", PARTS_FILE, inner, "n=${a}, parent=l${a - 1}")],
        [pair, ("seg", PARTS_FILE, inner + 1, "n=${b}, parent=l${a}")],
    ]
    assert f"; xacro:seg at pkg/urdf/parts.xacro:{inner}, n=${{a}}, parent=l${{a - 1}} < xacro:pair at" in str(typo)


def test_one_cause_on_two_source_lines_names_the_other_line(package: pathlib.Path) -> None:
    """The same unknown attribute written twice in the top file: one finding (the reader merges one
    cause), whose "more like it" names the other source line."""
    extra = '  <link name="x"><visual><origin rpY="0 0 0"/><geometry><box size="1 1 1"/></geometry></visual></link> <!-- LX -->\n'
    extra += (
        '  <link name="y"><visual><origin rpY="0 0 0"/><geometry><box size="1 1 1"/></geometry></visual></link> <!-- LY -->\n'
    )
    package.write_text(TOP.replace("</robot>", extra + "</robot>"))
    top = package.read_text()
    (found,) = [f for f in check_file(package) if f.code == "attribute-unknown"]
    lines = {line_of(top, "LX"), line_of(top, "LY")}
    assert (found.location.file, found.location.calls) == (TOP_FILE, ()) and found.location.line in lines
    (other,) = lines - {found.location.line}
    assert found.message.endswith(f"(and 1 more like it, lines {other})")


def test_trusted_expansion_is_located_too(package: pathlib.Path) -> None:
    (typo,) = [f for f in check_file(package, trust_xacro=True) if f.code == "joint-attribute-unknown"]
    assert (typo.location.file, typo.location.line, len(typo.location.calls)) == (PARTS_FILE, line_of(PARTS, "TYPO"), 2)


def test_a_refused_robot_names_the_source(package: pathlib.Path) -> None:
    package.write_text(TOP.replace('parent="l0"', 'parent="nowhere"'))
    with pytest.raises(InvalidRobotError) as caught:
        kinfk.load(package, strict=True)
    assert all("#expanded" not in str(f) for f in caught.value.findings)


def test_a_file_cannot_write_its_own_location(package: pathlib.Path) -> None:
    """Nothing in the document carries a location: attributes or comments that look like one are data."""
    forged = PARTS.replace(
        'rpY="0 0 0"/>', 'rpY="0 0 0" xacro:line="1" xacro:file="robot.urdf.xacro"/> <!-- robot.urdf.xacro:1 -->'
    )
    (package.parent / "parts.xacro").write_text(forged)
    (typo,) = [f for f in check_file(package) if f.code == "joint-attribute-unknown"]
    assert (typo.location.file, typo.location.line) == (PARTS_FILE, line_of(forged, "TYPO"))


def test_a_urdf_file_is_unchanged(tmp_path: pathlib.Path) -> None:
    path = tmp_path / "r.urdf"
    path.write_text(
        '<robot name="r">\n  <link name="a"><visual><origin rpY="0 0 0"/><geometry><box size="1 1 1"/></geometry></visual></link>\n</robot>\n'
    )
    (found,) = check_file(path)
    assert (found.location.file, found.location.line, found.location.calls, found.location.expanded) == (str(path), 2, (), 0)


def test_xacro_from_data_is_located_in_its_name(package: pathlib.Path) -> None:
    data = package.read_bytes()
    text = read_robot_file(package, ReadOptions(), data=data)
    analysis = kinfk.urdf.analyse(text.data, text.label, text.sources)
    (typo,) = [f for f in analysis.findings if f.code == "joint-attribute-unknown"]
    assert (typo.location.file, typo.location.line) == (PARTS_FILE, line_of(PARTS, "TYPO"))


def test_a_comment_in_a_macro_no_call_makes_is_not_unused(package: pathlib.Path) -> None:
    """A macro file serves many robots: a comment in a macro this one does not call is not stale here."""
    unused = '  <xacro:macro name="spare">\n    <!-- kinfk: ignore[mass-not-positive] -->\n    <link name="spare"/> <!-- SPARE -->\n  </xacro:macro>\n'
    parts = package.parent / "parts.xacro"
    parts.write_text(PARTS.replace("</robot>", unused + "</robot>"))
    assert "suppression-unused" not in [f.code for f in check_file(package)]
    package.write_text(TOP.replace("</robot>", "  <xacro:spare/>\n</robot>"))
    (idle,) = [f for f in check_file(package) if f.code == "suppression-unused"]
    assert (idle.location.file, idle.location.line) == (PARTS_FILE, line_of(parts.read_text(), "SPARE") - 1)
