"""Parquet in and out (``kinfk pose --configs DATA.parquet``, :mod:`kinfk.data`): datasets written
here with pyarrow, poses checked against ``robot.fk`` bit for bit (the Parquet path must be the
library's) and one against the planar arm's closed form; the schema, streaming row group by row
group, folders and globs, every bad input as one line naming file, row group and column, and no
file under its final name after an error or a kill."""

from __future__ import annotations

import functools
import json
import math
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import kinfk
from kinfk import data, transforms
from kinfk.cli import main
from kinfk.data.files import PARTIAL

from conftest import ORACLE_TOL, REPO, ROBOTS, SEED, one_line, run_cli

pa = pytest.importorskip("pyarrow")
pq = pytest.importorskip("pyarrow.parquet")

UR5 = str(ROBOTS / "ur5.urdf")
PLANAR = str(ROBOTS / "planar_2r.urdf")
LINKS = ("tool0", "forearm_link")  # two links of ur5 on one path
ROWS, GROUP = 20, 7  # 20 rows in row groups of 7, 7, 6
KILL_WAIT = 60  # seconds the killed run may take to reach its second row group (never reached when it works)


@functools.cache
def robot(path: str) -> kinfk.Robot:
    return kinfk.load(path)


def random_q(path: str, n: int = ROWS, seed: int = SEED) -> np.ndarray:
    lower, upper = robot(path).limits
    lower, upper = np.maximum(lower, -math.pi), np.minimum(upper, math.pi)
    return np.random.default_rng(seed).uniform(lower, upper, (n, len(lower)))


