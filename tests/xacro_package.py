"""A small xacro package of issue 26's shape, for the tests of findings at their xacro source:
``pkg/urdf/robot.urdf.xacro`` includes ``$(find pkg)/urdf/parts.xacro``, whose macro ``seg`` (with
a misspelt ``rpY``, an expression-valued attribute on a line of its own and a suppressed
``<mass>``) it calls twice; ``pair`` calls ``seg`` twice more. Lines are found by their markers."""

from __future__ import annotations

import pathlib

PARTS = """\
<?xml version="1.0"?>
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:macro name="seg" params="n parent">
    <link name="l${n}">
      <inertial>
        <!-- kinfk: ignore[mass-not-positive] -->
        <mass value="${n - n}"/>
        <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>
      </inertial>
      <collision><geometry><sphere radius="0.1"/></geometry></collision>
    </link>
    <joint name="j${n}" type="revolute">
      <parent link="${parent}"/>
      <child link="l${n}"/>
      <origin xyz="0 0 0.1" rpY="0 0 0"/> <!-- TYPO -->
      <axis xyz="0 0 1"/>
      <limit effort="${-n}"
             lower="-1" upper="1" velocity="1"/>
    </joint>
  </xacro:macro>
  <xacro:macro name="pair" params="a b">
    <xacro:seg n="${a}" parent="l${a - 1}"/> <!-- INNER -->
    <xacro:seg n="${b}" parent="l${a}"/>
  </xacro:macro>
</robot>
"""

TOP = """\
<?xml version="1.0"?>
<robot name="arm" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:include filename="$(find pkg)/urdf/parts.xacro"/>
  <link name="l0"/>
  <xacro:seg n="1" parent="l0"/> <!-- CALL1 -->
  <xacro:seg n="2" parent="l1"/> <!-- CALL2 -->
</robot>
"""


def line_of(text: str, marker: str) -> int:
    """The 1-based line of ``text`` holding ``marker`` (exactly one)."""
    (line,) = [i for i, row in enumerate(text.splitlines(), 1) if marker in row]
    return line


def write(folder: pathlib.Path) -> None:
    """The package in ``folder`` (files are named relative to it: run from there)."""
    (folder / "pkg" / "urdf").mkdir(parents=True)
    (folder / "pkg" / "package.xml").write_text("<package><name>pkg</name></package>\n")
    (folder / "pkg" / "urdf" / "parts.xacro").write_text(PARTS)
    (folder / "pkg" / "urdf" / "robot.urdf.xacro").write_text(TOP)


PARTS_FILE = "pkg/urdf/parts.xacro"
TOP_FILE = "pkg/urdf/robot.urdf.xacro"
