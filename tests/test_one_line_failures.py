"""Every failure is one line: hostile inputs against every subcommand end with one stderr line
``kinfk: ...``, a documented exit code (1 bad robot file, 2 bad usage, 3 output) and no traceback,
and never hang.

Most pairs run through ``main()`` in this process (fast); a FIFO, a terminal-less stdin and signals
need a real process, run with a timeout.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from kinfk.cli import main

from conftest import one_line

NO_VISUAL = """<robot name="r"><link name="a"/><link name="b"/>
<joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
<limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>
"""
MISSING_MESH = """<robot name="r"><link name="a"><visual><geometry><mesh filename="nothere.stl"/></geometry></visual>
<visual><geometry><mesh filename="nor_this.stl"/></geometry></visual></link></robot>
"""
COLLISION_ONLY = """<robot name="r"><link name="a"><collision><geometry><box size="1 1 1"/></geometry></collision></link></robot>
"""


# --- export of a robot with nothing to draw -------------------------------------------------------
@pytest.mark.parametrize(
    ("urdf", "flags", "says"),
    [
        (NO_VISUAL, [], ["nothing to export: robot 'r' has no <visual> geometry"]),
        (NO_VISUAL, ["--collision"], ["nothing to export: robot 'r' has no <collision> geometry"]),
        (COLLISION_ONLY, [], ["has no <visual> geometry; it has <collision> geometry: add --collision"]),
        (MISSING_MESH, [], ["no <visual> element of robot 'r' can be drawn (", "mesh 'nothere.stl' not found", "and 1 more"]),
    ],
    ids=["no-visual", "no-collision", "collision-only", "every-mesh-missing"],
)
@pytest.mark.parametrize("suffix", [".glb", ".gltf", ".obj", ".stl", ".ply"])
def test_export_with_nothing_to_draw_is_one_line_and_writes_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], urdf: str, flags: list[str], says: list[str], suffix: str
) -> None:
    """trimesh's "Can't export empty scenes" traceback before (and an empty .gltf or .obj written)."""
    (tmp_path / "r.urdf").write_text(urdf)
    code = main(["export", str(tmp_path / "r.urdf"), "-o", str(tmp_path / f"out{suffix}"), *flags])
    err = capsys.readouterr().err
    assert code == 2 and one_line(err) and all(needle in err for needle in says), err
    assert os.listdir(tmp_path) == ["r.urdf"]


def test_a_trajectory_with_nothing_to_draw_writes_no_frame(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    urdf = NO_VISUAL.replace(
        '<link name="b"/>', '<link name="b"><visual><geometry><mesh filename="gone.stl"/></geometry></visual></link>'
    )
    (tmp_path / "r.urdf").write_text(urdf)
    (tmp_path / "t.csv").write_text("j\n0\n0.5\n")
    code = main(["export", str(tmp_path / "r.urdf"), "--trajectory", str(tmp_path / "t.csv"), "-o", str(tmp_path / "f/%02d.glb")])
    err = capsys.readouterr().err
    assert code == 2 and one_line(err) and "nothing to export" in err and "gone.stl" in err, err
    assert sorted(os.listdir(tmp_path)) == ["f", "r.urdf", "t.csv"] and not os.listdir(tmp_path / "f")


def test_export_of_a_robot_with_something_to_draw_still_warns_per_missing_mesh(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "r.urdf").write_text(
        MISSING_MESH.replace('<visual><geometry><mesh filename="nor_this.stl"/>', '<visual><geometry><box size="1 1 1"/>')
    )
    assert main(["export", str(tmp_path / "r.urdf"), "-o", str(tmp_path / "out.glb")]) == 0
    err = capsys.readouterr().err
    assert "warning:" in err and "nothere.stl" in err and (tmp_path / "out.glb").stat().st_size > 0
