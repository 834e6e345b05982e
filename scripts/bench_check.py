"""scripts/bench.py's package rows: ``kinfk check`` over description packages, one process each,
next to pinocchio's ``buildModelFromUrdf`` (and Debian's ``check_urdf``) over the same .urdf files.

Not run on its own; ``python scripts/bench.py`` imports it (scripts/ is first on the path there).

Each package of CHECK_PACKAGES is found at an exact version: example-robot-data as installed (its
robots/ folder), the others unpacked under KINFK_BENCH_PACKAGES (a path list, as for
scripts/bench_ik.py; default /tmp/real23/pkgs), DIR/NAME holding the wheel's files and its
.dist-info. A package missing or at another version is an n/a row, never timed at that version.
"""

from __future__ import annotations

import importlib.metadata
import json
import os
import pathlib
import re
import shutil
import subprocess
import sys
import time
from typing import Any

# (distribution, version): the description packages `kinfk check` is timed over, their versions
# those of the wheels unpacked for issue 23's real-file sweep (/tmp/real23/wheels/NAME/).
CHECK_PACKAGES: tuple[tuple[str, str], ...] = (
    ("example-robot-data", "6.0.0"),  # 69 URDFs and a xacro: Panda, Talos, ANYmal, Solo, UR, ...
    ("icub-models", "3.2.0"),  # iCub humanoids, generated URDFs with many frames
    ("hello-robot-stretch-urdf", "0.1.2"),  # Stretch: mostly xacro fragments
    ("gym-ignition-models", "1.1.1"),  # Panda, iCub, pendulums for Gazebo
    ("upkie-description", "2.2.0"),  # a wheeled biped, two URDFs
    ("rtb-data", "2.0.0"),  # Robotics Toolbox's data: ROS-Industrial xacro and URDFs
    ("pybullet", "3.2.7"),  # pybullet_data: 115 URDFs, some unusual
    ("robot-properties-fingers", "2.0.2"),  # TriFinger's URDFs
)
# Folders holding unpacked description packages, DIR/DISTRIBUTION/ (bench_ik.py reads its chains there too).
PACKAGE_DIRS = [p for p in os.environ.get("KINFK_BENCH_PACKAGES", "/tmp/real23/pkgs").split(os.pathsep) if p]


def erd_robots() -> pathlib.Path:
    """example-robot-data's robots folder, from its installed distribution."""
    share = importlib.metadata.distribution("example-robot-data").locate_file("cmeel.prefix/share")
    return pathlib.Path(str(share)) / "example-robot-data" / "robots"


TIMEOUT_S = 600  # one process (kinfk check, pinocchio's loop), or one check_urdf call
# Row names, as printed.
KINFK_CHECK = "kinfk check FOLDER"  # --no-config --format json: every rule, findings counted by severity
PIN_PROCESS = "pinocchio buildModelFromUrdf, .urdf"  # every file in one process
PIN_LOOP = "  its loop alone, in that process"
CHECK_URDF = "check_urdf, .urdf, a process each"
SUMMARY = re.compile(r"kinfk check: (\d+) files?, (\d+) errors?, (\d+) warnings?, (\d+) infos?")
# Every file on stdin, one a line; prints how many pinocchio built and how long its loop took.
PIN_SCRIPT = """\
import sys, time
import pinocchio as pin
files, built = sys.stdin.read().splitlines(), 0
start = time.perf_counter()
for path in files:
    try:
        pin.buildModelFromUrdf(path)
        built += 1
    except Exception:
        pass
print(built, time.perf_counter() - start)
"""


def package_folder(name: str, version: str, erd_robots: pathlib.Path) -> pathlib.Path | str:
    """The folder whose robot files are checked, or "n/a: why" (missing, or not at ``version``)."""
    if name == "example-robot-data":
        try:
            found = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            return f"n/a: {name} is not installed (pip install {name}=={version})"
        folder = erd_robots
    else:
        folders = [pathlib.Path(d) / name for d in PACKAGE_DIRS if (pathlib.Path(d) / name).is_dir()]
        if not folders:
            return f"n/a: not found: no {name}/ in {os.pathsep.join(PACKAGE_DIRS)} (KINFK_BENCH_PACKAGES)"
        folder = folders[0]
        key = name.replace("_", "-").lower()
        found = next(
            (d.version for d in importlib.metadata.distributions(path=[str(folder)]) if d.name.replace("_", "-").lower() == key),
            "unknown (no .dist-info)",
        )
    return folder if found == version else f"n/a: {folder} is {name} {found}, the list names {version}"


def timed(cmd: list[str], cwd: pathlib.Path, stdin: str | None = None) -> tuple[float, subprocess.CompletedProcess[str]]:
    start = time.perf_counter()
    done = subprocess.run(cmd, cwd=cwd, input=stdin, capture_output=True, text=True, timeout=TIMEOUT_S)
    return time.perf_counter() - start, done


