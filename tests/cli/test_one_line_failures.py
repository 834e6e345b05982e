"""Every failure is one line: hostile inputs against every subcommand end with one stderr line
``kinfk: ...``, a documented exit code (1 bad robot file, 2 bad usage, 3 output) and no traceback,
and never hang.

Most pairs run through ``main()`` in this process (fast); a FIFO, a terminal-less stdin and signals
need a real process, run with a timeout.
"""

from __future__ import annotations

import json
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
from kinfk.data import configs as config_source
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


STARTING_S = 1.0  # after the note, the cluster is starting its worker processes (a few seconds here)


def _interruptible() -> None:
    """In the child, before kinfk starts: SIGINT as a terminal's foreground job has it. A suite run
    in the background (``nohup ... &``, a non-interactive shell's ``&``) hands its children SIGINT
    ignored, and a command that inherits that rightly keeps ignoring Ctrl-C (so did kinfk: the test
    then saw the run finish, exit 0)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@pytest.mark.parametrize(
    ("sig", "group", "when", "line"),
    [
        (signal.SIGTERM, False, "writing", "kinfk: stopped by SIGTERM"),
        (signal.SIGINT, True, "writing", "kinfk: interrupted (SIGINT)"),
        (signal.SIGINT, True, "starting", "kinfk: interrupted (SIGINT)"),
    ],
    ids=["sigterm-to-kinfk", "ctrl-c-to-the-process-group", "ctrl-c-while-the-cluster-starts"],
)
def test_a_signal_under_dask_local_is_kinfk_s_one_line_and_leaves_no_partial(
    tmp_path: Path, sig: signal.Signals, group: bool, when: str, line: str
) -> None:
    """The workers are the command's own processes: before, their warnings (cancelled tasks, a
    worker killed after 4 s) came before kinfk's line, and the file a killed worker was writing
    stayed as a partial. Ctrl-C in a terminal signals the whole process group, workers included:
    a worker that got it printed its KeyboardInterrupt traceback (1 run in 6 once writing, most
    runs while starting)."""
    joints = ("shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint", "wrist_3_joint")
    # 10 row groups of 1e5 rows a file: minutes of work
    zeros = pa.chunked_array([pa.array(np.zeros(100_000))] * 10)
    (tmp_path / "in").mkdir()
    for k in range(4):
        pq.write_table(pa.table(dict.fromkeys(joints, zeros)), tmp_path / "in" / f"p{k}.parquet", row_group_size=100_000)
    out = tmp_path / "out"
    command = [sys.executable, "-m", "kinfk", "pose", str(ROBOTS / "ur5.urdf"), "--all", "--configs", str(tmp_path / "in")]
    process = subprocess.Popen(
        [*command, "-o", str(out), "--dask", "local"],
        cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
        preexec_fn=_interruptible,
    )  # fmt: skip
    try:
        deadline = time.monotonic() + WAIT_S
        first = ""
        if when == "starting":
            assert process.stderr is not None
            first = process.stderr.readline()  # said just before the cluster starts
            time.sleep(STARTING_S)
        while when == "writing" and not (out.is_dir() and any(PARTIAL in name for name in os.listdir(out))):
            assert process.poll() is None and time.monotonic() < deadline, process.communicate()
            time.sleep(0.05)
        os.killpg(process.pid, sig) if group else process.send_signal(sig)
        err = first + process.communicate(timeout=WAIT_S)[1]
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()
    assert process.returncode == EXIT_SIGNAL + sig, err
    assert err.splitlines() == [DASK_NOTE, line], err
    left = sorted(os.listdir(out)) if out.exists() else []
    assert not [name for name in left if PARTIAL in name], left
    for name in left:  # a file finished before the signal is complete
        assert pq.read_metadata(out / name).num_rows == 1_000_000


# --- the battery: hostile inputs x every subcommand -----------------------------------------------
PLANAR = ROBOTS / "planar_2r.urdf"
LONG = "n" * 300  # a file name over NAME_MAX (255 bytes): ENAMETOOLONG
NOT_UTF8 = os.fsdecode(b"\xff\xfe")  # a file name that is not UTF-8 (surrogates in Python)
XACRO = '<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="r">{}</robot>'
COMMANDS = {  # subcommand -> its arguments around FILE (outputs in the current folder)
    "check": [],
    "pose": [],
    "tree": [],
    "chain": ["--to", "tool"],
    "info": [],
    "jacobian": ["--link", "tool"],
    "view": ["--html", "out.html"],
    "export": ["-o", "out.glb"],
    "expand": ["-o", "out.urdf"],
}
ROBOT_FILES = {  # FILE -> the exit code: 1 a robot file that is not one, 2 a path that is not a readable file
    "latin-1.urdf": 1,
    "binary.urdf": 1,
    "empty.urdf": 1,
    "nul.urdf": 1,
    "deep.urdf": 1,  # 100,000 levels of elements
    "huge-attribute.urdf": 1,  # an 11 MB name
    "empty.urdf.xacro": 1,
    "deep.urdf.xacro": 1,  # 5,000 levels
    "latin-1.urdf.xacro": 1,
    "folder.urdf": 2,
    "/dev/zero": 2,
    f"{LONG}.urdf": 2,
    "regular/x.urdf": 2,  # a path through a regular file: ENOTDIR
    "loop.urdf": 2,  # a symbolic link to itself: ELOOP
    f"{NOT_UTF8}.urdf": 2,  # a non-UTF-8 name that does not exist
}


def case_id(name: str) -> str:
    """A short, printable test id for a hostile file name."""
    return name.replace(LONG, "<300 bytes>").replace(NOT_UTF8, "<not UTF-8>")


@pytest.fixture(scope="module")
def hostile(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A folder of hostile files, made once: robot files, batches, configs, FIFOs, links."""
    root = tmp_path_factory.mktemp("hostile")
    good = PLANAR.read_text()
    deep = "<a>" * 100_000 + "</a>" * 100_000
    files = {
        "latin-1.urdf": good.replace('name="base"', 'name="b\xe9se"').encode("latin-1"),
        "binary.urdf": bytes(range(256)) * 8,
        "empty.urdf": b"",
        "nul.urdf": good.replace("<link", "<li\0nk", 1).encode(),
        "deep.urdf": f"<robot name='r'>{deep}</robot>".encode(),
        "huge-attribute.urdf": good.replace('name="base"', 'name="' + "b" * 11_000_000 + '"', 1).encode(),
        "empty.urdf.xacro": b"",
        "deep.urdf.xacro": XACRO.format("<a>" * 5_000 + "</a>" * 5_000).encode(),  # deeper than Python recurses
        "latin-1.urdf.xacro": XACRO.format("<link name='\xe9'/>").encode("latin-1"),
        "regular": b"x",
        # batches
        "latin-1.csv": "sh\xe9,elbow\n0,0\n".encode("latin-1"),
        "nul.csv": b"shoulder,elbow\n0,\x000\n",
        "binary.csv": bytes(range(256)) * 4,
        "cr-only.csv": b"shoulder,elbow\r0,0\r",  # old Mac line endings: one line holding a bare CR
        "long-header.csv": b"s" * 200_000 + b",elbow\n0,0\n",  # over the csv module's field limit
        "long-cell.csv": b'shoulder,elbow,note\n0,0,"' + b"y" * 200_000 + b'"\n',
        "empty.csv": b"",
        "empty.npy": b"",
        "binary.npy": bytes(range(256)),
        "garbage.parquet": b"PAR1garbagePAR1",
        # configs
        "deep.toml": b"a = " + b"[" * 50_000 + b"]" * 50_000 + b"\n",
        "latin-1.toml": 'select = ["\xe9"]\n'.encode("latin-1"),
    }
    for name, data in files.items():
        (root / name).write_bytes(data)
    text = b"{'descr': '<f8', 'fortran_order': False, 'shape': (10000000000000, 2), }"
    text += b" " * (-(10 + len(text) + 1) % 64) + b"\n"  # numpy's padding; a header claiming 160 TB of data
    (root / "huge-shape.npy").write_bytes(b"\x93NUMPY\x01\x00" + len(text).to_bytes(2, "little") + text)
    table = pa.table({"shoulder": [0.0, 1.0], "elbow": [0.0, 1.0]})
    pq.write_table(table, root / "good.parquet")
    raw = (root / "good.parquet").read_bytes()
    (root / "truncated.parquet").write_bytes(raw[: len(raw) // 2])
    pq.write_table(pa.table({"shoulder": pa.array([{"a": 1.0}]), "elbow": [0.0]}), root / "struct.parquet")
    pq.write_table(pa.table({"shoulder": ["x"], "elbow": [0.0]}), root / "text.parquet")
    (root / "folder.urdf").mkdir()
    (root / "folder.csv").mkdir()
    os.symlink("loop.urdf", root / "loop.urdf")
    for name in ("fifo.urdf", "fifo.csv", "fifo.npy", "fifo.parquet", "fifo.toml"):
        os.mkfifo(root / name)
    (root / "fifo-config").mkdir()
    (root / "fifo-config" / "r.urdf").write_text(good)
    os.mkfifo(root / "fifo-config" / "kinfk.toml")
    return root


NOTES = ("sit at 0", "that are not joints, copied", "that are not joints, not used")  # said before the work


def assert_one_line(code: int, out: str, err: str, expected: int | set[int], command: str) -> None:
    """``check`` reports on stdout (a finding line, then its summary) and says nothing on stderr;
    every other command fails with one ``kinfk: `` line on stderr (after the notes said before any work)."""
    err = "".join(line + "\n" for line in err.splitlines() if not any(note in line for note in NOTES))
    assert code in ({expected} if isinstance(expected, int) else expected), (code, out, err)
    assert "Traceback" not in out + err, err
    if command == "check" and not err:
        assert out.count("\n") == 2 and out.splitlines()[1].startswith("kinfk check: 1 file, 1 error"), out
    else:
        assert one_line(err), err


@pytest.mark.parametrize("file", list(ROBOT_FILES), ids=case_id)
@pytest.mark.parametrize("command", list(COMMANDS))
def test_a_hostile_robot_file_is_one_line(
    hostile: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], command: str, file: str
) -> None:
    if command == "check" and file == "folder.urdf":
        pytest.skip("check of a folder checks the folder")
    monkeypatch.chdir(hostile)
    code = main([command, file, *COMMANDS[command]])
    out, err = capsys.readouterr()
    assert_one_line(code, out, err, ROBOT_FILES[file], command)
    assert not [n for n in os.listdir(hostile) if n.startswith("out.")]


BATCHES = [  # (--configs / --trajectory FILE, what the message says)
    ("latin-1.csv", "not UTF-8"),
    ("nul.csv", "is not a number"),
    ("binary.csv", "UTF-16"),
    ("cr-only.csv", "the header is not CSV"),
    ("long-header.csv", "the header is not CSV (field larger than field limit"),
    ("long-cell.csv", ":2: not CSV (field larger than field limit"),
    ("empty.csv", "expected a header of joint names"),
    ("folder.csv", ""),
    (f"{LONG}.csv", "no such file"),
    ("regular/x.csv", "no such file"),
    (f"{NOT_UTF8}.csv", "no such file"),
    ("empty.npy", "not a readable .npy file"),
    ("binary.npy", "not a readable .npy file"),
    ("huge-shape.npy", "but the file holds"),
]
TRAJECTORIES = {  # command -> its arguments around the batch file
    "pose": ["pose", str(PLANAR), "--configs"],
    "export": ["export", str(PLANAR), "-o", "out/f%02d.glb", "--trajectory"],
    "view": ["view", str(PLANAR), "--html", "out/v.html", "--trajectory"],
}


@pytest.mark.parametrize(("batch", "says"), BATCHES, ids=[case_id(b) for b, _ in BATCHES])
@pytest.mark.parametrize("command", list(TRAJECTORIES))
def test_a_hostile_batch_is_one_line(
    hostile: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], command: str, batch: str, says: str
) -> None:
    """The two csv module errors (a bare CR, a field over 131,072 characters) were tracebacks."""
    monkeypatch.chdir(hostile)
    code = main([*TRAJECTORIES[command], batch])
    out, err = capsys.readouterr()
    assert_one_line(code, out, err, 2, command)
    assert says in err, err
    assert not (hostile / "out").exists() or not os.listdir(hostile / "out")


