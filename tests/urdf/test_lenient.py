"""Real files as they are found: XML that libxml2 refuses but urdfdom reads, unknown and repeated
elements, portability and noise. Each loads the way pinocchio reads it, with its finding on its line."""

from __future__ import annotations

import pathlib

import numpy as np
import pytest

import kinfk
from kinfk.check import check_file
from kinfk.cli import main

from conftest import ORACLE_TOL, SEED, one_line, pinocchio_poses, run_cli

# A planar 2R arm (l1 = 1.0 m, l2 = 0.5 m to the tool) with no XML declaration and bare links.
PLANAR = """\
<robot name="arm">
  <link name="base"/>
  <link name="link1"/>
  <link name="link2"/>
  <link name="tool"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="1.0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="link2"/>
    <child link="tool"/>
    <origin xyz="0.5 0 0"/>
  </joint>
</robot>
"""


def write(tmp_path: pathlib.Path, text: str | bytes, name: str = "robot.urdf") -> pathlib.Path:
    path = tmp_path / name
    path.write_bytes(text.encode() if isinstance(text, str) else text)
    return path


def assert_poses_equal_pinocchio(path: pathlib.Path, robot: kinfk.Robot) -> None:
    qs = np.random.default_rng(SEED).uniform(-1.0, 1.0, size=(3, robot.dof))
    for q, expected in zip(qs, pinocchio_poses(path, robot.joint_names, robot.link_names, qs), strict=True):
        poses = robot.fk(q)
        for link in robot.link_names:
            np.testing.assert_allclose(poses[link], expected[link], rtol=0, atol=ORACLE_TOL, err_msg=link)


def codes(robot: kinfk.Robot) -> list[tuple[str, int]]:
    return [(f.code, f.location.line) for f in robot.findings]


# --- XML as it is found ---------------------------------------------------------------------------
def test_xml_version_0_0_loads_with_one_warning(tmp_path: pathlib.Path) -> None:
    path = write(tmp_path, '<?xml version="0.0" ?>\n' + PLANAR)
    robot = kinfk.load(path)
    assert codes(robot) == [("xml-declaration", 1)]
    assert 'version="0.0"' in robot.findings[0].message and "1.0" in robot.findings[0].hint
    assert_poses_equal_pinocchio(path, robot)


def test_whitespace_before_the_xml_declaration_loads_and_keeps_line_numbers(tmp_path: pathlib.Path) -> None:
    """PyBullet's data has files that start with a blank line; libxml2 refuses them, urdfdom does not."""
    text = '\n\n  <?xml version="1.0"?>\n' + PLANAR.replace('<axis xyz="0 0 1"/>', '<axis xyz="0 0 1" rpY="1"/>', 1)
    path = write(tmp_path, text)
    robot = kinfk.load(path)
    rpy_line = next(n for n, row in enumerate(text.splitlines(), start=1) if "rpY" in row)
    assert codes(robot) == [("xml-declaration", 3), ("joint-attribute-unknown", rpy_line)]
    assert_poses_equal_pinocchio(path, robot)


def test_undeclared_prefixes_load_as_extensions_one_warning_each(tmp_path: pathlib.Path) -> None:
    text = PLANAR.replace("<robot ", "<robot ", 1)
    text = text.replace('<link name="tool"', '<drake:collision_filter_group name="g"/>\n<link name="tool"', 1)
    text = text.replace('effort="', 'drake:acceleration="5" sim:mu="1" effort="', 1)
    path = write(tmp_path, text)
    robot = kinfk.load(path, strict=True)  # warnings only
    found = {f.message.split("'")[1]: f.location.line for f in robot.findings}
    assert set(found) == {"drake", "sim"} and all(f.code == "xml-namespace-undeclared" for f in robot.findings)
    lines = text.splitlines()
    assert found["drake"] == min(n for n, line in enumerate(lines, start=1) if "drake:" in line)
    assert_poses_equal_pinocchio(path, robot)


