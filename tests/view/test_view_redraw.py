"""Viewer.set_robot sends again only what changed (a URDF edit must not resend every mesh, so
--watch redraws a Panda quickly), and deletes what the new robot no longer has."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
import trimesh

import kinfk
from kinfk.view import Viewer

URDF = """<robot name="r">
  <link name="base"><visual><geometry><mesh filename="part.stl"/></geometry></visual></link>
  <link name="arm"><visual><geometry><mesh filename="part.stl" scale="1 1 2"/></geometry></visual>
    <visual><origin xyz="0 0 {z}"/><geometry><box size="0.1 0.1 0.1"/></geometry></visual></link>
  {extra}
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/><origin xyz="0 0 {h}"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
"""
TIP = """<link name="tip"><visual><geometry><sphere radius="0.02"/></geometry></visual></link>
  <joint name="t" type="fixed"><parent link="arm"/><child link="tip"/></joint>"""


def write(folder: Path, z: float = 0.2, h: float = 0.1, extra: str = "") -> kinfk.Robot:
    (folder / "r.urdf").write_text(URDF.format(z=z, h=h, extra=extra))
    return kinfk.load(folder / "r.urdf")


@pytest.fixture
def sent(tmp_path: Path) -> Iterator[tuple[Viewer, list[tuple[str, str]]]]:
    trimesh.creation.box((0.05, 0.05, 0.3)).export(tmp_path / "part.stl")
    viewer = Viewer(write(tmp_path, extra=TIP), port=0)
    log: list[tuple[str, str]] = []
    send = viewer._vis.window.send

    def record(command: object) -> None:
        path = getattr(command, "path", None)
        log.append((type(command).__name__, path.lower() if path is not None else ""))
        send(command)

    viewer._vis.window.send = record  # type: ignore[method-assign]
    try:
        yield viewer, log
    finally:
        viewer.close()


def objects(log: list[tuple[str, str]]) -> list[str]:
    return [path for kind, path in log if kind == "SetObject" and "/kinfk/" in path]


def test_the_first_draw_sends_every_part(sent: tuple[Viewer, list[tuple[str, str]]]) -> None:
    viewer, log = sent
    viewer.update(np.zeros(1))
    assert sorted(objects(log)) == [
        "/meshcat/kinfk/arm/visual_0",
        "/meshcat/kinfk/arm/visual_1",
        "/meshcat/kinfk/base/visual_0",
        "/meshcat/kinfk/tip/visual_0",
    ]


def test_an_edited_joint_origin_sends_no_geometry_again(sent: tuple[Viewer, list[tuple[str, str]]], tmp_path: Path) -> None:
    viewer, log = sent
    viewer.update(np.zeros(1))
    log.clear()
    viewer.set_robot(write(tmp_path, h=0.5, extra=TIP))
    assert objects(log) == []
    assert any(kind == "SetTransform" and path == "/meshcat/kinfk/arm" for kind, path in log)


def test_an_edited_visual_sends_that_part_only(sent: tuple[Viewer, list[tuple[str, str]]], tmp_path: Path) -> None:
    viewer, log = sent
    viewer.update(np.zeros(1))
    log.clear()
    viewer.set_robot(write(tmp_path, z=0.4, extra=TIP))
    assert objects(log) == ["/meshcat/kinfk/arm/visual_1"]


def test_a_changed_mesh_file_is_sent_again(sent: tuple[Viewer, list[tuple[str, str]]], tmp_path: Path) -> None:
    viewer, log = sent
    viewer.update(np.zeros(1))
    log.clear()
    trimesh.creation.box((0.05, 0.05, 0.4)).export(tmp_path / "part.stl")  # a new size on disk
    viewer.set_robot(write(tmp_path, extra=TIP))
    assert sorted(objects(log)) == ["/meshcat/kinfk/arm/visual_0", "/meshcat/kinfk/base/visual_0"]


def test_a_removed_link_is_deleted(sent: tuple[Viewer, list[tuple[str, str]]], tmp_path: Path) -> None:
    viewer, log = sent
    viewer.update(np.zeros(1))
    log.clear()
    viewer.set_robot(write(tmp_path))
    assert ("Delete", "/meshcat/kinfk/tip") in log
    assert objects(log) == []
