"""Time and memory linear in the input (issue 22, class 4): small hostile files cannot stall a check.

Each attack runs in a real process capped at ``CAP_BYTES`` of address space and killed at a
timeout the old code ran far past (measured on the code before this file, kinfk 9168be5: cubic
and quadratic resolvers, memory growing by hundreds of bytes per byte of input, N xacro files that
each ran to their limit; the figures are in docs/performance.md). Peak memory is read in the process itself (``VmHWM`` after the
imports, then after the check), per byte of the file checked.
"""

from __future__ import annotations

import difflib
import itertools
import json
import resource
import subprocess
import sys
import time
from pathlib import Path

import pytest

import kinfk.check.engine
from kinfk.check import check_file
from kinfk.check.engine import run_deadline
from kinfk.cli import main
from kinfk.errors import CloseMatches
from kinfk.urdf.findings import MAX_PER_RULE

from conftest import REPO, one_line

CAP_BYTES = 2 * 1024**3  # address space of the checking process
SEARCH_TIMEOUT_S = 30  # a misspelt name among 40,000 long similar ones: 7 s now, 54 s with the old search
TIMEOUT_S = 60  # generous: each file below is checked in a few seconds; the old code took minutes
BYTES_PER_BYTE = 64  # peak memory over the file's size: libxml2's tree takes about 50 (an element and a text node)
NS = 'xmlns:xacro="http://www.ros.org/wiki/xacro"'
LIMIT = '<limit lower="-1" upper="1" effort="1" velocity="1"/>'

# Runs check_file in the child and writes what it measured: seconds, peak memory over the imports,
# and the findings.
# VmHWM, not ru_maxrss: ru_maxrss starts from the parent's resident set at the fork (conftest.PEAK_LAUNCHER).
CHILD = """
import json, sys, time
from kinfk.check import check_file
def peak():
    with open("/proc/self/status") as status:
        return int(next(line for line in status if line.startswith("VmHWM:")).split()[1]) * 1024
before = peak()
start = time.monotonic()
found = check_file(sys.argv[1])
seconds = time.monotonic() - start
after = peak()
rows = [[f.code, f.location.line, f.message, f.blocking] for f in found]
json.dump({"seconds": seconds, "grew_bytes": after - before, "findings": rows}, open(sys.argv[2], "w"))
"""


def checked(path: Path) -> dict:
    """What the child measured checking ``path`` under the caps (fails the test at the timeout)."""

    def cap() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (CAP_BYTES, CAP_BYTES))

    out = path.with_suffix(".json")
    try:
        subprocess.run(
            [sys.executable, "-c", CHILD, str(path), str(out)], cwd=REPO, check=True, timeout=TIMEOUT_S, preexec_fn=cap
        )
    except subprocess.TimeoutExpired:
        pytest.fail(f"checking {path.name} ({path.stat().st_size} bytes) took over {TIMEOUT_S} s")
    return json.loads(out.read_text())


def codes(result: dict) -> dict[str, int]:
    counted: dict[str, int] = {}
    for code, *_ in result["findings"]:
        counted[code] = counted.get(code, 0) + 1
    return counted


def links(n: int) -> str:
    return "".join(f'<link name="l{i}"/>\n' for i in range(n))


def chain(n: int, mimic: str = "", first: int = 2) -> str:
    """Joints j1..j(n-1), each from link l(i-1) to l(i); from j(first) on, ``mimic`` formatted with
    the joint before (prev) and after (next, j1 after the last)."""
    return "".join(
        f'<joint name="j{i}" type="revolute"><parent link="l{i - 1}"/><child link="l{i}"/>{LIMIT}'
        + (mimic.format(prev=i - 1, next=i % (n - 1) + 1) if i >= first else "")
        + "</joint>\n"
        for i in range(1, n)
    )


def write(tmp_path: Path, body: str, name: str = "robot.urdf") -> Path:
    path = tmp_path / name
    path.write_text(f'<robot name="r">\n{body}</robot>\n')
    return path


# --- the mimic resolver -----------------------------------------------------------------------------
def test_a_chain_of_5000_mimics_is_read_in_seconds(tmp_path: Path) -> None:
    path = write(tmp_path, links(5000) + chain(5000, '<mimic joint="j{prev}" multiplier="1" offset="0.5"/>'))
    result = checked(path)  # the old resolver: O(n^3)
    assert codes(result) == {"mimic-portability": MAX_PER_RULE + 1}  # each mimics a mimic; pinocchio refuses them
    # The fold itself: j_k = j_(k-1) + 0.5, so j_k = j1 + 0.5 (k - 1), exact in binary.
    model = kinfk.urdf.load(path)
    assert model.joint_names == ("j1",)
    assert {(m.joint, m.multiplier, m.offset) for m in (model.mimic_of["j2"], model.mimic_of["j4999"])} == {
        ("j1", 1.0, 0.5),
        ("j1", 1.0, 0.5 * 4998),
    }


