"""Every failure is one line: hostile inputs against every subcommand end with one stderr line
``kinfk: ...``, a documented exit code (1 bad robot file, 2 bad usage, 3 output) and no traceback,
and never hang.

Most pairs run through ``main()`` in this process (fast); a FIFO, a terminal-less stdin and signals
need a real process, run with a timeout.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from kinfk.cli import main
from kinfk.cli.command import EXIT_SIGNAL
from kinfk.data.files import PARTIAL

from conftest import REPO, ROBOTS, one_line

WAIT_S = 60.0  # at most this long for a process to get under way or to end (a bound, not a timing assertion)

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


# --- a signal under --dask local ------------------------------------------------------------------
DASK_NOTE = "kinfk: joint limits are not checked with --dask; 4 files on local"


@pytest.mark.parametrize(
    ("sig", "group", "line"),
    [(signal.SIGTERM, False, "kinfk: stopped by SIGTERM"), (signal.SIGINT, True, "kinfk: interrupted (SIGINT)")],
    ids=["sigterm-to-kinfk", "ctrl-c-to-the-process-group"],
)
def test_a_signal_under_dask_local_is_kinfk_s_one_line_and_leaves_no_partial(
    tmp_path: Path, sig: signal.Signals, group: bool, line: str
) -> None:
    """The workers are the command's own processes: before, their warnings (cancelled tasks, a
    worker killed after 4 s) came before kinfk's line, and the file a killed worker was writing
    stayed as a partial. Ctrl-C in a terminal signals the whole process group, workers included."""
    joints = ("shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint", "wrist_3_joint")
    zeros = pa.chunked_array([pa.array(np.zeros(100_000))] * 10)  # 10 row groups of 1e5 rows a file: minutes of work
    (tmp_path / "in").mkdir()
    for k in range(4):
        pq.write_table(pa.table(dict.fromkeys(joints, zeros)), tmp_path / "in" / f"p{k}.parquet", row_group_size=100_000)
    out = tmp_path / "out"
    command = [sys.executable, "-m", "kinfk", "pose", str(ROBOTS / "ur5.urdf"), "--all", "--configs", str(tmp_path / "in")]
    process = subprocess.Popen(
        [*command, "-o", str(out), "--dask", "local"],
        cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
    )  # fmt: skip
    try:
        deadline = time.monotonic() + WAIT_S
        while not (out.is_dir() and any(PARTIAL in name for name in os.listdir(out))):  # a worker is writing
            assert process.poll() is None and time.monotonic() < deadline, process.communicate()
            time.sleep(0.05)
        os.killpg(process.pid, sig) if group else process.send_signal(sig)
        _, err = process.communicate(timeout=WAIT_S)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()
    assert process.returncode == EXIT_SIGNAL + sig, err
    assert err.splitlines() == [DASK_NOTE, line], err
    left = sorted(os.listdir(out))
    assert not [name for name in left if PARTIAL in name], left
    for name in left:  # a file finished before the signal is complete
        assert pq.read_metadata(out / name).num_rows == 1_000_000