PARQUETS = [
    ("garbage.parquet", "not a readable Parquet file"),
    ("truncated.parquet", "not a readable Parquet file"),
    ("struct.parquet", "expected numbers"),
    ("text.parquet", "expected numbers"),
    (f"{LONG}.parquet", "no such file"),  # was pathlib's ENAMETOOLONG traceback
    ("folder.csv", "no Parquet files"),
]


@pytest.mark.parametrize(("batch", "says"), PARQUETS, ids=[case_id(b) for b, _ in PARQUETS])
def test_a_hostile_parquet_batch_is_one_line(
    hostile: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], batch: str, says: str
) -> None:
    monkeypatch.chdir(hostile)
    code = main(["pose", str(PLANAR), "--configs", batch, "-o", "out/"])
    out, err = capsys.readouterr()
    assert_one_line(code, out, err, 2, "pose")
    assert says in err, err
    assert not (hostile / "out").exists() or not os.listdir(hostile / "out")


OUTPUTS = [  # (arguments, exit code): an output that cannot be written
    (["pose", str(PLANAR), "--configs", "good.parquet", "-o", f"out/{LONG}.parquet"], 3),
    (["pose", str(PLANAR), "--configs", "good.parquet", "-o", f"{LONG}/"], 3),
    (["pose", str(PLANAR), "--configs", "good.parquet", "-o", "regular/x.parquet"], 3),
    (["pose", str(PLANAR), "--configs", "good.csv", "-o", f"out/{LONG}.csv"], 3),
    (["export", str(PLANAR), "-o", f"out/{LONG}.glb"], 3),
    (["view", str(PLANAR), "--html", f"out/{LONG}.html"], 3),
    (["expand", str(PLANAR), "-o", f"out/{LONG}.urdf"], 3),
    (["expand", str(PLANAR), "-o", "/dev/full"], 3),
    (["expand", str(PLANAR), "-o", "regular/x.urdf"], 2),
]