def test_a_cycle_of_5000_mimics_is_named_in_bounded_findings(tmp_path: Path) -> None:
    path = write(tmp_path, links(5000) + chain(5000, '<mimic joint="j{next}"/>', first=1))  # j1 -> j2 -> ... -> j1
    result = checked(path)  # the old resolver: cubic, each finding naming every joint of the cycle
    assert codes(result) == {"mimic-cycle": MAX_PER_RULE + 1}
    first, *_ = (f for f in result["findings"] if f[1])  # line 0: the one that counts the rest
    assert first[2] == (
        "mimics a cycle: j1 -> j2 -> j3 -> j4 -> j5 -> j6 -> ... (4988 more joints) -> j4995 -> j4996 -> j4997 -> j4998 -> j4999 -> j1"
    )
    assert max(len(message) for _, _, message, _ in result["findings"]) < 400


def test_thousands_of_misspelt_names_take_bounded_hints(tmp_path: Path) -> None:
    joints = "".join(
        f'<joint name="j{i}" type="fixed"><parent link="l0"/><child link="m{i}"/></joint>\n' for i in range(1, 20_000)
    )
    result = checked(write(tmp_path, links(20_000) + joints))  # old: a difflib search of every link per name, n^2
    assert codes(result)["link-undefined"] == MAX_PER_RULE + 1
    messages = [m for code, line, m, _ in result["findings"] if code == "link-undefined" and line]
    assert messages[0] == "child link 'm1' is not defined"


def test_a_misspelt_name_still_gets_its_suggestion(tmp_path: Path) -> None:
    path = write(tmp_path, links(3) + '<joint name="j" type="fixed"><parent link="l0"/><child link="l_1"/></joint>\n')
    (found,) = [f for f in check_file(path) if f.code == "link-undefined"]
    assert found.hint == "did you mean 'l1'?"


def test_a_misspelt_joint_among_40000_long_similar_names_is_one_line_in_seconds(tmp_path: Path) -> None:
    stem = "j" * 90
    joints = "".join(
        f'<joint name="{stem}{i:06d}" type="revolute"><parent link="l{i - 1}"/><child link="l{i}"/>{LIMIT}</joint>\n'
        for i in range(1, 40_000)
    )
    path = write(tmp_path, links(40_000) + joints)
    typo = f"{stem}zzzzzz"  # the old difflib search over every name ran far past the timeout
    run = subprocess.run(
        [sys.executable, "-m", "kinfk", "pose", str(path), "-q", f"{typo}=1"],
        cwd=REPO, capture_output=True, text=True, timeout=SEARCH_TIMEOUT_S,
    )  # fmt: skip
    assert run.returncode == 2 and one_line(run.stderr), run.stderr[-300:]
    assert f"unknown joint '{typo}'" in run.stderr


def test_a_close_match_is_the_one_difflib_ranks_first() -> None:
    valid = ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint"]
    for name in ("shoulder_lift", "elbo_joint", "wrist_joint", "nothing_like_it"):
        assert CloseMatches()(name, valid, n=3, cutoff=0.5) == difflib.get_close_matches(name, valid, n=3, cutoff=0.5)
    assert CloseMatches(work=10)("elbo_joint", valid) == []  # out of budget: no suggestion, not a wrong one


# --- scans of the raw text ------------------------------------------------------------------------
def test_200000_tab_separated_origins_are_one_finding_found_in_linear_time(tmp_path: Path) -> None:
    origins = '<origin xyz="0\t0\t0"/>\n' * 200_000  # 4.4 MB; the old scan counted lines from the start each time
    path = write(tmp_path, f'<link name="a"><visual><geometry><box size="1 1 1"/></geometry>\n{origins}</visual></link>\n')
    result = checked(path)
    (separators,) = [f for f in result["findings"] if f[0] == "number-separator"]
    assert separators[1] == 3
    assert "(and 199999 more like it, lines 4, 5, 6, 7, 8, ...)" in separators[2]


def test_a_comment_of_300000_xacro_marks_is_looked_at_once(tmp_path: Path) -> None:
    comment = "<!--" + " ${x}" * 300_000 + " -->\n"  # the old test looked back to the comment's start for each mark
    result = checked(write(tmp_path, '<link name="a"/>\n' + comment))
    assert result["findings"] == []


# --- memory -----------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("label", "body"),
    [
        ("one unknown element, 800,000 times", '<link name="a"/>\n' + "<xx/>\n" * 800_000),
        ("500,000 distinct unknown elements", '<link name="a"/>\n' + "".join(f"<x{i}/>\n" for i in range(500_000))),
        ("a chain of 30,000 links", links(30_000) + chain(30_000)),
    ],
    ids=["repeated", "distinct", "chain"],
)
def test_peak_memory_is_bounded_per_byte_of_input(label: str, body: str, tmp_path: Path) -> None:
    path = write(tmp_path, body)
    result = checked(path)  # the old reader: one Finding per unknown element, about 210 bytes per byte
    per_byte = result["grew_bytes"] / path.stat().st_size
    assert per_byte < BYTES_PER_BYTE, f"{label}: {per_byte:.0f} bytes per byte of input"