def test_an_undeclared_prefix_does_not_hide_a_real_xml_error(tmp_path: pathlib.Path) -> None:
    path = write(tmp_path, '<robot name="r">\n<drake:x/>\n<link name="a">\n</robot>\n')  # <link> never closed
    with pytest.raises(kinfk.URDFSyntaxError) as info:
        kinfk.load(path)
    assert (info.value.line, info.value.findings[0].code) == (4, "xml-invalid")
    assert "column" in str(info.value) and "Namespace" not in str(info.value)


def test_a_doctype_stays_refused_whatever_else_the_file_has(tmp_path: pathlib.Path) -> None:
    path = write(tmp_path, '<?xml version="0.0"?>\n<!DOCTYPE robot>\n<robot name="r"><drake:x/><link name="a"/></robot>')
    assert [(f.code, f.location.line) for f in check_file(path)] == [("xml-doctype", 2)]


@pytest.mark.parametrize("where", ["robot", "link"])
def test_a_default_namespace_is_read_as_plain_urdf(where: str, tmp_path: pathlib.Path) -> None:
    if where == "robot":
        text = PLANAR.replace("<robot ", '<robot xmlns="http://example.com/urdf" ', 1)
    else:
        text = PLANAR.replace('<link name="tool"', '<link xmlns="http://example.com/urdf" name="tool"', 1)
    path = write(tmp_path, text)
    robot = kinfk.load(path)
    assert [f.code for f in robot.findings] == ["xml-namespace-default"]
    assert robot.link_names == kinfk.load_string(PLANAR).link_names
    assert_poses_equal_pinocchio(path, robot)


def test_a_nul_byte_inside_the_robot_is_named_and_one_after_it_is_a_warning(tmp_path: pathlib.Path) -> None:
    """urdfdom reads a file up to its first NUL: one after </robot> (simulator bundles pad files so)
    loads, one inside the document is refused (tests/urdf/test_trailing_nul.py measures both)."""
    text = PLANAR.replace('<link name="tool"/>', '<link name="tool"/>\x00', 1)
    path = write(tmp_path, text.encode())
    with pytest.raises(kinfk.URDFSyntaxError) as info:
        kinfk.load(path)
    ((line, column),) = [(n, row.index("\x00") + 1) for n, row in enumerate(text.splitlines(), 1) if "\x00" in row]
    message = f"{path}:{line}: not well-formed XML: a NUL byte (0x00) at column {column}"
    assert str(info.value) == message + "; remove it; XML text holds no NUL bytes"
    padded = write(tmp_path, PLANAR.encode() + b"\x00")
    (finding,) = kinfk.load(padded).findings
    assert (finding.code, finding.location.line) == ("xml-trailing-nul", PLANAR.count("\n") + 1)


def test_text_that_is_not_xml_names_line_and_column(tmp_path: pathlib.Path) -> None:
    path = write(tmp_path, "robot:\n  name: r\n")
    (finding,) = check_file(path)
    assert (finding.code, finding.location.line) == ("xml-invalid", 1)
    assert finding.message.startswith("not well-formed XML at column 1: ")


# --- never silent ---------------------------------------------------------------------------------
def test_a_misspelt_joint_attribute_is_an_error_on_its_line_and_the_pose_is_urdfdoms(tmp_path: pathlib.Path) -> None:
    text = PLANAR.replace('<origin xyz="1.0 0 0" rpy="0 0 0"/>', '<origin xyz="1.0 0 0" rpY="0 0 1.57"/>', 1)
    assert text != PLANAR
    path = write(tmp_path, text)
    robot = kinfk.load(path)
    (finding,) = robot.findings
    line = next(n for n, row in enumerate(text.splitlines(), start=1) if "rpY" in row)
    assert (finding.code, finding.severity, finding.location.line, finding.location.element) == (
        "joint-attribute-unknown",
        "error",
        line,
        "joint 'elbow'",
    )
    assert "'rpY'" in finding.message and finding.hint == "did you mean 'rpy'?"
    assert_poses_equal_pinocchio(path, robot)  # urdfdom ignores rpY: no rotation, and neither has kinfk


