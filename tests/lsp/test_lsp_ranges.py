"""kinfk.lsp.ranges on text an editor may hold: start tags outside comments, CDATA and processing
instructions, a broken tag never swallowing the next, an unterminated comment hiding the rest,
positions in UTF-16 units; and hostile texts read in linear time (a generous bound against a
hang, not a timing assertion)."""

from __future__ import annotations

import pathlib
import subprocess
import sys

import pytest

from kinfk.lsp.ranges import Text

HANG_S = 120.0


def utf16(text: str) -> int:
    return len(text.encode("utf-16-le")) // 2


def names(text: str) -> list[str]:
    return [tag.name for tag in Text(text).tags]


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ('<robot><!-- <link name="x"> --><link name="y"/></robot>', ["robot", "link"]),
        ('<robot><![CDATA[ <link name="x"> ]]><?pi <joint> ?><link/>', ["robot", "link"]),
        ('<robot><link name="a"/><!-- unterminated <joint name="j">', ["robot", "link"]),
        ("<robot><a x=\"1<b y='2'/></robot>", ["robot", "b"]),  # a '<' ends the broken tag a
        ("<origin rpy=\"0 0 1\" xyz='1 > 0'/>", ["origin"]),  # quotes may hold '>'
        ("<!DOCTYPE r [ <!ENTITY e 'x'> ]><r/>", ["r"]),
    ],
)
def test_start_tags(text: str, expected: list[str]) -> None:
    assert names(text) == expected


def test_attributes_start_after_a_blank() -> None:
    text = Text("<origin xyz=\"0 0 1\" rpY='0 0 2'/>")
    [tag] = text.tags
    found = [(a.name, a.value, text.text[a.span.start : a.span.end]) for a in text.attributes(tag)]
    assert found == [("xyz", "0 0 1", 'xyz="0 0 1"'), ("rpY", "0 0 2", "rpY='0 0 2'")]
    [broken] = Text('<originxyz="1"/>').tags  # no blank: no attribute (the tag's name is originxyz="1")
    assert Text('<originxyz="1"/>').attributes(broken) == []


def test_positions_in_utf16_units() -> None:
    text = Text('a\n<l name="\U0001f600" x="1"/>\n', utf16)
    at = text.text.index('x="1"')
    assert text.position(at) == (1, at - 2 + 1)  # line 1 starts at 2; the emoji is one character, two units
    assert text.offset(*text.position(at)) == at
    assert Text("abc\n", utf16).units is None  # all in the Basic Multilingual Plane: characters are units


@pytest.mark.parametrize(
    "text",
    [
        '"<a" * 1_000_000',
        '"<!--" * 1_000_000',
        """'<a x="' * 1_000_000""",
        '"<a " + "x" * 2_000_000 + ">"',
        '"<a " + "x=" * 1_000_000',
        '"<?" * 1_000_000 + "<![CDATA[" * 100_000',
    ],
    ids=["opens", "comments", "quotes", "long-name", "equals", "pis"],
)
def test_hostile_text_is_read_in_linear_time(text: str) -> None:
    """Each a few MB: linear is well under a second, quadratic hours (a child process, killed at
    the bound)."""
    program = (
        "from kinfk.lsp.ranges import Text\n"
        f"read = Text({text}, lambda s: len(s.encode('utf-16-le')) // 2)\n"
        "print(sum(len(read.attributes(tag)) for tag in read.tags))\n"
    )
    done = subprocess.run([sys.executable, "-c", program], capture_output=True, text=True, timeout=HANG_S)
    assert done.returncode == 0 and int(done.stdout) >= 0, done.stderr


def test_go_to_definition_reads_no_include_outside_the_robot_s_folders(tmp_path: pathlib.Path) -> None:
    """As a sandboxed expansion reads them: an include below the buffer's tree is followed, one
    outside it (``../..``, an absolute path, a hidden folder inside) is not read at all."""
    from kinfk.lsp.definition import definition

    (tmp_path / "robot" / ".git").mkdir(parents=True)
    macro = '<robot xmlns:xacro="http://www.ros.org/wiki/xacro"><xacro:macro name="m" params=""/></robot>\n'
    for place in ("robot/urdf/inside.xacro", "outside/secret.xacro", "robot/.hidden/secret.xacro"):
        (tmp_path / place).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / place).write_text(macro)
    top = tmp_path / "robot" / "urdf" / "top.urdf.xacro"
    for include, found in [
        ("inside.xacro", True),
        ("../../outside/secret.xacro", False),
        (str(tmp_path / "outside" / "secret.xacro"), False),
        ("../.hidden/secret.xacro", False),
    ]:
        text = Text(f'<robot xmlns:xacro="http://www.ros.org/wiki/xacro"><xacro:include filename="{include}"/><xacro:m/></robot>')
        target = definition(text, str(top), text.text.index("<xacro:m/>") + 2)
        assert (target is not None) == found, include
        if target is not None:
            assert target.path.endswith("inside.xacro")