@pytest.mark.parametrize(("args", "expected"), OUTPUTS, ids=[f"{a[0]}-{case_id(a[-1])}" for a, _ in OUTPUTS])
def test_an_output_that_cannot_be_written_is_one_line(
    hostile: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], args: list[str], expected: int
) -> None:
    """A name over 255 bytes was pathlib's ENAMETOOLONG traceback (Path.is_dir raises it)."""
    monkeypatch.chdir(hostile)
    (hostile / "out").mkdir(exist_ok=True)
    (hostile / "good.csv").write_text("shoulder,elbow\n0,0\n")
    code = main(args)
    out, err = capsys.readouterr()
    assert_one_line(code, out, err, expected, args[0])
    assert not os.listdir(hostile / "out")


@pytest.mark.parametrize(("config", "says"), [("deep.toml", "nested too deeply"), ("latin-1.toml", "not UTF-8")])
def test_a_hostile_check_config_is_one_line(
    hostile: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], config: str, says: str
) -> None:
    """A pull request's kinfk.toml nested 50,000 deep was tomllib's RecursionError traceback."""
    monkeypatch.chdir(hostile)
    (hostile / "pr").mkdir(exist_ok=True)
    (hostile / "pr" / "r.urdf").write_text(PLANAR.read_text())
    (hostile / "pr" / "kinfk.toml").write_bytes((hostile / config).read_bytes())
    for args in (["check", "--config", config, str(PLANAR)], ["check", "pr"]):
        code = main(args)
        out, err = capsys.readouterr()
        assert code == 2 and one_line(err) and says in err and "Traceback" not in out, (args, out, err)