def test_a_second_joint_origin_is_an_error_naming_the_one_used(tmp_path: pathlib.Path) -> None:
    first = '<origin xyz="1.0 0 0" rpy="0 0 0"/>'
    text = PLANAR.replace(first, first + '\n    <origin xyz="0 0 5" rpy="0 0 1.57"/>', 1)
    path = write(tmp_path, text)
    robot = kinfk.load(path)
    (finding,) = robot.findings
    rows = text.splitlines()
    first_line = next(n for n, row in enumerate(rows, start=1) if first in row)
    assert (finding.code, finding.severity, finding.location.line) == ("joint-element-duplicate", "error", first_line + 1)
    assert f"the first (line {first_line}) is used" in finding.message
    np.testing.assert_allclose(robot.joint("elbow").origin[:3, 3], [1.0, 0.0, 0.0])
    assert_poses_equal_pinocchio(path, robot)


def test_a_misspelt_child_element_suggests_the_right_one() -> None:
    text = PLANAR.replace('<axis xyz="0 0 1"/>', '<axsi xyz="0 0 1"/>', 1)
    robot = kinfk.load_string(text)
    (finding,) = robot.findings
    assert (finding.code, finding.hint) == ("joint-element-unknown", "did you mean 'axis'?")


def test_extensions_stay_quiet() -> None:
    extras = (
        '<gazebo reference="tool"><mu1>0.5</mu1></gazebo>\n<transmission name="t"><joint name="x"/></transmission>\n'
        '<ros2_control name="c"/>\n<mujoco><compiler discardvisual="false"/></mujoco>\n'
        '<drake:collision_filter_group name="g" xmlns:drake="http://drake.mit.edu"/>\n'
    )
    text = PLANAR.replace("</robot>", extras + "</robot>").replace(
        '<link name="tool"', '<link name="tool" xmlns:x="urn:x" x:note="1"', 1
    )
    assert kinfk.load_string(text).findings == ()


def test_repeats_of_one_unknown_attribute_are_one_finding() -> None:
    text = PLANAR.replace('rpy="0 0 0"', 'rpy="0 0 0" frame="world"')
    repeats = text.count('frame="world"')
    assert repeats >= 2
    (finding,) = kinfk.load_string(text).findings
    assert f"(and {repeats - 1} more like it, lines " in finding.message


def test_uses_of_one_undefined_material_are_one_finding() -> None:
    visual = '<visual><geometry><sphere radius="0.1"/></geometry><material name="DarkGrey"/></visual>'
    text = PLANAR.replace('<link name="link1"/>', f'<link name="link1">{visual}</link>').replace(
        '<link name="link2"/>', f'<link name="link2">{visual}</link>'
    )
    (finding,) = kinfk.load_string(text).findings
    assert finding.code == "material-undefined" and "'DarkGrey'" in finding.message
    link2_line = next(n for n, row in enumerate(text.splitlines(), start=1) if 'name="link2"' in row)
    assert finding.message.endswith(f"(and 1 more like it, lines {link2_line})")


def test_meshes_of_one_missing_package_are_one_finding(tmp_path: pathlib.Path) -> None:
    visuals = "".join(
        f'<link name="m{i}"><visual><geometry><mesh filename="package://kinfk_absent_pkg/m{i}.stl"/></geometry></visual></link>\n'
        for i in range(5)
    )
    joints = "".join(f'<joint name="f{i}" type="fixed"><parent link="base"/><child link="m{i}"/></joint>\n' for i in range(5))
    path = write(tmp_path, PLANAR.replace("</robot>", visuals + joints + "</robot>"))
    (finding,) = check_file(path)
    assert finding.code == "package-unresolved" and "(and 4 more like it, lines " in finding.message


