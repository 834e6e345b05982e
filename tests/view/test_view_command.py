"""The page's Command box runs as printed and gives the page's pose, for URDF and xacro robots.

Each case writes its robot (a URDF, or a xacro file with arguments and an included package), runs
``kinfk view ... --html`` from the robot's folder, opens the page in headless Chromium, and runs the
box's text in a real shell (``kinfk`` there is ``python -m kinfk``), from the same folder. Its output
must be the page's readout, number for number within the 6 decimals' rounding, and the ``-q`` values
it gives must pose the chain as the page has it within 1e-6 (the link matrices the page holds).
"""

from __future__ import annotations

import shlex
import subprocess
import sys
import unicodedata
from pathlib import Path

import numpy as np
import pytest
from browser import kinfk_poses, move_sliders, slider_units, wait_kinfk
from playwright.sync_api import Page

import kinfk
from kinfk.cli import main
from kinfk.cli.options.joint_values import parse_joint_values

from conftest import PRINT_TOL, ROBOTS, SEED, write

POSE_TOL = 1e-6  # the bound: the command's pose against the page's
READOUT_TOL = PRINT_TOL + 1e-9  # two 6-decimal roundings of values 1e-9 apart differ by one last digit at most

PARTS = """<?xml version="1.0"?>
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:macro name="segment" params="name parent length">
    <link name="${name}"><visual><geometry><box size="0.02 0.02 ${length}"/></geometry></visual></link>
    <joint name="${name}_joint" type="revolute"><parent link="${parent}"/><child link="${name}"/>
      <origin xyz="0 0 ${length}" rpy="0 0.3 0"/><axis xyz="0 1 0"/>
      <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  </xacro:macro>
</robot>
"""
ARM_XACRO = """<?xml version="1.0"?>
<robot name="$(arg robot_name)" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:arg name="robot_name" default="arm"/>
  <xacro:arg name="reach" default="0.5"/>
  <xacro:include filename="$(find arm_parts)/urdf/parts.xacro"/>
  <link name="$(arg robot_name)_base_link"/>
  <xacro:segment name="$(arg robot_name)_shoulder" parent="$(arg robot_name)_base_link" length="0.05"/>
  <xacro:segment name="$(arg robot_name)_upper_arm" parent="$(arg robot_name)_shoulder" length="$(arg reach)"/>
  <xacro:segment name="$(arg robot_name)_forearm" parent="$(arg robot_name)_upper_arm" length="0.1"/>
</robot>
"""
# Names a file may choose: a space, a quote, backticks, a ; and a $, and, as character references, a newline and
# an RTL override (which would reorder the pasted line on screen).
ODD = ["a b", "it's", "`touch pwned`", "x;$HOME", "line&#10;break", "rtl&#x202e;gnp"]


def odd_urdf() -> str:
    links = "".join(f'<link name="{name}"/>' for name in ODD)
    joints, parent = [], "base"
    for k, name in enumerate(ODD):
        kind = "prismatic" if k % 2 else "revolute"
        joints.append(
            f'<joint name="{name} j" type="{kind}"><parent link="{parent}"/><child link="{name}"/>'
            f'<origin xyz="0.1 0 0.05" rpy="0.2 0 0"/><axis xyz="0 0 1"/>'
            f'<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
        )
        parent = name
    return f'<robot name="odd"><link name="base"/>{links}{"".join(joints)}</robot>'