def test_non_utf8_file_names_in_sarif_and_the_page(
    hostile: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """A file name whose bytes are not UTF-8 was a UnicodeEncodeError traceback in SARIF (its URI)
    and in view (msgpack refused the page's file name); the URI holds the bytes, %-encoded."""
    monkeypatch.chdir(hostile)
    (hostile / "names").mkdir(exist_ok=True)
    (hostile / "names" / f"{NOT_UTF8}.urdf").write_bytes((hostile / "latin-1.urdf").read_bytes())
    (hostile / "names" / f"ok{NOT_UTF8}.urdf").write_text(PLANAR.read_text())
    assert main(["check", "--format", "sarif", "names"]) == 1
    out, err = capsys.readouterr()
    assert "%FF%FE.urdf" in out and "Traceback" not in err, err
    assert main(["view", f"names/ok{NOT_UTF8}.urdf", "-q", "shoulder=0", "-q", "elbow=0", "--html", "page.html"]) == 0
    assert (hostile / "page.html").stat().st_size > 0
    capsys.readouterr()


# Run in a process of its own, stdin closed: a FIFO given as FILE must not wait for a writer, and
# `-` (stdin) with no stdin is one line. One process for every case (main() in turn), with a timeout.
WORKER = """
import contextlib, io, json, os, sys
from kinfk.cli import main
from kinfk.data import configs as config_source
results = []
for argv in json.loads(sys.argv[1]):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(argv)
    results.append([argv, code, out.getvalue(), err.getvalue()])
os.write(1, json.dumps(results).encode())
"""


def test_fifos_and_a_closed_stdin_never_hang(hostile: Path) -> None:
    cases = [[command, "fifo.urdf", *args] for command, args in COMMANDS.items()]
    cases += [[command, "-", *args] for command, args in COMMANDS.items()]
    cases += [
        ["pose", str(PLANAR), "--configs", "fifo.csv"],
        ["pose", str(PLANAR), "--configs", "fifo.npy"],
        ["pose", str(PLANAR), "--configs", "fifo.parquet", "-o", "out/"],
        ["export", str(PLANAR), "--trajectory", "fifo.csv", "-o", "out/f%02d.glb"],
        ["check", "--config", "fifo.toml", str(PLANAR)],
    ]
    done = subprocess.run(
        [sys.executable, "-c", WORKER, json.dumps(cases)],
        cwd=hostile, capture_output=True, text=True, timeout=WAIT_S, preexec_fn=lambda: os.close(0),
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    results = json.loads(done.stdout)
    assert len(results) == len(cases)
    for argv, code, out, err in results:
        assert_one_line(code, out, err, {1, 2}, argv[0])
    config = subprocess.run(
        [sys.executable, "-m", "kinfk", "check", "fifo-config"], cwd=hostile, capture_output=True, text=True, timeout=WAIT_S
    )  # a FIFO named kinfk.toml beside the robots is no config file: not read, not waited for
    assert config.returncode == 0, config.stderr


def test_a_batch_too_large_for_memory_is_one_line_naming_it(
    hostile: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """A CSV line of gigabytes ends in a MemoryError where the chunk is read (raised here in its
    place: a real one needs gigabytes of disk); it names the file, as the Parquet bomb's does."""
    monkeypatch.chdir(hostile)
    (hostile / "good.csv").write_text("shoulder,elbow\n0,0\n")

    def no_memory(self: object, rows: object) -> None:
        raise MemoryError

    monkeypatch.setattr(config_source.ConfigSource, "_parse", no_memory)
    code = main(["pose", str(PLANAR), "--configs", "good.csv", "-o", "x.csv"])
    err = capsys.readouterr().err
    assert code == 2 and one_line(err) and "good.csv: a chunk of 16384 rows does not fit in memory" in err, err
    assert not [name for name in os.listdir(hostile) if name.startswith("x.csv")]  # nor a partial


@pytest.mark.parametrize(
    ("error", "says"),
    [
        (OSError(36, "File name too long", "a" * 300), "kinfk: " + "a" * 300 + ": File name too long\n"),
        (OSError(40, "Too many levels of symbolic links", f"x\n{NOT_UTF8}"), "kinfk: x\\n\\udcff\\udcfe: Too many levels"),
        (MemoryError(), "kinfk: out of memory: the input is too large"),
    ],
    ids=["oserror", "oserror-name-escaped", "memoryerror"],
)
def test_an_unforeseen_oserror_or_memoryerror_is_still_one_line(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], error: BaseException, says: str
) -> None:
    """main's last resort: every known place turns these into a KinfkError; one nobody foresaw
    (a system error from a library, say) is one line, exit code 2, its file name escaped."""
    from kinfk.cli.commands import tree

    def fails(args: object) -> int:
        raise error

    monkeypatch.setattr(tree, "run", fails)
    code = main(["tree", str(PLANAR)])
    err = capsys.readouterr().err
    assert code == 2 and one_line(err) and says in err, err