# --- less noise -----------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("xyz", "warned"),
    [("0.707107 0.707107 0", None), ("0 0.6 0.8", None), ("0 0 1.0000000000000002", None), ("0 0 1.000001", "1.000001")],
)
def test_an_axis_is_unit_within_the_digits_it_is_written_with(xyz: str, warned: str | None) -> None:
    robot = kinfk.load_string(PLANAR.replace('<axis xyz="0 0 1"/>', f'<axis xyz="{xyz}"/>', 1))
    found = [f.message for f in robot.findings if f.code == "axis-not-unit"]
    assert found == ([] if warned is None else [f"axis [{xyz}] has length {warned}"])


def test_a_massless_frame_link_is_not_reported_but_a_massless_body_is() -> None:
    inertial = '<inertial><mass value="0"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>'
    frame = PLANAR.replace('<link name="tool"/>', f'<link name="tool">{inertial}</link>')
    assert frame != PLANAR
    assert kinfk.load_string(frame).findings == ()
    shape = '<geometry><sphere radius="0.1"/></geometry>'
    body = frame.replace(inertial, inertial + f"<collision>{shape}</collision>")
    assert [f.code for f in kinfk.load_string(body).findings] == ["mass-not-positive"]
    marker = frame.replace(inertial, inertial + f"<visual>{shape}</visual>")  # shown, not colliding
    assert [f.code for f in kinfk.load_string(marker).findings] == ["mass-zero-visual"]


def test_placeholder_shapes_are_warnings_not_errors() -> None:
    text = PLANAR.replace(
        '<link name="tool"/>',
        '<link name="tool"><visual><geometry><box size="0 0 0"/></geometry></visual>'
        '<collision><geometry><sphere radius="0"/></geometry></collision></link>',
    )
    robot = kinfk.load_string(text, strict=True)
    assert [(f.code, f.severity) for f in robot.findings] == [("geometry-zero", "warning")] * 2


# --- the subcommands say once what the file has -------------------------------------------------
def test_pose_on_a_file_with_errors_that_do_not_block_says_so_once(tmp_path: pathlib.Path) -> None:
    text = PLANAR.replace('<link name="tool"/>', '<link name="tool"><inertial><mass value="-1"/></inertial></link>')
    path = write(tmp_path, text)
    result = run_cli("pose", str(path), "-q", "shoulder=0", "-q", "elbow=0")
    assert result.returncode == 0 and "tool" in result.stdout
    assert one_line(result.stderr)
    assert result.stderr.startswith(f"kinfk: {path}:") and " error mass-negative link 'tool'" in result.stderr
    assert result.stderr.endswith(f"(the first of 2 errors; none blocks posing; kinfk check {path} lists them)\n")
    check = run_cli("check", str(path))
    assert check.returncode == 1
    assert {line.split()[2] for line in check.stdout.splitlines()[:-1]} == {"mass-negative", "inertia-missing"}