def extras(n: int = ROWS) -> dict[str, object]:
    """Columns that are not joints, of several Arrow types, to be copied through."""
    return {
        "episode": pa.array(np.arange(n) // 5, pa.int64()),
        "timestamp": pa.array(np.arange(n) * 1_000_000, pa.timestamp("ns")),
        "task": pa.array([f"task {k % 3}" for k in range(n)], pa.string()),
    }


def state_array(q: np.ndarray, kind: str) -> object:
    flat = pa.array(q.ravel())
    if kind == "fixed_size_list":
        return pa.FixedSizeListArray.from_arrays(flat, q.shape[1])
    offsets = pa.array(np.arange(0, q.size + 1, q.shape[1]), pa.int64() if kind == "large_list" else pa.int32())
    return (pa.LargeListArray if kind == "large_list" else pa.ListArray).from_arrays(offsets, flat)


def write(path: Path, columns: dict[str, object], group: int = GROUP) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    pq.write_table(pa.table(columns), path, row_group_size=group)
    return path


def named(q: np.ndarray, path: str = UR5, order: list[int] | None = None) -> dict[str, object]:
    names = robot(path).joint_names
    return {**extras(len(q)), **{names[k]: pa.array(q[:, k]) for k in order or range(len(names))}}


def pose(*args: str) -> int:
    return main(["pose", *args])


def expected(path: str, q: np.ndarray, links: tuple[str, ...] = LINKS) -> dict[str, np.ndarray]:
    """The pose columns from robot.fk and transforms, the library the Parquet path must equal."""
    poses = robot(path).fk(q, links=list(links))
    values = {}
    for link in links:
        T = poses[link]
        wxyz = transforms.as_quaternion_wxyz(T[:, :3, :3])
        for k, axis in enumerate("xyz"):
            values[f"{link}.{axis}"] = T[:, k, 3]
        for k, c in enumerate("wxyz"):
            values[f"{link}.q{c}"] = wxyz[:, k]
    return values


def assert_poses(table: object, want: dict[str, np.ndarray]) -> None:
    for name, values in want.items():
        assert np.array_equal(table.column(name).to_numpy(), values), name  # type: ignore[attr-defined]


def listing(folder: Path) -> list[str]:
    return sorted(p.relative_to(folder).as_posix() for p in folder.rglob("*") if p.is_file())


# --- names and values -------------------------------------------------------------------------
def test_pose_columns_are_named_link_by_link() -> None:
    assert data.pose_columns(["a", "b"])[:8] == ["a.x", "a.y", "a.z", "a.qw", "a.qx", "a.qy", "a.qz", "b.x"]
    assert data.pose_columns(["a"], quat="xyzw")[3:] == ["a.qx", "a.qy", "a.qz", "a.qw"]
    assert data.pose_columns(["a"], matrix=True) == [f"a.m{r}{c}" for r in range(4) for c in range(4)]
    with pytest.raises(kinfk.ConfigurationError, match="quat='zyxw'"):
        data.pose_columns(["a"], quat="zyxw")


def test_named_joint_columns_in_any_order_give_fk_bit_for_bit_and_the_rest_is_copied(tmp_path: Path) -> None:
    q = random_q(UR5)
    source = write(tmp_path / "in.parquet", named(q, order=[3, 0, 5, 1, 4, 2]))
    assert pose(UR5, "--configs", str(source), "--link", LINKS[0], "--link", LINKS[1], "-o", str(tmp_path / "out.parquet")) == 0
    out = pq.ParquetFile(tmp_path / "out.parquet")
    table = out.read()
    assert table.column_names == ["episode", "timestamp", "task", *data.pose_columns(LINKS)]
    original = pq.read_table(source)
    for name in ("episode", "timestamp", "task"):
        assert table.schema.field(name).type == original.schema.field(name).type
        assert table.column(name).equals(original.column(name))
    assert_poses(table, expected(UR5, q))
    assert [out.metadata.row_group(k).num_rows for k in range(out.num_row_groups)] == [7, 7, 6]  # one per input row group


def test_joints_without_a_column_sit_at_zero_as_the_note_says(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    q = random_q(UR5)
    q[:, [0, 4]] = 0.0
    source = write(tmp_path / "in.parquet", named(q, order=[1, 2, 3, 5]))
    assert pose(UR5, "--configs", str(source), "--link", "tool0", "-o", str(tmp_path / "out.parquet")) == 0
    assert f"joints not in {source} sit at 0: shoulder_pan_joint, wrist_2_joint" in capsys.readouterr().err
    assert_poses(pq.read_table(tmp_path / "out.parquet"), expected(UR5, q, ("tool0",)))


@pytest.mark.parametrize("kind", ["fixed_size_list", "list", "large_list"])
def test_a_state_column_in_joint_names_order(tmp_path: Path, kind: str) -> None:
    q = random_q(UR5)
    source = write(tmp_path / "in.parquet", {**extras(), "observation.state": state_array(q, kind)})
    out = tmp_path / "out.parquet"
    assert pose(UR5, "--configs", str(source), "--state-column", "observation.state", "--link", "tool0", "-o", str(out)) == 0
    table = pq.read_table(out)
    assert "observation.state" not in table.column_names  # the joint values are read, not copied
    assert_poses(table, expected(UR5, q, ("tool0",)))


def test_a_state_column_in_its_own_order_leaves_the_joints_it_lacks_at_zero(tmp_path: Path) -> None:
    q = random_q(UR5)
    order = ["wrist_3_joint", "elbow_joint", "shoulder_pan_joint"]
    picked = [robot(UR5).joint_names.index(n) for n in order]
    source = write(tmp_path / "in.parquet", {"state": state_array(q[:, picked], "fixed_size_list")})
    out = tmp_path / "out.parquet"
    assert pose(UR5, "--configs", str(source), "--state-column", "state", "--state-order", ",".join(order), "-o", str(out)) == 0
    full = np.zeros_like(q)
    full[:, picked] = q[:, picked]
    tips = ("tool0",)  # ur5's one tip, the default link
    assert_poses(pq.read_table(out), expected(UR5, full, tips))


def test_the_planar_arm_s_tool_is_the_closed_form(tmp_path: Path) -> None:
    # x = l1 cos q1 + l2 cos(q1 + q2), y = l1 sin q1 + l2 sin(q1 + q2), l1 = 1, l2 = 0.5 (the file's
    # comment); the rotation is about z by q1 + q2: quaternion (cos(a/2), 0, 0, sin(a/2)), w >= 0.
    q1, q2 = math.radians(30), 0.5
    source = write(tmp_path / "in.parquet", {"shoulder": [q1], "elbow": [q2]})
    out = tmp_path / "out.parquet"
    assert pose(PLANAR, "--configs", str(source), "--link", "tool", "--quat", "xyzw", "-o", str(out)) == 0
    table = pq.read_table(out)
    assert table.column_names == ["tool.x", "tool.y", "tool.z", "tool.qx", "tool.qy", "tool.qz", "tool.qw"]
    got = [table.column(c)[0].as_py() for c in table.column_names]
    a = q1 + q2
    want = [math.cos(q1) + 0.5 * math.cos(a), math.sin(q1) + 0.5 * math.sin(a), 0.0, 0.0, 0.0, math.sin(a / 2), math.cos(a / 2)]
    assert np.allclose(got, want, atol=ORACLE_TOL, rtol=0)
    assert pq.read_schema(out).metadata[b"kinfk.quat"] == b"xyzw"


def test_matrix_columns_are_the_poses_row_major_with_units(tmp_path: Path) -> None:
    q = random_q(UR5)
    source = write(tmp_path / "in.parquet", named(q))
    out = tmp_path / "out.parquet"
    assert pose(UR5, "--configs", str(source), "--link", "tool0", "--matrix", "-o", str(out)) == 0
    table = pq.read_table(out)
    T = robot(UR5).fk(q, links=["tool0"])["tool0"]
    names = [f"tool0.m{r}{c}" for r in range(4) for c in range(4)]
    assert table.column_names[3:] == names
    for name in names:
        assert np.array_equal(table.column(name).to_numpy(), T[:, int(name[-2]), int(name[-1])]), name
    units = {name: table.schema.field(name).metadata[b"unit"] for name in names}
    assert [n for n, u in units.items() if u == b"m"] == ["tool0.m03", "tool0.m13", "tool0.m23"]
    assert set(units.values()) == {b"m", b"1"}


def test_the_schema_says_units_frame_robot_links_and_version(tmp_path: Path) -> None:
    source = write(tmp_path / "in.parquet", named(random_q(UR5)))
    out = tmp_path / "out.parquet"
    assert pose(UR5, "--configs", str(source), "--all", "--relative-to", "base_link", "-o", str(out)) == 0
    schema = pq.read_schema(out)
    meta = {k.decode(): v.decode() for k, v in schema.metadata.items()}
    links = list(robot(UR5).link_names)
    assert meta == {
        "kinfk.version": kinfk.__version__,
        "kinfk.robot": "ur5",
        "kinfk.robot_file": UR5,
        "kinfk.links": json.dumps(links),
        "kinfk.frame": "base_link",
        "kinfk.quat": "wxyz",
        "kinfk.pose": "xyz+quat",
    }
    for name in data.pose_columns(links):
        field = schema.field(name)
        assert field.type == pa.float64() and not field.nullable
        assert field.metadata == {b"unit": b"m" if name[-1] in "xyz" and name[-2] == "." else b"1", b"frame": b"base_link"}
    assert schema.field("episode").metadata is None  # copied as it was


def test_relative_to_is_the_library_s_relative_pose(tmp_path: Path) -> None:
    q = random_q(UR5)
    source = write(tmp_path / "in.parquet", named(q))
    out = tmp_path / "out.parquet"
    assert (
        pose(UR5, "--configs", str(source), "--link", "tool0", "--relative-to", "forearm_link", "--matrix", "-o", str(out)) == 0
    )
    table = pq.read_table(out)
    T = robot(UR5).transform("forearm_link", "tool0", q)
    assert np.array_equal(table.column("tool0.m03").to_numpy(), T[:, 0, 3])
    assert np.array_equal(table.column("tool0.m21").to_numpy(), T[:, 2, 1])


def test_states_reads_pandas_frames_as_tables() -> None:
    q = random_q(UR5)
    table = pa.table({**extras(), "s": state_array(q, "fixed_size_list")})
    from_table = data.states(table, robot(UR5), state_column="s")
    from_frame = data.states(table.to_pandas(), robot(UR5), state_column="s")  # a Dask partition's kind
    assert from_table.flags.c_contiguous and from_table.dtype == np.float64
    assert np.array_equal(from_table, q) and np.array_equal(from_frame, q)
    frame = pa.table(named(q)).to_pandas()
    assert np.array_equal(data.states(frame, robot(UR5)), q)


# --- folders, globs, streaming ----------------------------------------------------------------
def dataset(root: Path) -> dict[str, np.ndarray]:
    """Three files (one in a subfolder) and two that are not data; relative name -> q."""
    qs = {}
    for k, name in enumerate(["part-0.parquet", "part-1.parquet", "episode=2/part-0.parquet"]):
        qs[name] = random_q(UR5, ROWS, SEED + k)
        write(root / name, {**extras(), "observation.state": state_array(qs[name], "fixed_size_list")})
    (root / "_common_metadata").write_bytes(b"not data")
    (root / "notes.txt").write_text("not data")
    return qs


@pytest.mark.parametrize(("spec", "names"), [("data", None), ("data/*.parquet", ["part-0.parquet", "part-1.parquet"])])
def test_a_folder_or_glob_in_is_a_folder_of_files_out(
    tmp_path: Path, spec: str, names: list[str] | None, monkeypatch: pytest.MonkeyPatch
) -> None:
    qs = dataset(tmp_path / "data")
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "out"
    assert pose(UR5, "--configs", spec, "--state-column", "observation.state", "--link", "tool0", "-o", str(out)) == 0
    names = names or sorted(qs)
    assert listing(out) == sorted(names)
    for name in names:
        assert_poses(pq.read_table(out / name), expected(UR5, qs[name], ("tool0",)))


def test_row_groups_are_read_and_written_one_at_a_time(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    source = write(tmp_path / "in.parquet", named(random_q(UR5, 50)), group=5)
    events: list[tuple[str, int]] = []
    read_group, write_table = pq.ParquetFile.read_row_group, pq.ParquetWriter.write_table

    def reading(self: object, i: int, *args: object, **kwargs: object) -> object:
        events.append(("read", i))
        return read_group(self, i, *args, **kwargs)

    def writing(self: object, table: object, *args: object, **kwargs: object) -> None:
        events.append(("write", len(table)))  # type: ignore[arg-type]
        write_table(self, table, *args, **kwargs)

    def whole(*args: object, **kwargs: object) -> None:
        raise AssertionError("the whole file was read")

    monkeypatch.setattr(pq.ParquetFile, "read_row_group", reading)
    monkeypatch.setattr(pq.ParquetWriter, "write_table", writing)
    for name in ("read", "iter_batches", "read_row_groups"):
        monkeypatch.setattr(pq.ParquetFile, name, whole)
    monkeypatch.setattr(pq, "read_table", whole)
    assert pose(UR5, "--configs", str(source), "-o", str(tmp_path / "out.parquet")) == 0
    assert events == [e for k in range(10) for e in (("read", k), ("write", 5))]


# --- bad input --------------------------------------------------------------------------------
def bad_inputs(root: Path) -> list[tuple[list[str], str]]:
    """(arguments after FILE, the message after 'kinfk: ') of each bad input, its file in ``root``."""
    q = random_q(UR5)
    nan, inf = q.copy(), q.copy()
    nan[9, 2] = np.nan  # row group 1, row 2
    inf[15, 0] = np.inf  # row group 2, row 1
    lengths = state_array(q, "list")
    short = pa.ListArray.from_arrays(
        pa.array([*range(0, 6 * 10 + 1, 6), *range(6 * 10 + 5, 6 * 20, 6)], pa.int32()), pa.array(q.ravel())
    )
    words = named(q)
    words["elbow_joint"] = pa.array([f"{v}" for v in q[:, 2]])
    nulls = named(q)
    nulls["wrist_1_joint"] = pa.array([None if k == 3 else float(v) for k, v in enumerate(q[:, 3])], pa.float64())
    state = ["--state-column", "observation.state"]
    cases = {
        "missing.parquet": ({**extras(), "observation": lengths}, state, "{f}: no column 'observation.state' (did you mean 'observation'?); expected the state column"),
        "length.parquet": ({"observation.state": short}, state, "{f}, row group 1: column 'observation.state', row 3: a list of 5 values; the state order names 6 joints"),
        "width.parquet": ({"observation.state": state_array(q[:, :5], "fixed_size_list")}, state, "{f}, row group 0: column 'observation.state' holds lists of 5 values; the state order names 6 joints"),
        "nan.parquet": (named(nan), [], "{f}, row group 1: column 'elbow_joint', row 2: NaN or infinite joint value; expected finite numbers"),
        "inf.parquet": ({"observation.state": state_array(inf, "list")}, state, "{f}, row group 2: column 'observation.state', row 1: NaN or infinite joint value; expected finite numbers"),
        "words.parquet": (words, [], "{f}, row group 0: column 'elbow_joint' holds string; expected numbers (joint values)"),
        "null.parquet": (nulls, [], "{f}, row group 0: column 'wrist_1_joint', row 3: null joint value; expected numbers"),
        "scalar.parquet": ({"observation.state": pa.array(q[:, 0])}, state, "{f}, row group 0: column 'observation.state' holds double; expected a list of 6 joint values per row"),
        "clash.parquet": ({**named(q), "tool0.x": pa.array(q[:, 0])}, [], "{f}: column 'tool0.x' would clash with a pose column; rename it"),
    }  # fmt: skip
    found = []
    for name, (columns, args, message) in cases.items():
        path = write(root / name, columns)
        found.append(([str(path), *args], message.format(f=path)))
    (root / "text.parquet").write_text("episode,elbow_joint\n1,0.5\n")
    found.append(
        ([str(root / "text.parquet")], f"{root / 'text.parquet'}: not a readable Parquet file (Parquet magic bytes not found")
    )
    return found


CASES = ["missing", "length", "width", "nan", "inf", "words", "null", "scalar", "clash", "not-parquet"]


@pytest.mark.parametrize("case", range(len(CASES)), ids=CASES)
def test_bad_input_is_one_line_naming_file_row_group_and_column(
    tmp_path: Path, case: int, capsys: pytest.CaptureFixture[str]
) -> None:
    args, message = bad_inputs(tmp_path / "in")[case]
    out = tmp_path / "out"
    out.mkdir()
    capsys.readouterr()
    assert pose(UR5, "--configs", *args[:1], *args[1:], "-o", str(out / "poses.parquet")) == 2
    err = capsys.readouterr().err
    last = err.splitlines()[-1]
    assert last.startswith(f"kinfk: {message}"), err
    assert "Traceback" not in err
    assert listing(out) == []  # neither the output nor its partial file


def test_bad_input_through_a_real_process_is_one_line_and_exit_code_2(tmp_path: Path) -> None:
    q = random_q(UR5)
    q[9, 2] = np.nan  # row group 1, row 2
    source = write(tmp_path / "in.parquet", {"observation.state": state_array(q, "fixed_size_list")})
    args = ["--state-column", "observation.state", "--link", "tool0", "-o", str(tmp_path / "out.parquet")]
    result = run_cli("pose", UR5, "--configs", str(source), *args)
    assert result.returncode == 2 and one_line(result.stderr), result.stderr
    assert result.stderr == (
        f"kinfk: {source}, row group 1: column 'observation.state', row 2: NaN or infinite joint value; expected finite numbers\n"
    )
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in.parquet"]


def test_a_bad_file_of_a_folder_stops_before_anything_is_written(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    qs = dataset(tmp_path / "data")
    write(tmp_path / "data" / "part-1.parquet", {"observation.state": state_array(qs["part-1.parquet"][:, :4], "list")})
    write(tmp_path / "data" / "part-0.parquet", {"observation": state_array(qs["part-0.parquet"], "list")})
    out = tmp_path / "out"
    assert pose(UR5, "--configs", str(tmp_path / "data"), "--state-column", "observation.state", "-o", str(out)) == 2
    assert "part-0.parquet: no column 'observation.state'" in capsys.readouterr().err
    assert not out.exists() or listing(out) == []


@pytest.mark.parametrize(
    ("args", "message"),
    [
        ([], "Parquet --configs needs -o"),
        (["-o", "OUT/x.csv"], "Parquet output must be OUT.parquet or a folder"),
        (["-o", "OUT/x.parquet", "--json"], "--json: Parquet batches are written as Parquet"),
        (["-o", "OUT/x.parquet", "--state-order", "elbow_joint"], "--state-order needs --state-column"),
        (["-o", "OUT/x.parquet", "--strict-columns"], "columns that are not joints: episode, timestamp, task (--strict-columns)"),
        (["-o", "OUT/x.parquet", "-q", "elbow_joint=1"], "--configs and -q cannot be combined"),
    ],
)
def test_usage_errors(tmp_path: Path, args: list[str], message: str, capsys: pytest.CaptureFixture[str]) -> None:
    source = write(tmp_path / "in.parquet", named(random_q(UR5)))
    args = [a.replace("OUT", str(tmp_path)) for a in args]
    assert pose(UR5, "--configs", str(source), *args) == 2
    assert message in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in.parquet"]


def test_a_state_column_with_a_csv_is_a_usage_error(capsys: pytest.CaptureFixture[str]) -> None:
    assert pose(UR5, "--configs", str(ROBOTS / "ur5_configs.csv"), "--state-column", "s") == 2
    assert "--state-column applies to Parquet --configs" in capsys.readouterr().err


def test_without_pyarrow_parquet_says_what_to_install(tmp_path: Path) -> None:
    code = (
        "import sys; sys.modules['pyarrow'] = None\n"  # an import of pyarrow now raises ImportError
        "from kinfk.cli import main\n"
        f"sys.exit(main(['pose', {UR5!r}, '--configs', 'in.parquet', '-o', 'out.parquet']))"
    )
    (tmp_path / "in.parquet").write_bytes(b"PAR1")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path, timeout=120)
    assert result.returncode == 2 and one_line(result.stderr), result.stderr
    assert "install kinfk[data] for Parquet" in result.stderr


def test_kinfk_data_imports_no_pyarrow_until_used() -> None:
    code = "import json, sys, kinfk, kinfk.data, kinfk.cli.commands.pose; print(json.dumps('pyarrow' in sys.modules))"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO, timeout=120)
    assert result.returncode == 0 and result.stdout.strip() == "false", result.stderr


# --- a run that is stopped leaves no file under the final name ---------------------------------
STALL = """\
import pathlib, sys, time
import kinfk.data.parquet as parquet
solve, calls = parquet.poses_in, []
def stalled(*args, **kwargs):
    calls.append(1)
    if len(calls) == 2:  # the first row group is written: say so, then wait to be stopped
        pathlib.Path(sys.argv[1]).touch()
        time.sleep({wait})
    return solve(*args, **kwargs)
parquet.poses_in = stalled
from kinfk.cli import main
sys.exit(main(sys.argv[2:]))
"""


@pytest.mark.parametrize("signum", [signal.SIGKILL, signal.SIGTERM], ids=["SIGKILL", "SIGTERM"])
def test_a_run_stopped_mid_file_leaves_no_file_under_the_final_name(tmp_path: Path, signum: int) -> None:
    source = write(tmp_path / "in.parquet", named(random_q(UR5, 30)), group=5)
    ready, out = tmp_path / "ready", tmp_path / "out.parquet"
    argv = [str(ready), "pose", UR5, "--configs", str(source), "-o", str(out)]
    process = subprocess.Popen([sys.executable, "-c", STALL.format(wait=KILL_WAIT), *argv], cwd=REPO, stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + KILL_WAIT
        while not ready.exists() and process.poll() is None and time.monotonic() < deadline:
            time.sleep(0.02)
        assert ready.exists(), "the run did not reach its second row group"
        partial = tmp_path / f"out.parquet{PARTIAL}{process.pid}"
        assert partial.exists()  # it was being written
        process.send_signal(signum)
        code = process.wait(timeout=KILL_WAIT)
    finally:
        process.kill()
        process.wait()
    assert not out.exists()
    if signum == signal.SIGTERM:
        assert code == 128 + signal.SIGTERM
        assert not partial.exists()  # removed on the way out
    else:
        assert partial.exists()  # kill -9 cannot be caught: the next run writing out.parquet removes it
        assert pose(UR5, "--configs", str(source), "-o", str(out)) == 0
        assert not partial.exists() and pq.read_metadata(out).num_rows == 30