def test_findings_of_one_rule_past_the_limit_are_counted_in_one(tmp_path: Path) -> None:
    count = MAX_PER_RULE + 2000
    path = write(tmp_path, '<link name="a"/>\n' + "".join(f"<x{i}/>\n" for i in range(count)))
    found = check_file(path)
    unknown = [f for f in found if f.code == "element-unknown"]
    assert len(unknown) == MAX_PER_RULE + 1
    (rest,) = [f for f in unknown if f.location.line == 0]
    first_left_out = 3 + MAX_PER_RULE  # line 1 is <robot>, line 2 the link
    assert rest.message.startswith(
        f"2000 more element-unknown findings past the first {MAX_PER_RULE} (lines {first_left_out}, {first_left_out + 1}, "
    )
    assert f"the first: <robot> has a child <x{MAX_PER_RULE}>" in rest.message
    assert rest.blocking is False and rest.severity == "warning"


# --- the whole run's time budget --------------------------------------------------------------------
def slow_xacro() -> str:
    """8,889 macro calls making 8,000 links and joints from 1.2 kB: past xacro's time limit."""
    leaf = (
        f'<link name="l${{p}}"/><joint name="j${{p}}" type="revolute"><parent link="base"/><child link="l${{p}}"/>{LIMIT}</joint>'
    )
    levels = ["d", "c", "b", "a"]
    macros = f'<xacro:macro name="d" params="p">{leaf}</xacro:macro>'
    for inner, outer in itertools.pairwise(levels):
        calls = "".join(f'<xacro:{inner} p="${{p}}{k}"/>' for k in range(10))
        macros += f'<xacro:macro name="{outer}" params="p">{calls}</xacro:macro>'
    calls = "".join(f'<xacro:a p="{k}"/>' for k in range(1, 9))
    return f'<robot {NS} name="r">\n<!-- kinfk: ignore -->\n<link name="base"/>{macros}{calls}</robot>\n'


@pytest.fixture
def slow_folder(tmp_path: Path) -> Path:
    folder = tmp_path / "urdf"
    folder.mkdir()
    for k in range(4):
        (folder / f"robot{k}.urdf.xacro").write_text(slow_xacro())
    (folder / "kinfk.toml").write_text('select = ["mass-missing"]\n')  # the pull request's own config
    return folder


def test_slow_xacro_files_share_one_budget_and_are_reported(slow_folder: Path, tmp_path: Path) -> None:
    out = tmp_path / "out.json"
    start = time.monotonic()
    with out.open("w") as stdout:
        proc = subprocess.run(
            [sys.executable, "-m", "kinfk", "check", "--time-budget", "2", "--format", "json", str(slow_folder)],
            stdout=stdout,
            stderr=subprocess.PIPE,
            text=True,
            cwd=REPO,
            timeout=TIMEOUT_S,  # each file alone runs to its 10 s limit: 40 s for the four, before
        )
    elapsed = time.monotonic() - start
    assert proc.returncode == 1, proc.stderr
    found = json.loads(out.read_text())
    assert [(Path(f["file"]).name, f["code"], f["blocking"]) for f in found] == [
        (f"robot{k}.urdf.xacro", "check-budget", False) for k in range(4)
    ]
    assert found[0]["message"] == "not checked: the run's time budget ran out while xacro expanded it"
    assert {f["message"] for f in found[1:]} == {"not checked: the run's time budget ran out before it"}
    assert elapsed < 15, f"{elapsed:.1f} s for a 2 s budget"


def test_the_default_budget_grows_with_the_input(
    slow_folder: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr(kinfk.check.engine, "BUDGET_BASE_S", 1.0)  # 10 s in a real run: one file's own limit
    start = time.monotonic()
    assert main(["check", "--no-config", str(slow_folder)]) == 1
    elapsed = time.monotonic() - start
    lines = capsys.readouterr().out.splitlines()
    assert [line.split(" ")[2] for line in lines[:4]] == ["check-budget"] * 4
    assert elapsed < 8, f"{elapsed:.1f} s for a budget of 1 s and 100 s per MB of 5 kB"
    assert run_deadline(2_000_000) - time.monotonic() == pytest.approx(1.0 + 200.0, abs=1.0)
    assert run_deadline(2_000_000, seconds=5.0) - time.monotonic() == pytest.approx(5.0, abs=1.0)


def test_a_file_past_the_deadline_is_not_read(tmp_path: Path) -> None:
    path = write(tmp_path, links(1))
    (found,) = check_file(path, deadline=time.monotonic() - 1)
    assert (found.code, found.severity, found.blocking, found.location.line) == ("check-budget", "error", False, 0)
    assert check_file(path, deadline=time.monotonic() + 60) == []


@pytest.mark.parametrize("args", [["--ignore", "check-budget"], ["--time-budget", "0"], ["--time-budget", "inf"]])
def test_the_budget_cannot_be_ignored_or_lifted(args: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    try:
        code = main(["check", *args, str(REPO / "robots" / "planar_2r.urdf")])
    except SystemExit as exit:  # argparse's own usage error
        code = int(exit.code or 0)
    assert code == 2
    assert args[1] in capsys.readouterr().err.splitlines()[-1]