def test_a_blocking_error_still_stops_every_subcommand(tmp_path: pathlib.Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = write(tmp_path, PLANAR.replace('<axis xyz="0 0 1"/>', '<axis xyz="0 0 0"/>', 1))
    for command in (["pose", str(path)], ["tree", str(path)], ["info", str(path)], ["chain", str(path), "--to", "tool"]):
        assert main(command) == 1
        err = capsys.readouterr().err
        assert one_line(err) and "axis-zero" not in err and "has zero length" in err


# --- xacro in a .urdf -----------------------------------------------------------------------------
def test_xacro_in_a_urdf_file_says_kinfk_expands_it_and_xacro_flag_does(tmp_path: pathlib.Path) -> None:
    text = PLANAR.replace("<robot ", '<robot xmlns:xacro="http://www.ros.org/wiki/xacro" ', 1).replace(
        '<origin xyz="1.0 0 0" rpy="0 0 0"/>', '<xacro:property name="l1" value="1.0"/><origin xyz="${l1} 0 0" rpy="0 0 0"/>', 1
    )
    path = write(tmp_path, text)
    found = check_file(path)
    assert {f.code for f in found} == {"xacro-unexpanded"}
    assert all("--xacro" in f.hint and ".urdf.xacro" in f.hint for f in found)
    assert check_file(path, xacro=True) == []
    expanded = kinfk.load(path, xacro=True)
    np.testing.assert_allclose(expanded.pose("tool", [0.0, 0.0])[:3, 3], [1.5, 0.0, 0.0], atol=1e-15)  # l1 + l2
    result = run_cli("pose", str(path), "--xacro", "-q", "shoulder=0", "-q", "elbow=0")
    assert result.returncode == 0 and "1.500000" in result.stdout


@pytest.mark.parametrize(
    "marked",
    [
        '<x:link xmlns:x="urn:xacro"/>',  # a xacro element under any prefix
        '<link xmlns\t="urn:xacro"/>',  # or in a default namespace
        '<link name="&#36;{a}"/>',  # a character reference makes the mark
        '<foo><![CDATA[<!--]]></foo><link name="${a}"/><!-- -->',  # "<!--" inside CDATA is no comment
        '<?pi <!-- ?><link name="${a}"/><!-- -->',  # nor inside a processing instruction
    ],
)
def test_xacro_marks_in_comments_are_quiet_but_cannot_hide_one_outside(marked: str) -> None:
    """Generated URDFs keep xacro's ${...} in comments: those spare the scan, nothing else does."""
    commented = PLANAR.replace("<robot ", "<!-- ${pi} $(arg x) xacro:macro --><robot ", 1)
    assert kinfk.load_string(commented).findings == kinfk.load_string(PLANAR).findings
    with pytest.raises(kinfk.InvalidRobotError) as info:
        kinfk.load_string(commented.replace("</robot>", marked + "</robot>"))
    assert "xacro-unexpanded" in {f.code for f in info.value.findings}


# --- bounded work on hostile text -----------------------------------------------------------------
def test_a_30000_digit_number_is_refused_at_once() -> None:
    """The number grammar is unambiguous: '111...1x' cannot backtrack quadratically (the old time: docs/performance.md)."""
    text = PLANAR.replace('<origin xyz="1.0 0 0" rpy="0 0 0"/>', f'<origin xyz="{"1" * 30_000}x 0 0"/>', 1)
    with pytest.raises(kinfk.InvalidRobotError) as info:
        kinfk.load_string(text)
    assert [f.code for f in info.value.findings] == ["number-too-long"]
    assert len(str(info.value)) < 500  # the attribute is not echoed whole


def test_the_number_grammar_is_linear_in_the_text() -> None:
    from kinfk.urdf.safexml import NUMBERS

    assert NUMBERS.fullmatch("1" * 300_000 + "x 0 0") is None  # returns at once (was quadratic)
    assert NUMBERS.fullmatch(" 1.5 -2 .5 3. 1e-3 +4E+2 inf -nan ")


def test_a_newline_in_a_name_cannot_forge_a_finding_line(tmp_path: pathlib.Path) -> None:
    forged = "a&#10;robot.urdf:1: error fake-rule nothing"
    path = write(
        tmp_path, PLANAR.replace('<link name="tool"/>', f'<link name="tool"/><link name="{forged}"/><link name="{forged}"/>')
    )
    result = run_cli("check", str(path))
    assert result.returncode == 1
    lines = result.stdout.splitlines()
    assert len(lines) == 2 and "fake-rule" not in lines[0].split(": error ")[1].split()[0]  # one finding, escaped
    assert "\\n" in lines[0]


@pytest.mark.parametrize("kind", ["fifo", "device"])
def test_only_regular_files_are_read(kind: str, tmp_path: pathlib.Path) -> None:
    import os

    path = tmp_path / "robot.urdf"
    if kind == "fifo":
        os.mkfifo(path)  # opening it for reading would wait for a writer forever
    else:
        path.symlink_to("/dev/zero")  # reading it would never end
    result = run_cli("check", str(path))
    assert result.returncode == 2
    assert f"{path}: error file-unreadable is not a regular file" in result.stdout
    with pytest.raises(kinfk.InputFileError, match="not a regular file"):
        kinfk.load(path)
