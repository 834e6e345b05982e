"""``kinfk pose`` batches when something fails: unreadable inputs, impossible .npy headers, outputs
that cannot be written, signals mid-batch, and what the outputs must never hold.

Each failure is one stderr line starting ``kinfk: `` that names the file, a documented exit code
(2 bad usage, 3 the output cannot be written, 128 + N stopped by signal N), no traceback, and the
output folder listed afterwards holds nothing new. Signals and stdout go through a real process.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import re
import resource
import shutil
import signal
import stat
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

import kinfk.cli
from kinfk.cli import main, output
from kinfk.numbers import NUMBER_TEXT
from kinfk.urdf.safexml import NUMBERS

from conftest import REPO, ROBOTS, one_line

UR5 = str(ROBOTS / "ur5.urdf")
PLANAR = str(ROBOTS / "planar_2r.urdf")  # l1 = 1.0, l2 = 0.5 along x, both joints about z
UR5_JOINTS = "shoulder_pan_joint,shoulder_lift_joint,elbow_joint,wrist_1_joint,wrist_2_joint,wrist_3_joint"
N_SLOW = 2_000_000  # rows in the batches that are stopped mid-way (tens of seconds of CSV output)
WAIT_S = 60.0  # at most this long for a partial file to appear (a bound, not a timing assertion)
BIG = 1.7e308  # two prismatic joints of this value overflow to inf along x


def run(*args: str, **kwargs: object) -> subprocess.CompletedProcess[str]:
    """``python -m kinfk ARGS`` as a real process from the repository root."""
    options: dict = {"capture_output": True, "text": True, "cwd": REPO, "timeout": 120} | kwargs
    if "stdout" in kwargs:
        options.pop("capture_output")
        options["stderr"] = subprocess.PIPE
    return subprocess.run([sys.executable, "-m", "kinfk", *args], **options)


def assert_failed(code: int, err: str, expected_code: int, file: str | Path, needle: str = "") -> None:
    assert code == expected_code, err
    assert one_line(err), err
    assert str(file) in err and needle in err, err


def listing(folder: Path) -> list[str]:
    return sorted(os.listdir(folder))


def npy_file(path: Path, header: str, data: bytes) -> Path:
    """A version 1.0 .npy file with this header dictionary text and these data bytes."""
    text = header.encode("latin1")
    text += b" " * (-(10 + len(text) + 1) % 64) + b"\n"  # numpy's padding: data aligned to 64 bytes
    path.write_bytes(b"\x93NUMPY\x01\x00" + len(text).to_bytes(2, "little") + text + data)
    return path


@pytest.fixture
def slow_batch(tmp_path: Path) -> Iterator[tuple[Path, Path]]:
    """(configs, output): N_SLOW ur5 configurations to CSV, which takes long enough to stop mid-way
    (the 96 MB input is removed afterwards, not kept with pytest's last runs)."""
    configs = tmp_path / "qs.npy"
    np.save(configs, np.zeros((N_SLOW, 6)))
    yield configs, tmp_path / "out.csv"
    configs.unlink()


def wait_for_partial(process: subprocess.Popen, folder: Path) -> str:
    """The name of the partial output once it exists and has data (the batch is under way)."""
    deadline = time.monotonic() + WAIT_S
    name = f"out.csv{output.PARTIAL}{process.pid}"
    while time.monotonic() < deadline:
        assert process.poll() is None, process.communicate()
        if (folder / name).exists() and (folder / name).stat().st_size > 0:
            return name
        time.sleep(0.05)
    raise AssertionError(f"{name} did not appear in {listing(folder)}")


def kinfk_process(*args: str, ignore: signal.Signals | None = None) -> subprocess.Popen:
    """A running ``kinfk ARGS`` with default signal dispositions (a test run from a background job
    would otherwise pass on an ignored SIGINT), except ``ignore``, ignored as ``nohup`` does."""

    def dispositions() -> None:
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
            signal.signal(sig, signal.SIG_IGN if sig == ignore else signal.SIG_DFL)

    command = [sys.executable, "-m", "kinfk", *args]
    return subprocess.Popen(command, cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, preexec_fn=dispositions)


# --- inputs that cannot be read -------------------------------------------------------------------
CSV_INPUTS = [  # (content, line named, needle)
    pytest.param("shoulder,elbow\n0.1,0.2\n".encode("utf-16"), 1, "UTF-16", id="utf-16"),
    pytest.param("shoulder,elbow\n0.1,0.2\n".encode("utf-16-le"), 1, "UTF-16", id="utf-16-no-bom"),
    pytest.param("sh\xe9ulder,elbow\n0.1,0.2\n".encode("latin-1"), 1, "not UTF-8", id="latin-1-header"),
    pytest.param("shoulder,elbow\n0.1,0.2\n0.3,0.4\xb0\n".encode("latin-1"), 3, "'0.4\\xb0' is not a number", id="latin-1-row"),
    pytest.param(b"shoulder,elbow\n0.1,1_0\n", 2, "'1_0' is not a number", id="underscore"),
    pytest.param("shoulder,elbow\n0.1,\u0663\n".encode(), 2, "'\u0663' is not a number", id="arabic-indic-digit"),
    pytest.param("shoulder,elbow\n\uff11,0.2\n".encode(), 2, "'\uff11' is not a number", id="fullwidth-digit"),
    pytest.param(b"shoulder,elbow\n0.1,0x1\n", 2, "'0x1' is not a number", id="hex"),
    pytest.param(b"shoulder,elbow\n0.1,\x1b[2J\n", 2, "'\\x1b[2J' is not a number", id="escape-sequence-shown-escaped"),
]


@pytest.mark.parametrize(("content", "line", "needle"), CSV_INPUTS)
@pytest.mark.parametrize("out_suffix", [".csv", ".npy", ".jsonl"])
def test_unreadable_csv_is_one_line_naming_file_and_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], content: bytes, line: int, needle: str, out_suffix: str
) -> None:
    configs = tmp_path / "qs.csv"
    configs.write_bytes(content)
    code = main(["pose", PLANAR, "--configs", str(configs), "-o", str(tmp_path / f"out{out_suffix}")])
    assert_failed(code, capsys.readouterr().err, 2, f"{configs}:{line}: ", needle)
    assert listing(tmp_path) == ["qs.csv"]


