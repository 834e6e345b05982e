"""kinfk/urdf/xacro/reads.py: the files a xacro expansion read, sandboxed or trusted."""

from __future__ import annotations

from pathlib import Path

import pytest

import kinfk
from kinfk.urdf.xacro import reads as xacro_reads
from kinfk.urdf.xacro.reads import recording

from conftest import REPO

ARM_DIR = REPO / "tests" / "xacro" / "kinfk_arm_description" / "urdf"
ARM = ARM_DIR / "arm.urdf.xacro"
XACRO_NS = 'xmlns:xacro="http://www.ros.org/wiki/xacro"'


@pytest.mark.parametrize("trust", [False, True], ids=["sandboxed", "trusted"])
def test_the_file_and_its_includes_are_recorded(trust: bool) -> None:
    with recording() as read:
        kinfk.load(ARM, trust_xacro=trust)
    assert read == [ARM, ARM_DIR / "materials.xacro"]


def test_nothing_is_recorded_outside_a_recording() -> None:
    import xacro

    assert xacro_reads.noting(xacro) == {}  # the expansion runs unpatched
    with recording() as read:
        pass
    kinfk.load(ARM)
    assert read == []


def test_nested_recordings_each_see_the_reads_inside_them() -> None:
    with recording() as outer:
        kinfk.load(REPO / "robots" / "ur5.urdf")  # not xacro: nothing read through xacro
        with recording() as inner:
            kinfk.load(ARM)
    assert inner == [ARM, ARM_DIR / "materials.xacro"] == outer


def test_a_glob_include_records_the_folder_it_searched(tmp_path: Path) -> None:
    (tmp_path / "parts").mkdir()
    (tmp_path / "parts" / "a.xacro").write_text(f'<robot {XACRO_NS}><link name="a"/></robot>')
    top = tmp_path / "r.urdf.xacro"
    top.write_text(f'<robot name="r" {XACRO_NS}><xacro:include filename="parts/*.xacro"/></robot>')
    with recording() as read:
        kinfk.load(top)
    assert read == [top, tmp_path / "parts", tmp_path / "parts" / "a.xacro"]


def test_a_refused_file_is_not_recorded(tmp_path: Path) -> None:
    outside = tmp_path / "secret.xacro"
    outside.write_text(f"<robot {XACRO_NS}/>")
    top = tmp_path / "robot" / "r.urdf.xacro"
    top.parent.mkdir()
    top.write_text(f'<robot name="r" {XACRO_NS}><xacro:include filename="{outside}"/><link name="a"/></robot>')
    with recording() as read, pytest.raises(kinfk.URDFSyntaxError, match="refused"):
        kinfk.load(top)
    assert read == [top]
