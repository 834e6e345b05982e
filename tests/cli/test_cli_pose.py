"""``kinfk pose``: one configuration (-q) and batches (--configs), through ``main([...])`` and a subprocess.

The CLI is checked against the library it fronts: numbers it prints at full precision must equal
``robot.fk`` / ``robot.pose`` exactly (``==`` after parsing them back), and derived quantities
(quaternion, rpy, relative poses) are converted back with formulas written here, not kinfk's.
"""

from __future__ import annotations

import csv
import functools
import io
import json
import math
import os
import re
import shlex
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

import kinfk
from kinfk import transforms
from kinfk.cli import main
from kinfk.data import configs as config_source

from conftest import ORACLE_TOL, PRINT_TOL, REPO, ROBOTS, SEED, one_line, run_cli

UR5 = str(ROBOTS / "ur5.urdf")
PLANAR = str(ROBOTS / "planar_2r.urdf")
LINEAR = str(ROBOTS / "linear_axis.urdf")
QUADRUPED = str(ROBOTS / "quadruped.urdf")
LECTURE = str(ROBOTS / "lecture_chain.urdf")
FLOATING = str(ROBOTS / "floating_base.urdf")

N_BATCH = 12  # configurations in the small batches
CHUNK = 7  # rows per chunk in the chunking tests; N_CHUNKED is not a multiple of it
N_CHUNKED = 20
N_LARGE = 100_000  # the subprocess batch
BATCH_LINKS = ("tool0", "forearm_link")  # two links of ur5, on one path at different depths
UR5_GIVEN = ("elbow_joint", "wrist_2_joint")  # a subset of ur5's joints; the rest, in joint_names order:
UR5_NOT_GIVEN = ("shoulder_pan_joint", "shoulder_lift_joint", "wrist_1_joint", "wrist_3_joint")
POSE_FIELDS = ("x", "y", "z", "qw", "qx", "qy", "qz")
SINGLE_CSV_HEADER = "link,x,y,z,qw,qx,qy,qz,roll,pitch,yaw"

EXAMPLE_LINE = r"^(?:\s+|examples?: )(kinfk {command} .*)$"  # an example command in --help (not the usage line)


@functools.cache
def robot(path: str) -> kinfk.Robot:
    return kinfk.load(path)


def random_q(path: str, n: int | None = None, seed: int = SEED) -> np.ndarray:
    """Seeded configurations within the limits, (dof,) or (n, dof)."""
    lower, upper = robot(path).limits
    lower, upper = np.maximum(lower, -math.pi), np.minimum(upper, math.pi)
    return np.random.default_rng(seed).uniform(lower, upper, size=None if n is None else (n, len(lower)))


def q_args(path: str, q: np.ndarray) -> list[str]:
    """-q options for every joint; repr() keeps every bit of the float."""
    return [arg for name, v in zip(robot(path).joint_names, q, strict=True) for arg in ("-q", f"{name}={float(v)!r}")]