def bench_package(folder: pathlib.Path, repo: pathlib.Path, repeats: int) -> dict[str, Any]:
    """Every row for one package folder: best of ``repeats`` rounds, each round every row once.

    ``kinfk check`` exits 1 when a file has an error: a finding, not a failed row; a row is n/a only
    when its process printed no summary (pinocchio: no count), and stays n/a for the later rounds."""
    listed = subprocess.run(
        [sys.executable, "-m", "kinfk", "check", "--no-config", "--show-files", str(folder)],
        cwd=repo,  # cwd=repo: `python -m kinfk` runs this working tree's kinfk
        capture_output=True,
        text=True,
        timeout=TIMEOUT_S,
    )
    files = listed.stdout.splitlines()
    urdfs = [f for f in files if f.lower().endswith(".urdf")]
    check_urdf = shutil.which("check_urdf")

    def kinfk_check() -> tuple[dict[str, float], dict[str, Any]]:
        seconds, done = timed([sys.executable, "-m", "kinfk", "check", "--no-config", "--format", "json", str(folder)], repo)
        summary = SUMMARY.search(done.stderr)
        if summary is None:
            raise RuntimeError(f"exit {done.returncode}, no summary line: {done.stderr.strip()[-120:]}")
        n, errors, warnings, infos = map(int, summary.groups())
        try:
            severities = [f["severity"] for f in json.loads(done.stdout)]
        except json.JSONDecodeError as err:
            raise RuntimeError(f"exit {done.returncode}, stdout is not JSON: {err}") from None
        assert [severities.count(s) for s in ("error", "warning", "info")] == [errors, warnings, infos], summary[0]
        return {KINFK_CHECK: seconds}, {
            "files": n,
            "exit": done.returncode,
            "errors": errors,
            "warnings": warnings,
            "infos": infos,
        }

    def pinocchio() -> tuple[dict[str, float], dict[str, Any]]:
        seconds, done = timed([sys.executable, "-c", PIN_SCRIPT], repo, "\n".join(urdfs))
        try:
            built_text, loop_text = done.stdout.split()[-2:]
            built, loop_s = int(built_text), float(loop_text)
        except ValueError:
            raise RuntimeError(f"exit {done.returncode}: {done.stderr.strip()[-120:]}") from None
        return {PIN_PROCESS: seconds, PIN_LOOP: loop_s}, {"files": len(urdfs), "built": built, "refused": len(urdfs) - built}

    def check_urdf_loop() -> tuple[dict[str, float], dict[str, Any]]:
        if check_urdf is None:
            raise RuntimeError("check_urdf not found (apt-get install liburdfdom-tools)")
        start, ok = time.perf_counter(), 0
        for path in urdfs:
            ok += subprocess.run([check_urdf, path], capture_output=True, timeout=TIMEOUT_S).returncode == 0
        return {CHECK_URDF: time.perf_counter() - start}, {"files": len(urdfs), "parsed": ok, "failed": len(urdfs) - ok}

    measures = ((kinfk_check, (KINFK_CHECK,)), (pinocchio, (PIN_PROCESS, PIN_LOOP)), (check_urdf_loop, (CHECK_URDF,)))
    raw: dict[str, list[float]] = {}
    rows: dict[str, Any] = {}
    for _ in range(repeats):
        for measure, its_rows in measures:
            if any(isinstance(rows.get(row), str) for row in its_rows):
                continue  # n/a in an earlier round
            try:
                times, info = measure()
            except (RuntimeError, subprocess.TimeoutExpired) as err:
                for row in its_rows:
                    rows[row] = f"n/a: {err}"
                    raw.pop(row, None)
                continue
            for row, seconds in times.items():
                raw.setdefault(row, []).append(seconds)
                rows[row] = dict(info)
    for row, times_s in raw.items():
        best = min(times_s)
        rows[row] |= {"s": best, "files_per_s": rows[row]["files"] / best if best > 0 else 0.0}
    return {"folder": str(folder), "robot_files": len(files), "urdf_files": len(urdfs), "rows": rows, "raw_s": raw}


def bench_packages(erd_robots: pathlib.Path, repo: pathlib.Path, repeats: int) -> dict[str, dict[str, Any]]:
    """Every package of CHECK_PACKAGES: name -> its record (version, folder, rows, every repeat), or "n/a: why" as its only row."""
    records: dict[str, dict[str, Any]] = {}
    for name, version in CHECK_PACKAGES:
        print(f"  kinfk check: {name} {version}", flush=True)
        folder = package_folder(name, version, erd_robots)
        records[name] = {"version": version} | (
            {"rows": {KINFK_CHECK: folder}} if isinstance(folder, str) else bench_package(folder, repo, repeats)
        )
    return records


def outcome(row: str, value: dict[str, Any]) -> str:
    if row == KINFK_CHECK:
        return f"exit {value['exit']}: {value['errors']} errors, {value['warnings']} warnings, {value['infos']} infos"
    if row == PIN_PROCESS:
        return f"{value['built']} built, {value['refused']} refused"
    if row == CHECK_URDF:
        return f"{value['parsed']} parsed, {value['failed']} failed"
    return ""


def report_packages(records: dict[str, dict[str, Any]], repeats: int) -> None:
    print(
        f"\nkinfk check over description packages, wall s (best of {repeats}) and files/s; kinfk check"
        " --no-config --format json FOLDER:\nevery robot file below the folder (.urdf and .xacro, which it"
        " expands), every rule, one process; pinocchio (all\nin one process) and check_urdf (a process"
        " per file) read the .urdf files among them: neither expands xacro"
    )
    pwidth = max(len(f"{name} {r['version']}") for name, r in records.items()) + 2
    rwidth = max(len(row) for row in (KINFK_CHECK, PIN_PROCESS, PIN_LOOP, CHECK_URDF)) + 2
    print(f"{'package':<{pwidth}}{'row':<{rwidth}}{'files':>6}{'s':>9}{'files/s':>10}   result")
    for name, record in records.items():
        label = f"{name} {record['version']}"
        for row, value in record["rows"].items():
            if isinstance(value, str):
                print(f"{label:<{pwidth}}{row:<{rwidth}}{value}")
            else:
                line = f"{label:<{pwidth}}{row:<{rwidth}}{value['files']:>6}{value['s']:>9.3f}{value['files_per_s']:>10.1f}"
                print(f"{line}   {outcome(row, value)}".rstrip())
            label = ""