def test_unreadable_csv_through_a_subprocess(tmp_path: Path) -> None:
    configs = tmp_path / "qs.csv"
    configs.write_bytes("shoulder,elbow\n0.1,0.2\n".encode("utf-16"))
    result = run("pose", PLANAR, "--configs", str(configs), "-o", str(tmp_path / "out.npy"))
    assert_failed(result.returncode, result.stderr, 2, f"{configs}:1: ", "UTF-16")
    assert result.stdout == "" and listing(tmp_path) == ["qs.csv"]


def test_plain_numbers_in_every_accepted_form(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # shoulder = 0 and elbow = pi/2 put the tool at (l1, l2, 0) = (1, 0.5, 0), however the 0 is spelled.
    configs = tmp_path / "qs.csv"
    zeros = ["0", "0.", ".0", "+0", "-0e0", "0E+5", " 0 ", "0\r"]
    configs.write_text("shoulder,elbow\n" + "".join(f"{z},{math.pi / 2!r}\n" for z in zeros))
    assert main(["pose", PLANAR, "--configs", str(configs)]) == 0
    rows = list(csv.reader(io.StringIO(capsys.readouterr().out)))[1:]
    assert len(rows) == len(zeros)
    for row in rows:
        assert [float(v) for v in row[:3]] == pytest.approx([1.0, 0.5, 0.0], abs=1e-15)


SAMPLES = [
    "0",
    "1.",
    ".5",
    "-1.5e-3",
    "+2E+4",
    "inf",
    "-Infinity",
    "nan",
    "1_0",
    "\u0663",
    "\uff11",
    "0x1",
    "1e",
    "e1",
    ".",
    "--1",
    "1 2",
    "",
]


@pytest.mark.parametrize("text", SAMPLES)
def test_number_grammar_is_the_urdf_readers(text: str) -> None:
    urdf_takes = bool(NUMBERS.fullmatch(text)) and len(text.split()) == 1
    assert bool(NUMBER_TEXT.fullmatch(text)) == urdf_takes


@pytest.mark.parametrize("value", ["1_0", "\u0663", "\uff11deg", "0x1", "1e", "30 degrees"])
def test_q_refuses_what_the_urdf_reader_refuses(capsys: pytest.CaptureFixture[str], value: str) -> None:
    assert main(["pose", PLANAR, "-q", f"elbow={value}"]) == 2
    err = capsys.readouterr().err
    assert one_line(err) and err == f"kinfk: -q elbow={value}: '{value}' is not a number; expected e.g. 0.5 or 30deg\n"


@pytest.mark.parametrize("value", ["90deg", " 90 deg", f"{math.pi / 2!r}", "1.5707963267948966e0"])
def test_q_plain_numbers_and_deg(capsys: pytest.CaptureFixture[str], value: str) -> None:
    assert main(["pose", PLANAR, "-q", "shoulder=0.", "-q", f"elbow={value}", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["poses"]["tool"]["xyz"] == pytest.approx([1.0, 0.5, 0.0], abs=1e-15)


def test_40000_duplicate_header_names_is_one_short_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    configs = tmp_path / "qs.csv"
    configs.write_text(",".join(["elbow"] * 40_000) + "\n" + ",".join(["0"] * 40_000) + "\n")
    assert main(["pose", PLANAR, "--configs", str(configs), "-o", str(tmp_path / "out.csv")]) == 2
    err = capsys.readouterr().err
    assert err == f"kinfk: {configs}:1: joint 'elbow' appears twice in the header (columns 1 and 2)\n"
    assert listing(tmp_path) == ["qs.csv"]


def test_quoted_header_names_are_read_as_csv(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    configs = tmp_path / "qs.csv"
    configs.write_text('"elbow", "shoulder"\n1.5707963267948966,0\n')
    assert main(["pose", PLANAR, "--configs", str(configs)]) == 0
    row = capsys.readouterr().out.splitlines()[1].split(",")
    assert [float(v) for v in row[:3]] == pytest.approx([1.0, 0.5, 0.0], abs=1e-15)


# --- .npy headers ---------------------------------------------------------------------------------
GOOD = "{'descr': '<f8', 'fortran_order': False, 'shape': (3, 2), }"
ZEROS = bytes(3 * 2 * 8)
NPY_INPUTS = [  # (header text, data bytes, needle)
    pytest.param(GOOD.replace("(3, 2)", "(-5, 2)"), ZEROS, "impossible shape (-5, 2)", id="negative-rows"),
    pytest.param(GOOD.replace("(3, 2)", "(3, -2)"), ZEROS, "impossible shape (3, -2)", id="negative-width"),
    pytest.param(GOOD.replace("(3, 2)", "(True, 2)"), ZEROS, "impossible shape (True, 2)", id="bool-dim"),
    pytest.param(GOOD.replace("(3, 2)", "(2.5, 2)"), ZEROS, "shape is not valid", id="float-dim"),
    pytest.param(GOOD.replace("(3, 2)", "(3, 3)"), ZEROS, "expected (N, 2)", id="wrong-dof"),
    pytest.param(GOOD.replace("(3, 2)", "(6,)"), ZEROS, "expected (N, 2)", id="one-dimensional"),
    pytest.param(GOOD.replace("<f8", "|O"), ZEROS, "dtype object", id="object-dtype"),
    pytest.param(GOOD.replace("<f8", "<U2"), bytes(3 * 2 * 8), "dtype <U2", id="string-dtype"),
    pytest.param(GOOD.replace("False", "True"), ZEROS, "Fortran order", id="fortran-order"),
    pytest.param(GOOD, ZEROS[:-8], "holds 40 bytes", id="data-too-short"),
    pytest.param(GOOD, ZEROS + bytes(8), "holds 56 bytes", id="data-too-long"),
    pytest.param(GOOD.replace("(3, 2)", "(10**9, 2)"), ZEROS, "not a readable .npy file", id="expression-in-header"),
    pytest.param("{'descr': '<f8', 'fortran_order': False, 'shape': (3, 2), 'x': 1}", ZEROS, "correct keys", id="extra-key"),
    pytest.param("[1, 2]", ZEROS, "not a dictionary", id="not-a-dict"),
    pytest.param("{" + " " * 20_000 + "}", ZEROS, "is large", id="huge-header"),
]


@pytest.mark.parametrize(("header", "data", "needle"), NPY_INPUTS)
def test_impossible_npy_header_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], header: str, data: bytes, needle: str
) -> None:
    configs = npy_file(tmp_path / "qs.npy", header, data)
    code = main(["pose", PLANAR, "--configs", str(configs), "-o", str(tmp_path / "out.npy")])
    err = capsys.readouterr().err
    assert_failed(code, err, 2, f"{configs}: ", needle)
    assert "object at 0x" not in err and "allow_pickle" not in err
    assert listing(tmp_path) == ["qs.npy"]


def test_the_hand_made_npy_header_is_valid(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    q = np.array([[0.0, math.pi / 2]] * 3)
    configs = npy_file(tmp_path / "qs.npy", GOOD, q.astype("<f8").tobytes())
    assert np.array_equal(np.load(configs), q)
    assert main(["pose", PLANAR, "--configs", str(configs), "-o", str(tmp_path / "out.npy")]) == 0
    np.testing.assert_allclose(np.load(tmp_path / "out.npy")[:, 0, :3, 3], [[1.0, 0.5, 0.0]] * 3, rtol=0, atol=1e-15)


class _Mkdir:
    """Unpickling this creates the folder ``path``: proof that a file was unpickled."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def __reduce__(self) -> tuple:
        return (os.mkdir, (str(self.path),))


def test_npy_is_never_unpickled(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    marker = tmp_path / "unpickled"
    configs = tmp_path / "qs.npy"
    np.save(configs, np.array([[_Mkdir(marker), 0.0]], dtype=object), allow_pickle=True)
    np.load(configs, allow_pickle=True)  # the payload works, when unpickled
    marker.rmdir()
    code = main(["pose", PLANAR, "--configs", str(configs)])
    assert_failed(code, capsys.readouterr().err, 2, configs, "dtype object")
    assert not marker.exists()


# --- outputs that cannot be written ---------------------------------------------------------------
def test_output_a_folder_is_usage(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    configs = tmp_path / "qs.csv"
    configs.write_text("shoulder,elbow\n0,0\n")
    (tmp_path / "out.csv").mkdir()
    code = main(["pose", PLANAR, "--configs", str(configs), "-o", str(tmp_path / "out.csv")])
    assert_failed(code, capsys.readouterr().err, 2, tmp_path / "out.csv", "is a folder")
    assert listing(tmp_path) == ["out.csv", "qs.csv"] and listing(tmp_path / "out.csv") == []


@pytest.fixture
def read_only_folder(tmp_path: Path) -> Iterator[Path]:
    """A folder no file can be created in. Root ignores mode 0555, so as root the folder is made
    immutable (chattr +i), which binds root too; skipped where the file system cannot do that."""
    folder = tmp_path / "ro"
    folder.mkdir()
    if os.geteuid() == 0:
        if not shutil.which("chattr") or subprocess.run(["chattr", "+i", str(folder)], capture_output=True).returncode:
            pytest.skip("running as root, where mode 0555 is not enforced, and chattr +i is not available here")
        try:
            yield folder
        finally:
            subprocess.run(["chattr", "-i", str(folder)], check=True)
    else:
        folder.chmod(0o555)
        try:
            yield folder
        finally:
            folder.chmod(0o755)


def test_read_only_folder_exits_3(tmp_path: Path, read_only_folder: Path) -> None:
    configs = tmp_path / "qs.csv"
    configs.write_text("shoulder,elbow\n0,0\n")
    out = read_only_folder / "out.npy"
    result = run("pose", PLANAR, "--configs", str(configs), "-o", str(out))
    assert_failed(result.returncode, result.stderr, 3, f"kinfk: {out}: cannot write: ")
    assert listing(read_only_folder) == []


def test_output_under_a_file_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    configs = tmp_path / "qs.csv"
    configs.write_text("shoulder,elbow\n0,0\n")
    code = main(["pose", PLANAR, "--configs", str(configs), "-o", str(configs / "out.csv")])
    assert_failed(code, capsys.readouterr().err, 2, configs, "no such folder")
    assert listing(tmp_path) == ["qs.csv"]


@pytest.mark.parametrize("flags", [[], ["--json"]], ids=["csv", "jsonl"])
def test_batch_to_a_full_stdout_exits_3(tmp_path: Path, flags: list[str]) -> None:
    configs = tmp_path / "qs.npy"
    np.save(configs, np.zeros((1000, 2)))
    with open("/dev/full", "w") as full:
        result = run("pose", PLANAR, "--configs", str(configs), *flags, stdout=full)
    assert result.returncode == 3
    assert result.stderr == "kinfk: stdout: cannot write: No space left on device\n"
    assert listing(tmp_path) == ["qs.npy"]


@pytest.mark.parametrize("flags", [[], ["--json"], ["--csv"]], ids=["text", "json", "csv"])
def test_one_configuration_to_a_full_stdout_exits_3(flags: list[str]) -> None:
    with open("/dev/full", "w") as full:  # a few hundred bytes: the error shows only at the last flush
        result = run("pose", PLANAR, "-q", "shoulder=0", "-q", "elbow=0", *flags, stdout=full)
    assert result.returncode == 3
    assert result.stderr == "kinfk: stdout: cannot write: No space left on device\n"


def test_output_on_a_full_disk_exits_3_and_leaves_the_device(tmp_path: Path) -> None:
    configs = tmp_path / "qs.npy"
    np.save(configs, np.zeros((1000, 2)))
    out = tmp_path / "out.csv"
    out.symlink_to("/dev/full")  # an existing device is written in place, not renamed over
    result = run("pose", PLANAR, "--configs", str(configs), "-o", str(out))
    assert_failed(result.returncode, result.stderr, 3, f"kinfk: {out}: cannot write: No space left on device")
    assert listing(tmp_path) == ["out.csv", "qs.npy"] and stat.S_ISCHR(os.stat("/dev/full").st_mode)


@pytest.mark.parametrize("out_suffix", [".csv", ".npy", ".jsonl"])
def test_output_over_the_file_size_limit_exits_3_and_removes_the_partial(tmp_path: Path, out_suffix: str) -> None:
    # RLIMIT_FSIZE makes write() fail (EFBIG; Python ignores SIGXFSZ) part-way into a regular file,
    # as a full disk does, for root too.
    configs = tmp_path / "qs.npy"
    np.save(configs, np.zeros((20_000, 2)))
    out = tmp_path / f"out{out_suffix}"
    limit = 64 * 1024  # the input is 320 kB, read only: the limit applies to writing

    def limit_file_size() -> None:
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    result = run("pose", PLANAR, "--configs", str(configs), "-o", str(out), preexec_fn=limit_file_size)
    assert_failed(result.returncode, result.stderr, 3, f"kinfk: {out}: cannot write: File too large")
    assert listing(tmp_path) == ["qs.npy"]


def test_closed_pipe_is_not_an_error(slow_batch: tuple[Path, Path]) -> None:
    configs, _ = slow_batch
    process = kinfk_process("pose", UR5, "--configs", str(configs))  # `kinfk pose ... | head -1`
    assert process.stdout is not None and process.stderr is not None
    assert process.stdout.readline().startswith("tool0.x,")
    process.stdout.close()
    assert process.wait(timeout=120) == 0
    assert process.stderr.read() == ""


@pytest.mark.parametrize("umask", [0o022, 0o077, 0o002], ids=lambda m: f"umask-{m:03o}")
@pytest.mark.parametrize("out_suffix", [".csv", ".npy", ".jsonl"])
def test_output_mode_follows_the_umask(tmp_path: Path, capsys: pytest.CaptureFixture[str], umask: int, out_suffix: str) -> None:
    configs = tmp_path / "qs.csv"
    configs.write_text("shoulder,elbow\n0,0\n")
    out = tmp_path / f"out{out_suffix}"
    previous = os.umask(umask)
    try:
        assert main(["pose", PLANAR, "--configs", str(configs), "-o", str(out)]) == 0
    finally:
        os.umask(previous)
    assert stat.S_IMODE(out.stat().st_mode) == 0o666 & ~umask


# --- signals mid-batch ----------------------------------------------------------------------------
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGHUP, signal.SIGINT], ids=lambda s: s.name)
def test_signal_mid_batch_removes_the_partial_output(tmp_path: Path, slow_batch: tuple[Path, Path], sig: signal.Signals) -> None:
    configs, out = slow_batch
    process = kinfk_process("pose", UR5, "--configs", str(configs), "-o", str(out))
    wait_for_partial(process, tmp_path)
    process.send_signal(sig)
    _, err = process.communicate(timeout=120)
    assert process.returncode == 128 + sig
    expected = "interrupted (SIGINT)" if sig == signal.SIGINT else f"stopped by {sig.name}"
    assert err == f"kinfk: {expected}\n"
    assert listing(tmp_path) == ["qs.npy"]


def test_an_ignored_sighup_stays_ignored(tmp_path: Path, slow_batch: tuple[Path, Path]) -> None:
    configs, out = slow_batch
    process = kinfk_process("pose", UR5, "--configs", str(configs), "-o", str(out), ignore=signal.SIGHUP)  # nohup kinfk ...
    partial = wait_for_partial(process, tmp_path)
    process.send_signal(signal.SIGHUP)
    size = (tmp_path / partial).stat().st_size
    while (tmp_path / partial).stat().st_size == size:  # still writing after the hangup
        assert process.poll() is None, process.communicate()
        time.sleep(0.05)
    process.send_signal(signal.SIGTERM)
    _, err = process.communicate(timeout=120)
    assert process.returncode == 128 + signal.SIGTERM and err == "kinfk: stopped by SIGTERM\n"
    assert listing(tmp_path) == ["qs.npy"]


def test_kill_9_leaves_a_visible_partial_that_the_next_run_removes(
    tmp_path: Path, slow_batch: tuple[Path, Path], capsys: pytest.CaptureFixture[str]
) -> None:
    configs, out = slow_batch
    process = kinfk_process("pose", UR5, "--configs", str(configs), "-o", str(out))
    partial = wait_for_partial(process, tmp_path)
    process.kill()
    process.communicate(timeout=120)
    assert listing(tmp_path) == sorted(["qs.npy", partial]) and not partial.startswith(".")
    small = tmp_path / "small.csv"
    small.write_text(UR5_JOINTS + "\n" + "0,0,0,0,0,0\n")
    assert main(["pose", UR5, "--configs", str(small), "-o", str(out)]) == 0
    assert listing(tmp_path) == ["out.csv", "qs.npy", "small.csv"]
    assert len(out.read_text().splitlines()) == 2


def test_a_live_runs_partial_is_left_alone(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    configs = tmp_path / "qs.csv"
    configs.write_text("shoulder,elbow\n0,0\n")
    live = tmp_path / f"out.csv{output.PARTIAL}{os.getppid()}"  # pytest's parent: alive, not this process
    dead = tmp_path / f"out.csv{output.PARTIAL}{dead_pid()}"
    other = tmp_path / f"other.csv{output.PARTIAL}{dead_pid()}"  # another output's: not this run's to remove
    for path in (live, dead, other):
        path.write_text("partial")
    assert main(["pose", PLANAR, "--configs", str(configs), "-o", str(tmp_path / "out.csv")]) == 0
    assert listing(tmp_path) == sorted(["out.csv", live.name, other.name, "qs.csv"])


def dead_pid() -> int:
    """The PID of a process that has exited (and been reaped)."""
    process = subprocess.Popen([sys.executable, "-c", ""])
    process.wait()
    return process.pid


# --- what outputs hold ----------------------------------------------------------------------------
ODD_NAMES_URDF = """<robot name="odd">
<link name="base"/><link name="=cmd()"/><link name="a,b"/><link name="q&quot;uote"/><link name="@sum"/>
<joint name="x1" type="prismatic"><parent link="base"/><child link="=cmd()"/><axis xyz="1 0 0"/>
<limit lower="0" upper="1" effort="1" velocity="1"/></joint>
<joint name="x2" type="prismatic"><parent link="=cmd()"/><child link="a,b"/><axis xyz="1 0 0"/>
<limit lower="0" upper="1" effort="1" velocity="1"/></joint>
<joint name="f1" type="fixed"><parent link="a,b"/><child link="q&quot;uote"/></joint>
<joint name="f2" type="fixed"><parent link="base"/><child link="@sum"/></joint>
</robot>
"""
ODD_LINKS = ("=cmd()", "a,b", 'q"uote', "@sum")
CELLS = {"=cmd()": "'=cmd()", "a,b": "a,b", 'q"uote': 'q"uote', "@sum": "'@sum"}  # as a CSV reader reads them


@pytest.fixture
def odd_robot(tmp_path: Path) -> Path:
    path = tmp_path / "odd.urdf"
    path.write_text(ODD_NAMES_URDF)
    return path


def link_args() -> list[str]:
    return [arg for link in ODD_LINKS for arg in ("--link", link)]


def test_batch_csv_quotes_names_and_defuses_formulas(tmp_path: Path, odd_robot: Path, capsys: pytest.CaptureFixture[str]) -> None:
    configs = tmp_path / "qs.csv"
    configs.write_text("x1,x2\n0.25,0.5\n")
    out = tmp_path / "out.csv"
    assert main(["pose", str(odd_robot), "--configs", str(configs), *link_args(), "-o", str(out)]) == 0
    header, row = list(csv.reader(io.StringIO(out.read_text(), newline="")))
    assert header == [f"{CELLS[link]}.{c}" for link in ODD_LINKS for c in ("x", "y", "z", "qw", "qx", "qy", "qz")]
    assert out.read_text().splitlines()[0].startswith("'=cmd().x,'=cmd().y,")
    assert '"a,b.x"' in out.read_text() and '"q""uote.x"' in out.read_text()
    assert [float(row[7 * k]) for k in range(4)] == [0.25, 0.75, 0.75, 0.0]  # x of each link


def test_one_configuration_csv_quotes_names_and_defuses_formulas(odd_robot: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["pose", str(odd_robot), "-q", "x1=0.25", "-q", "x2=0.5", *link_args(), "--csv"]) == 0
    rows = list(csv.reader(io.StringIO(capsys.readouterr().out, newline="")))
    assert [r[0] for r in rows[1:]] == [CELLS[link] for link in ODD_LINKS]
    assert [float(r[1]) for r in rows[1:]] == [0.25, 0.75, 0.75, 0.0]


def strict_json(text: str) -> object:
    def refuse(constant: str) -> None:
        raise AssertionError(f"{constant} is not JSON")

    return json.loads(text, parse_constant=refuse)


def test_batch_json_holds_null_for_an_overflowing_pose(
    tmp_path: Path, odd_robot: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    configs = tmp_path / "qs.csv"
    configs.write_text(f"x1,x2\n{BIG!r},{BIG!r}\n0.25,0.5\n")
    out = tmp_path / "out.jsonl"
    assert main(["pose", str(odd_robot), "--configs", str(configs), *link_args(), "-o", str(out)]) == 0
    first, second = (strict_json(line) for line in out.read_text().splitlines())
    assert first["poses"]["=cmd()"]["xyz"] == [BIG, 0.0, 0.0]  # type: ignore[index]
    assert first["poses"]["a,b"] == {"xyz": [None, 0.0, 0.0], "quat_wxyz": [1.0, 0.0, 0.0, 0.0]}  # type: ignore[index]
    assert second["poses"]["a,b"]["xyz"] == [0.75, 0.0, 0.0]  # type: ignore[index]


def test_one_configuration_json_holds_null_for_an_overflowing_pose(odd_robot: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["pose", str(odd_robot), "-q", f"x1={BIG!r}", "-q", f"x2={BIG!r}", "--link", "a,b", "--json"]) == 0
    record = strict_json(capsys.readouterr().out)["poses"]["a,b"]  # type: ignore[index]
    assert record["xyz"] == [None, 0.0, 0.0] and record["matrix"][0] == [1.0, 0.0, 0.0, None]


# --- documentation --------------------------------------------------------------------------------
def test_exit_codes_are_documented(capsys: pytest.CaptureFixture[str]) -> None:
    for argv in (["--help"], ["pose", "--help"]):
        with pytest.raises(SystemExit):
            main(argv)
        text = re.sub(r"\s+", " ", capsys.readouterr().out)
        assert "3 the output cannot be written" in text and "143" in text, argv
    assert "3 the output cannot be written" in re.sub(r"\s+", " ", kinfk.cli.__doc__ or "")