# --- references written here ---------------------------------------------------------------------
def matrix_from_quat_wxyz(quat: list[float]) -> np.ndarray:
    w, x, y, z = quat
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def matrix_from_rpy(rpy: list[float]) -> np.ndarray:
    """URDF fixed-axis roll-pitch-yaw: R_z(yaw) R_y(pitch) R_x(roll), lecture eqs. (17)-(19)."""
    r, p, y = rpy
    Rx = np.array([[1, 0, 0], [0, math.cos(r), -math.sin(r)], [0, math.sin(r), math.cos(r)]])
    Ry = np.array([[math.cos(p), 0, math.sin(p)], [0, 1, 0], [-math.sin(p), 0, math.cos(p)]])
    Rz = np.array([[math.cos(y), -math.sin(y), 0], [math.sin(y), math.cos(y), 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


def rigid_inverse(T: np.ndarray) -> np.ndarray:
    """[R p; 0 1]^-1 = [R^T  -R^T p; 0 1], for (4, 4) or (N, 4, 4)."""
    Rt = np.swapaxes(T[..., :3, :3], -1, -2)
    out = np.zeros_like(T)
    out[..., :3, :3] = Rt
    out[..., :3, 3] = -(Rt @ T[..., :3, 3, None])[..., 0]
    out[..., 3, 3] = 1.0
    return out


# --- help, exit codes ----------------------------------------------------------------------------
def test_help_exits_0_and_its_examples_run(capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["pose", "--help"])
    assert exc.value.code == 0
    text = capsys.readouterr().out
    examples = [m.group(1).split("#")[0] for m in re.finditer(EXAMPLE_LINE.format(command="pose"), text, re.MULTILINE)]
    assert len(examples) >= 3
    monkeypatch.chdir(REPO)  # the examples use paths relative to the repository
    for example in examples:
        argv = shlex.split(example)[1:]
        if "--configs" in argv:  # needs a batch file of the user's
            continue
        assert main(argv) == 0, example
    capsys.readouterr()


def test_help_through_a_subprocess() -> None:
    result = run_cli("pose", "--help")
    assert result.returncode == 0 and result.stderr == ""
    assert "  kinfk pose robots/planar_2r.urdf -q shoulder=30deg -q elbow=0.5" in result.stdout.splitlines()


# --- one configuration ---------------------------------------------------------------------------
@pytest.mark.parametrize("path", [UR5, LECTURE, QUADRUPED], ids=["ur5", "lecture_chain", "quadruped"])
def test_json_equals_the_library_exactly(path: str, capsys: pytest.CaptureFixture[str]) -> None:
    q = random_q(path)
    assert main(["pose", path, "--all", "--json", *q_args(path, q)]) == 0
    captured = capsys.readouterr()
    assert captured.err == ""  # every joint was given, all within limits
    out = json.loads(captured.out)
    expected = robot(path).fk(q)
    assert out["joints"] == dict(zip(robot(path).joint_names, q.tolist(), strict=True))
    assert list(out["poses"]) == list(robot(path).link_names)
    for link, record in out["poses"].items():
        assert np.array_equal(np.array(record["matrix"]), expected[link]), link
        assert record["xyz"] == expected[link][:3, 3].tolist(), link


@pytest.mark.parametrize("path", [UR5, LECTURE, QUADRUPED], ids=["ur5", "lecture_chain", "quadruped"])
def test_json_quaternion_and_rpy_rebuild_the_matrix(path: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["pose", path, "--all", "--json", *q_args(path, random_q(path, seed=SEED + 1))]) == 0
    for link, record in json.loads(capsys.readouterr().out)["poses"].items():
        R = np.array(record["matrix"])[:3, :3]
        quat = record["quat_wxyz"]
        assert math.isclose(sum(v * v for v in quat), 1.0, abs_tol=ORACLE_TOL) and quat[0] >= 0, link
        np.testing.assert_allclose(matrix_from_quat_wxyz(quat), R, rtol=0, atol=ORACLE_TOL, err_msg=link)
        assert -math.pi / 2 <= record["rpy"][1] <= math.pi / 2, link
        np.testing.assert_allclose(matrix_from_rpy(record["rpy"]), R, rtol=0, atol=ORACLE_TOL, err_msg=link)


def test_csv_parses_back_to_the_json_numbers_exactly(capsys: pytest.CaptureFixture[str]) -> None:
    args = ["pose", UR5, "--all", *q_args(UR5, random_q(UR5))]
    assert main([*args, "--json"]) == 0
    poses = json.loads(capsys.readouterr().out)["poses"]
    assert main([*args, "--csv"]) == 0
    rows = list(csv.reader(io.StringIO(capsys.readouterr().out)))
    assert ",".join(rows[0]) == SINGLE_CSV_HEADER
    assert [row[0] for row in rows[1:]] == list(poses)
    for row in rows[1:]:
        record = poses[row[0]]
        assert [float(v) for v in row[1:]] == record["xyz"] + record["quat_wxyz"] + record["rpy"], row[0]


@pytest.mark.parametrize(
    ("path", "frame", "links"),
    [(UR5, "shoulder_link", ["tool0", "wrist_2_link"]), (QUADRUPED, "fl_foot", ["hr_foot", "fl_thigh"])],
    ids=["ur5-same-branch", "quadruped-across-branches"],
)
def test_relative_to_is_inverse_of_frame_times_link(
    path: str, frame: str, links: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    q = random_q(path)
    link_args = [arg for link in links for arg in ("--link", link)]
    assert main(["pose", path, "--relative-to", frame, *link_args, "--json", *q_args(path, q)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["frame"] == frame and out["root"] == robot(path).root
    T_root = robot(path).fk(q)
    for link in links:
        expected = rigid_inverse(T_root[frame]) @ T_root[link]
        np.testing.assert_allclose(np.array(out["poses"][link]["matrix"]), expected, rtol=0, atol=ORACLE_TOL, err_msg=link)


def test_matrix_prints_four_rows_per_link(capsys: pytest.CaptureFixture[str]) -> None:
    q = random_q(PLANAR)
    assert main(["pose", PLANAR, "--link", "link1", "--link", "tool", "--matrix", *q_args(PLANAR, q)]) == 0
    out = capsys.readouterr().out
    rows = [line for line in out.splitlines() if line.startswith("  |")]
    assert len(rows) == 8  # two links, four rows each
    printed = np.array([[float(v) for v in row.strip(" |").split()] for row in rows]).reshape(2, 4, 4)
    expected = robot(PLANAR).fk(q)
    for k, link in enumerate(("link1", "tool")):
        np.testing.assert_allclose(printed[k], expected[link], rtol=0, atol=PRINT_TOL)


@pytest.mark.parametrize("args", [["-q", "shoulder=30deg"], ["-q", "shoulder=30", "--deg"]], ids=["suffix", "--deg"])
def test_degrees_are_converted_to_radians(args: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["pose", PLANAR, *args, "-q", "elbow=0", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["joints"]["shoulder"] == math.radians(30)


def test_degrees_on_a_prismatic_joint_exit_2(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["pose", LINEAR, "-q", "x_axis=0.5deg", "-q", "z_axis=0", "-q", "head_yaw=0"]) == 2
    captured = capsys.readouterr()
    assert one_line(captured.err) and "'x_axis' is prismatic" in captured.err and captured.out == ""


def test_deg_flag_converts_angles_and_leaves_metres(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["pose", LINEAR, "-q", "x_axis=0.5", "-q", "z_axis=0", "-q", "head_yaw=30", "--deg", "--json"]) == 0
    joints = json.loads(capsys.readouterr().out)["joints"]
    assert joints["x_axis"] == 0.5 and joints["head_yaw"] == math.radians(30)


def test_value_outside_limits_is_one_warning_and_exit_0(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["pose", PLANAR, "-q", "shoulder=4", "-q", "elbow=0", "--json"]) == 0
    captured = capsys.readouterr()
    assert one_line(captured.err) and captured.err.startswith("kinfk: warning: shoulder = 4 is outside its limits")
    assert json.loads(captured.out)["joints"]["shoulder"] == 4.0  # warned, not clipped


def test_strict_limits_makes_it_exit_2(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["pose", PLANAR, "-q", "shoulder=4", "-q", "elbow=0", "--strict-limits"]) == 2
    captured = capsys.readouterr()
    assert one_line(captured.err) and "shoulder = 4 is outside its limits" in captured.err and captured.out == ""


def test_same_joint_twice_exits_2(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["pose", PLANAR, "-q", "shoulder=0.1", "-q", "elbow=0", "-q", "shoulder=0.2"]) == 2
    captured = capsys.readouterr()
    assert one_line(captured.err) and "'shoulder' is given twice" in captured.err and captured.out == ""


def test_unset_joints_note_is_exactly_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["pose", UR5, *(arg for name in UR5_GIVEN for arg in ("-q", f"{name}=0.1")), "--json"]) == 0
    captured = capsys.readouterr()
    assert captured.err == f"kinfk: joints not given sit at 0: {', '.join(UR5_NOT_GIVEN)}\n"
    assert json.loads(captured.out)["joints"]["shoulder_pan_joint"] == 0.0


def test_output_file_needs_configs(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "pose.csv"
    assert main(["pose", PLANAR, "-q", "shoulder=0.1", "-o", str(out)]) == 2
    assert one_line(capsys.readouterr().err) and not out.exists()


def test_floating_joint_left_at_identity_is_said(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["pose", FLOATING, "-q", "arm_joint=0.1", "-q", "camera_tilt=0.2"]) == 0
    assert "base_joint" in capsys.readouterr().err


# --- batches -------------------------------------------------------------------------------------
def write_csv(path: Path, header: list[str], rows: np.ndarray) -> Path:
    path.write_text(",".join(header) + "\n" + "".join(",".join(repr(float(v)) for v in row) + "\n" for row in rows))
    return path


def write_configs(tmp_path: Path, suffix: str, q: np.ndarray, path: str = UR5) -> Path:
    if suffix == ".npy":
        np.save(tmp_path / "qs.npy", q)
        return tmp_path / "qs.npy"
    return write_csv(tmp_path / "qs.csv", list(robot(path).joint_names), q)


def read_poses(text_or_path: str | Path, fmt: str, links: tuple[str, ...]) -> np.ndarray:
    """Output -> (N, links, 7) x y z qw qx qy qz, or the (N, links, 4, 4) matrices for .npy."""
    if fmt == ".npy":
        return np.load(text_or_path)
    text = Path(text_or_path).read_text() if isinstance(text_or_path, Path) else text_or_path
    if fmt == ".csv":
        lines = text.splitlines()
        assert lines[0] == ",".join(f"{link}.{c}" for link in links for c in POSE_FIELDS)
        return np.array([[float(v) for v in line.split(",")] for line in lines[1:]]).reshape(len(lines) - 1, len(links), 7)
    records = [json.loads(line)["poses"] for line in text.splitlines()]
    assert all(list(r) == list(links) for r in records)
    return np.array([[r[link]["xyz"] + r[link]["quat_wxyz"] for link in links] for r in records])


def expected_rows(q: np.ndarray, fmt: str, links: tuple[str, ...] = BATCH_LINKS, path: str = UR5) -> np.ndarray:
    """One configuration at a time through the library: robot.pose(link, q_row)."""
    Ts = np.array([[robot(path).pose(link, row) for link in links] for row in q])
    if fmt == ".npy":
        return Ts
    return np.concatenate([Ts[..., :3, 3], transforms.as_quaternion_wxyz(Ts[..., :3, :3])], axis=-1)


def link_args(links: tuple[str, ...]) -> list[str]:
    return [arg for link in links for arg in ("--link", link)]


OUTPUTS = [  # (-o suffix, or None for stdout; extra flags; the format to read back)
    pytest.param(".csv", [], ".csv", id="o-csv"),
    pytest.param(".npy", [], ".npy", id="o-npy"),
    pytest.param(".jsonl", [], ".jsonl", id="o-jsonl"),
    pytest.param(None, [], ".csv", id="stdout-csv"),
    pytest.param(None, ["--json"], ".jsonl", id="stdout-jsonl"),
]


@pytest.mark.parametrize("source", [".csv", ".npy"])
@pytest.mark.parametrize(("out_suffix", "flags", "fmt"), OUTPUTS)
def test_every_batch_row_equals_the_library_exactly(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], source: str, out_suffix: str | None, flags: list[str], fmt: str
) -> None:
    q = random_q(UR5, N_BATCH)
    configs = write_configs(tmp_path, source, q)
    out = tmp_path / f"poses{out_suffix}" if out_suffix else None
    assert (
        main(["pose", UR5, "--configs", str(configs), *link_args(BATCH_LINKS), *flags, *(["-o", str(out)] if out else [])]) == 0
    )
    captured = capsys.readouterr()
    got = read_poses(out if out else captured.out, fmt, BATCH_LINKS)
    assert got.shape == ((N_BATCH, len(BATCH_LINKS), 4, 4) if fmt == ".npy" else (N_BATCH, len(BATCH_LINKS), 7))
    assert np.array_equal(got, expected_rows(q, fmt))
    if out:
        assert captured.out == ""
        assert captured.err == f"kinfk: wrote {N_BATCH} configurations x {len(BATCH_LINKS)} links to {out}\n"
    else:
        assert captured.err == ""


def test_npy_output_equals_fk_with_links(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    q = random_q(UR5, N_BATCH)
    out = tmp_path / "poses.npy"
    assert main(["pose", UR5, "--configs", str(write_configs(tmp_path, ".csv", q)), *link_args(BATCH_LINKS), "-o", str(out)]) == 0
    got = np.load(out)
    fk = robot(UR5).fk(q, links=list(BATCH_LINKS))
    assert got.shape == (N_BATCH, len(BATCH_LINKS), 4, 4) and got.dtype == np.float64
    assert np.array_equal(got, np.stack([fk[link] for link in BATCH_LINKS], axis=1))


def test_csv_header_with_a_subset_of_joints(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    given = list(UR5_GIVEN)
    values = random_q(UR5, N_BATCH)[:, [robot(UR5).joint_names.index(n) for n in given]]
    configs = write_csv(tmp_path / "qs.csv", given, values)
    assert main(["pose", UR5, "--configs", str(configs), *link_args(BATCH_LINKS)]) == 0
    captured = capsys.readouterr()
    assert captured.err == f"kinfk: joints not in {configs} sit at 0: {', '.join(UR5_NOT_GIVEN)}\n"
    q = np.zeros((N_BATCH, robot(UR5).dof))
    q[:, [robot(UR5).joint_names.index(n) for n in given]] = values
    assert np.array_equal(read_poses(captured.out, ".csv", BATCH_LINKS), expected_rows(q, ".csv"))


def test_csv_columns_in_another_order_than_joint_names(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    q = random_q(UR5, N_BATCH)
    order = [3, 0, 5, 1, 4, 2]
    configs = write_csv(tmp_path / "qs.csv", [robot(UR5).joint_names[k] for k in order], q[:, order])
    assert main(["pose", UR5, "--configs", str(configs), *link_args(BATCH_LINKS)]) == 0
    captured = capsys.readouterr()
    assert captured.err == ""
    assert np.array_equal(read_poses(captured.out, ".csv", BATCH_LINKS), expected_rows(q, ".csv"))


def test_batch_relative_to(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    q = random_q(QUADRUPED, N_BATCH)
    links, frame = ("hr_foot", "fr_thigh"), "fl_foot"
    out = tmp_path / "rel.npy"
    configs = write_configs(tmp_path, ".npy", q)
    assert main(["pose", QUADRUPED, "--configs", str(configs), "--relative-to", frame, *link_args(links), "-o", str(out)]) == 0
    got = np.load(out)
    assert got.shape == (N_BATCH, len(links), 4, 4)
    T_root = robot(QUADRUPED).fk(q)
    for k, link in enumerate(links):
        np.testing.assert_allclose(got[:, k], rigid_inverse(T_root[frame]) @ T_root[link], rtol=0, atol=ORACLE_TOL, err_msg=link)
        assert np.array_equal(got[:, k], robot(QUADRUPED).transform(frame, link, q)), link


def record_chunks(monkeypatch: pytest.MonkeyPatch) -> list[int]:
    """Sizes of the chunks ConfigSource yields, appended as they are read."""
    sizes: list[int] = []
    original_chunks = config_source.ConfigSource.chunks  # what iterating a ConfigSource reads too

    def recording_chunks(self: config_source.ConfigSource) -> Iterator[tuple[np.ndarray, list[list[str]]]]:
        for chunk, copied in original_chunks(self):
            sizes.append(len(chunk))
            yield chunk, copied

    monkeypatch.setattr(config_source.ConfigSource, "chunks", recording_chunks)
    return sizes


@pytest.fixture
def chunk_sizes(monkeypatch: pytest.MonkeyPatch) -> list[int]:
    """Read batches CHUNK rows at a time; returns the sizes of the chunks read."""
    sizes = record_chunks(monkeypatch)
    monkeypatch.setattr(config_source, "ConfigSource", functools.partial(config_source.ConfigSource, chunk_rows=CHUNK))
    return sizes


@pytest.mark.parametrize("source", [".csv", ".npy"])
@pytest.mark.parametrize("out_suffix", [".csv", ".npy", ".jsonl"])
def test_rows_not_a_multiple_of_the_chunk_all_come_out_once_in_order(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], chunk_sizes: list[int], source: str, out_suffix: str
) -> None:
    q = random_q(UR5, N_CHUNKED)
    out = tmp_path / f"poses{out_suffix}"
    assert main(["pose", UR5, "--configs", str(write_configs(tmp_path, source, q)), *link_args(BATCH_LINKS), "-o", str(out)]) == 0
    assert chunk_sizes == [CHUNK, CHUNK, N_CHUNKED - 2 * CHUNK]  # the batch really was cut into chunks
    assert np.array_equal(read_poses(out, out_suffix, BATCH_LINKS), expected_rows(q, out_suffix))


def test_chunk_rows_constant_sets_the_chunk_size(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    sizes = record_chunks(monkeypatch)
    monkeypatch.setattr(config_source, "CHUNK_ROWS", CHUNK)
    assert main(["pose", UR5, "--configs", str(write_configs(tmp_path, ".csv", random_q(UR5, N_CHUNKED)))]) == 0
    assert sizes == [CHUNK, CHUNK, N_CHUNKED - 2 * CHUNK]


@pytest.mark.parametrize("bad_line", [3, CHUNK + 2, 2 * CHUNK + 3], ids=["chunk-1", "chunk-2", "chunk-3"])
def test_non_number_names_its_file_line_in_any_chunk(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], chunk_sizes: list[int], bad_line: int
) -> None:
    configs = write_csv(tmp_path / "qs.csv", list(robot(UR5).joint_names), random_q(UR5, N_CHUNKED))
    lines = configs.read_text().splitlines(keepends=True)
    lines[bad_line - 1] = "0.1,x,0.3,0.4,0.5,0.6\n"
    configs.write_text("".join(lines))
    out = tmp_path / "out.npy"  # its header and the chunks before the bad one are written before the error
    assert main(["pose", UR5, "--configs", str(configs), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert one_line(err) and err.startswith(f"kinfk: {configs}:{bad_line}: ")
    assert sorted(os.listdir(tmp_path)) == ["qs.csv"]  # nothing half-written left behind


JOINTS_HEADER = "shoulder_pan_joint,shoulder_lift_joint,elbow_joint,wrist_1_joint,wrist_2_joint,wrist_3_joint\n"
GOOD_ROW = "0.1,0.2,0.3,0.4,0.5,0.6\n"
BATCH_ERRORS = [  # (configs file name, its content (bytes for .npy), needle in the one stderr line)
    pytest.param("qs.csv", "shoulder_pan_joint,elbow_jiont\n0.1,0.2\n", "did you mean 'elbow_joint'", id="unknown-column"),
    pytest.param("qs.csv", JOINTS_HEADER + GOOD_ROW * 2 + "0.1,0.2,x,0.4,0.5,0.6\n", "qs.csv:4: ", id="non-number"),
    pytest.param("qs.csv", JOINTS_HEADER + GOOD_ROW + "0.1,0.2,nan,0.4,0.5,0.6\n", "qs.csv:3: NaN", id="nan-row"),
    pytest.param(
        "qs.csv", JOINTS_HEADER + GOOD_ROW + "0.1,0.2,0.3,0.4,0.5,0.6,0.7\n", "6 numbers per row", id="too-many-columns"
    ),
    pytest.param("qs.csv", JOINTS_HEADER + GOOD_ROW + "0.1,0.2,0.3\n", "6 numbers per row", id="too-few-columns"),
    pytest.param("qs.npy", (5, 5), "expected (N, 6)", id="npy-wrong-shape"),
    pytest.param("qs.npy", (4,), "expected (N, 6)", id="npy-1d"),
    pytest.param("qs.txt", JOINTS_HEADER + GOOD_ROW, "must be .csv or .npy", id="txt-configs"),
    pytest.param("qs.csv", JOINTS_HEADER + GOOD_ROW + "9,0,0,0,0,0\n", "(--strict-limits)", id="strict-limits"),
]


@pytest.mark.parametrize("out_suffix", [".csv", ".npy", ".jsonl"])
@pytest.mark.parametrize(("name", "content", "needle"), BATCH_ERRORS)
def test_batch_errors_exit_2_one_line_and_leave_no_output(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], name: str, content: str | tuple[int, ...], needle: str, out_suffix: str
) -> None:
    configs = tmp_path / name
    if isinstance(content, tuple):
        np.save(configs, np.zeros(content))
    else:
        configs.write_text(content)
    out = tmp_path / f"out{out_suffix}"
    assert main(["pose", UR5, "--configs", str(configs), "--strict-limits", "-o", str(out)]) == 2
    captured = capsys.readouterr()
    assert one_line(captured.err) and needle in captured.err, captured.err
    assert captured.out == ""
    assert sorted(os.listdir(tmp_path)) == [name]  # no output, no .partial temporary


@pytest.mark.parametrize(
    ("out_name", "needle"),
    [("out.txt", "must be .csv, .npy or .jsonl"), ("out", "must be .csv, .npy or .jsonl"), ("nowhere/out.csv", "no such folder")],
    ids=["txt", "no-extension", "missing-folder"],
)
def test_unusable_output_exits_2_and_writes_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], out_name: str, needle: str
) -> None:
    configs = write_configs(tmp_path, ".csv", random_q(UR5, N_BATCH))
    out = tmp_path / out_name
    assert main(["pose", UR5, "--configs", str(configs), "-o", str(out)]) == 2
    captured = capsys.readouterr()
    assert one_line(captured.err) and needle in captured.err and captured.out == ""
    assert sorted(os.listdir(tmp_path)) == ["qs.csv"]  # no output, no temporary file, no folder


def test_configs_with_q_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    configs = write_configs(tmp_path, ".csv", random_q(UR5, N_BATCH))
    assert main(["pose", UR5, "--configs", str(configs), "-q", "elbow_joint=0.1"]) == 2
    captured = capsys.readouterr()
    assert one_line(captured.err) and "cannot be combined" in captured.err and captured.out == ""


def test_wrong_column_count_names_its_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    configs = tmp_path / "qs.csv"
    configs.write_text(JOINTS_HEADER + GOOD_ROW + "0.1,0.2,0.3,0.4,0.5,0.6,0.7\n")
    assert main(["pose", UR5, "--configs", str(configs)]) == 2
    assert capsys.readouterr().err.startswith(f"kinfk: {configs}:3: ")


def test_error_after_a_blank_line_names_its_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    configs = tmp_path / "qs.csv"
    configs.write_text(JOINTS_HEADER + GOOD_ROW + "\n" + "0.1,0.2,x,0.4,0.5,0.6\n")
    assert main(["pose", UR5, "--configs", str(configs)]) == 2
    assert capsys.readouterr().err.startswith(f"kinfk: {configs}:4: ")


@pytest.mark.filterwarnings("ignore:loadtxt")  # part of the bug: numpy's UserWarning reaches the user's stderr
def test_trailing_blank_line_after_a_full_chunk(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    q = random_q(PLANAR, config_source.CHUNK_ROWS)
    configs = write_csv(tmp_path / "qs.csv", list(robot(PLANAR).joint_names), q)
    configs.write_text(configs.read_text() + "\n")
    out = tmp_path / "poses.npy"
    assert main(["pose", PLANAR, "--configs", str(configs), "-o", str(out)]) == 0
    assert np.load(out).shape == (config_source.CHUNK_ROWS, 1, 4, 4)


def test_comment_line_in_csv_gives_a_loadable_npy_or_an_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    configs = tmp_path / "qs.csv"
    configs.write_text(JOINTS_HEADER + GOOD_ROW + "# a comment\n" + GOOD_ROW)
    out = tmp_path / "poses.npy"
    code = main(["pose", UR5, "--configs", str(configs), "-o", str(out)])
    if code == 0:  # comments accepted: the array must hold every configuration that was read
        assert np.load(out).shape == (2, 1, 4, 4)
    else:  # or rejected, naming the line
        assert code == 2 and f"{configs}:3:" in capsys.readouterr().err and not out.exists()


def test_batch_outside_limits_is_one_warning_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], chunk_sizes: list[int]
) -> None:
    q = random_q(PLANAR, N_CHUNKED)
    q[::5, 0] = 4.0  # outside [-pi, pi] in every chunk
    out = tmp_path / "poses.csv"
    assert main(["pose", PLANAR, "--configs", str(write_configs(tmp_path, ".csv", q, PLANAR)), "-o", str(out)]) == 0
    warnings = [line for line in capsys.readouterr().err.splitlines() if "warning" in line]
    assert len(warnings) == 1 and "chunk" not in warnings[0]


def test_large_csv_batch_through_a_subprocess(tmp_path: Path) -> None:
    q = random_q(PLANAR, N_LARGE)
    configs = tmp_path / "qs.csv"
    np.savetxt(configs, q, delimiter=",", fmt="%.17g", header=",".join(robot(PLANAR).joint_names), comments="")
    result = run_cli("pose", PLANAR, "--configs", str(configs))
    assert result.returncode == 0 and result.stderr == ""
    lines = result.stdout.splitlines()
    assert len(lines) == N_LARGE + 1
    last = np.array([float(v) for v in lines[-1].split(",")])
    assert np.array_equal(last, expected_rows(q[-1:], ".csv", ("tool",), PLANAR).reshape(-1))


@pytest.mark.parametrize("output", ["", "csv", "parquet"])
def test_a_link_named_twice_is_a_usage_error(
    output: str, tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """A table cannot hold a column twice: pyarrow cannot read back a Parquet file so written."""
    monkeypatch.chdir(tmp_path)
    ur5 = kinfk.load(ROBOTS / "ur5.urdf")
    extra: list[str] = []
    if output == "csv":
        Path("q.csv").write_text(",".join(ur5.joint_names) + "\n" + ",".join("0" * ur5.dof) + "\n")
        extra = ["--configs", "q.csv"]
    elif output == "parquet":
        pa, pq = pytest.importorskip("pyarrow"), pytest.importorskip("pyarrow.parquet")
        pq.write_table(pa.table({name: [0.0] for name in ur5.joint_names}), "q.parquet")
        extra = ["--configs", "q.parquet", "-o", "out.parquet"]
    code = main(["pose", str(ROBOTS / "ur5.urdf"), "--link", "tool0", "--link", "wrist_3_link", "--link", "tool0", *extra])
    captured = capsys.readouterr()
    assert code == 2 and one_line(captured.err) and "--link tool0 is given twice" in captured.err
    assert captured.out == "" and not Path("out.parquet").exists()