def shell_run(text: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    """``text`` run by a shell in ``cwd`` with ``kinfk`` meaning this Python's ``-m kinfk``: POSIX
    sh, or bash for a line with ANSI-C ``$'...'`` words (dash, Debian's sh, has none)."""
    shell = "bash" if "$'" in text else "sh"
    script = f'kinfk() {{ {shlex.quote(sys.executable)} -m kinfk "$@"; }}\n{text}\n'
    return subprocess.run([shell, "-c", script], capture_output=True, text=True, cwd=cwd, timeout=120)


def numbers(text: str) -> list[float]:
    return [float(word) for line in text.splitlines()[1:] for word in line.split()[1:]]


def check_command(page: Page, robot: kinfk.Robot, folder: Path) -> str:
    """Run the Command box's text as printed; compare with the page. Returns the text."""
    text = page.get_by_label("kinfk pose command line").input_value()
    unsafe = [c for c in text if unicodedata.category(c) in ("Cc", "Cf", "Cs", "Zl", "Zp")]
    assert not unsafe, f"raw control or format characters {unsafe} in {text!r}"
    assert "#expanded" not in text
    done = shell_run(text, folder)
    assert done.returncode == 0, (text, done.stderr)
    readout = page.locator("#kinfk-pose").inner_text()
    assert done.stdout.splitlines()[0] == readout.splitlines()[0]
    np.testing.assert_allclose(numbers(done.stdout), numbers(readout), rtol=0, atol=READOUT_TOL)
    if "$'" not in text:  # (shlex has no $'...': those names are checked by the run alone)
        words = shlex.split(text)
        items = [words[k + 1] for k, word in enumerate(words) if word == "-q"]
        items += [word.removeprefix("-q=") for word in words if word.startswith("-q=")]
        given = parse_joint_values(robot, items, all_degrees=False)
        q = np.array([given[name] for name in robot.joint_names])
        expected, held = robot.fk(q), kinfk_poses(page)
        errors = {link: float(np.abs(held[link] - expected[link]).max()) for link in robot.link_names}
        assert max(errors.values()) <= POSE_TOL, errors
    return text


def open_view(page: Page, folder: Path, *args: str) -> None:
    out = folder / "page.html"
    assert main(["view", *args, "--html", str(out)]) == 0
    page.goto(out.as_uri())


def slide(page: Page, robot: kinfk.Robot, rng: np.random.Generator) -> None:
    lower, upper = robot.limits
    q = rng.uniform(np.maximum(lower, -np.pi), np.minimum(upper, np.pi))
    move_sliders(page, {n: slider_units(robot.joint(n).type, v) for n, v in zip(robot.joint_names, q, strict=True)})


def test_a_xacro_robot_names_its_file_and_arguments(page: Page, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    write(tmp_path / "pkgs/arm_parts/package.xml", "<package><name>arm_parts</name></package>")
    write(tmp_path / "pkgs/arm_parts/urdf/parts.xacro", PARTS)
    write(tmp_path / "arm.urdf.xacro", ARM_XACRO)
    monkeypatch.chdir(tmp_path)  # the names as a user types them, relative to where they run
    read = ["arm.urdf.xacro", "robot_name:=px100", "reach:=0.25", "--package-dir", "pkgs"]
    open_view(page, tmp_path, *read, "-q", "px100_shoulder_joint=-30deg", "-q", "px100_upper_arm_joint=0.5")
    robot = kinfk.load("arm.urdf.xacro", xacro_args={"robot_name": "px100", "reach": "0.25"}, package_dirs=["pkgs"])
    wait_kinfk(page, robot.model)
    page.get_by_label("link", exact=True).select_option("px100_forearm")
    text = check_command(page, robot, tmp_path)
    assert text.startswith("kinfk pose arm.urdf.xacro robot_name:=px100 reach:=0.25 --package-dir "), text
    assert "pkgs --link px100_forearm -q" in text, text
    assert "-q px100_shoulder_joint=-30deg" in text and "px100_upper_arm_joint=28.6478898deg" in text, text
    slide(page, robot, np.random.default_rng(SEED))
    check_command(page, robot, tmp_path)


@pytest.mark.parametrize("name", ["ur5", "gripper"])
def test_a_urdf_robot_runs_as_printed(page: Page, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, name: str) -> None:
    monkeypatch.chdir(ROBOTS.parent)
    file = f"robots/{name}.urdf"
    robot = kinfk.load(file)
    first = robot.joint_names[0]
    value = "-30deg" if robot.joint(first).type != "prismatic" else "0.031"
    open_view(page, tmp_path, file, "-q", f"{first}={value}")
    wait_kinfk(page, robot.model)
    text = check_command(page, robot, ROBOTS.parent)
    assert f"-q {first}={value}" in text and f" {file} --link " in text, text
    rng = np.random.default_rng(SEED + 1)
    for link in (robot.link_names[-1], robot.link_names[len(robot.link_names) // 2]):
        slide(page, robot, rng)
        page.get_by_label("link", exact=True).select_option(link)
        check_command(page, robot, ROBOTS.parent)


def test_odd_names_are_quoted_and_run(page: Page, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    write(tmp_path / "odd dir" / "it's odd.urdf", odd_urdf())
    monkeypatch.chdir(tmp_path)
    open_view(page, tmp_path, "odd dir/it's odd.urdf")
    robot = kinfk.load("odd dir/it's odd.urdf")
    wait_kinfk(page, robot.model)
    slide(page, robot, np.random.default_rng(SEED + 2))
    for link in robot.link_names:
        page.get_by_label("link", exact=True).select_option(link)
        check_command(page, robot, tmp_path)
    assert not (tmp_path / "pwned").exists()


@pytest.mark.parametrize("text", ["plain", "a b", "it's", "-x", "new\nline", "\x1b[31m", "\u202egnp", "caf\xe9", "\udcff", "\\'"])
def test_shell_words_give_the_text_back(text: str) -> None:
    from kinfk.view import command

    word = command.shell_word(text)
    assert word.isprintable() and (word.isascii() or text == "caf\xe9"), word  # a printable letter stays
    done = subprocess.run(["bash", "-c", f"printf %s {word}"], capture_output=True, timeout=30)
    assert done.stdout == text.encode("utf-8", "surrogateescape")
