"""How do the subcommands scale with very large trees? Wall time and peak memory of each, per robot.

Issue 11: ``kinfk tree`` on a 100,000-link chain ran out of memory at 6 GB. This script writes two
generated robots into a temporary folder and runs every subcommand on each as a real process
(``python -m kinfk``, this working tree's kinfk), measuring wall time and peak resident memory:

- ``chain``: a root and N revolute joints (about +z, limits [-pi, pi]), each link 0.1 m along x
  of its parent (default N = 100,000, about 13 MB of URDF);
- ``wide``: one root with W children, alternately fixed and revolute (default W = 10^6).

Subcommands: ``check``, ``tree``, ``info`` (text and ``--json``), ``chain --to LASTLINK`` (without
and with ``-q j1=0.5``, which prints every partial product), ``pose --link LASTLINK`` and, for the
chain, ``pose --all --csv``. Standard output goes to /dev/null (its size in bytes is
counted in a temporary file for the table). Peak memory comes from ``/usr/bin/time -f %M`` when
present, else ``resource.getrusage(RUSAGE_CHILDREN)`` (the maximum over every child so far, so
it is only an upper bound after the first row).

    python scripts/big_trees.py                       # both robots, default sizes (minutes)
    python scripts/big_trees.py --chain 20000 --wide 200000
    python scripts/big_trees.py --timeout 120 --only tree,info
"""

from __future__ import annotations

import argparse
import os
import pathlib
import resource
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterable
from dataclasses import dataclass

REPO = pathlib.Path(__file__).resolve().parents[1]
OFFSET_M = 0.1  # each chain link sits this far along x of its parent
LIMIT = '<limit lower="-3.14159" upper="3.14159" effort="10" velocity="1"/>'
TIME = "/usr/bin/time"


def write_chain(path: pathlib.Path, n: int) -> str:
    """A root ``link0`` and ``n`` revolute joints ``j1 .. jn`` (about +z), link k at (0.1, 0, 0) in
    link k-1. Returns the last link's name."""
    with open(path, "w", encoding="utf-8") as out:
        out.write('<?xml version="1.0"?>\n<robot name="big_chain">\n<link name="link0"/>\n')
        for k in range(1, n + 1):
            out.write(
                f'<link name="link{k}"/>\n<joint name="j{k}" type="revolute"><parent link="link{k - 1}"/>'
                f'<child link="link{k}"/><origin xyz="{OFFSET_M} 0 0"/><axis xyz="0 0 1"/>{LIMIT}</joint>\n'
            )
        out.write("</robot>\n")
    return f"link{n}"


def write_wide(path: pathlib.Path, w: int) -> str:
    """One root ``base`` with ``w`` children ``c1 .. cw``, odd ones revolute, even ones fixed.
    Returns the last child's name."""
    with open(path, "w", encoding="utf-8") as out:
        out.write('<?xml version="1.0"?>\n<robot name="big_wide">\n<link name="base"/>\n')
        for k in range(1, w + 1):
            kind, extra = ("revolute", f'<axis xyz="0 0 1"/>{LIMIT}') if k % 2 else ("fixed", "")
            out.write(
                f'<link name="c{k}"/>\n<joint name="j{k}" type="{kind}"><parent link="base"/>'
                f'<child link="c{k}"/><origin xyz="{OFFSET_M} 0 0"/>{extra}</joint>\n'
            )
        out.write("</robot>\n")
    return f"c{w}"


@dataclass
class Row:
    robot: str
    command: str
    seconds: float
    peak_mb: float | None
    exit_code: int | str
    out_bytes: int
    error: str = ""  # the last line of stderr of a failed run


def measure(repo: pathlib.Path, robot: str, label: str, args: list[str], timeout: float, max_gb: float) -> Row:
    """Run ``python -m kinfk ARGS`` with at most ``max_gb`` of address space (so a blow-up ends in
    a MemoryError instead of taking the machine) and at most ``timeout`` seconds; stdout goes to
    a temporary file that is only measured."""
    cmd = [sys.executable, "-m", "kinfk", *args]
    cap = int(max_gb * 2**30)

    def limit() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (cap, cap))

    with (
        tempfile.NamedTemporaryFile("r", suffix=".time") as report,
        tempfile.TemporaryFile("w+b") as err,
        tempfile.TemporaryFile("w+b") as out,
    ):
        if os.path.exists(TIME):
            cmd = [TIME, "-f", "%M", "-o", report.name, *cmd]
        start = time.perf_counter()
        # a session of its own, so a timeout ends /usr/bin/time and the kinfk under it together
        proc = subprocess.Popen(cmd, cwd=repo, stdout=out, stderr=err, preexec_fn=limit, start_new_session=True)
        code: int | str
        try:
            code = proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
            code = "timeout"
        out_bytes = out.seek(0, os.SEEK_END)
        seconds = time.perf_counter() - start
        peak_kb: float | None = None
        if os.path.exists(TIME):
            lines = [line for line in pathlib.Path(report.name).read_text().splitlines() if line.strip().isdigit()]
            peak_kb = float(lines[-1]) if lines else None
        else:
            peak_kb = float(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)
        err.seek(0)
        stderr = err.read().decode(errors="replace")
    if code != 0 and "MemoryError" in stderr:
        code = "MemoryError"
    if code in (-9, 137):
        code = "killed"
    last = stderr.strip().splitlines()[-1] if code not in (0, 1) and stderr.strip() else ""
    return Row(robot, label, seconds, None if peak_kb is None else peak_kb / 1024, code, out_bytes, last)


def commands(file: str, last: str, is_chain: bool) -> Iterable[tuple[str, list[str]]]:
    yield "check", ["check", file]
    yield "tree", ["tree", file]
    yield "info", ["info", file]
    yield "info --json", ["info", file, "--json"]
    yield "chain --to LAST", ["chain", file, "--to", last]
    yield "chain --to LAST -q", ["chain", file, "--to", last, "-q", "j1=0.5"]
    yield "pose --link LAST", ["pose", file, "--link", last]
    if is_chain:
        yield "pose --all --csv", ["pose", file, "--all", "--csv"]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--chain", type=int, default=100_000, help="links after the root of the chain (0: skip)")
    parser.add_argument("--wide", type=int, default=1_000_000, help="children of the wide tree's root (0: skip)")
    parser.add_argument("--timeout", type=float, default=600.0, help="seconds before a run is stopped")
    parser.add_argument("--max-gb", type=float, default=6.0, help="address-space cap of each run (GB)")
    parser.add_argument("--repo", type=pathlib.Path, default=REPO, help="run the kinfk of this tree (default: this one)")
    parser.add_argument(
        "--only", help="run only the commands whose label starts with one of these (comma-separated), e.g. tree,info"
    )
    args = parser.parse_args(argv)
    only = set(args.only.split(",")) if args.only else None
    folder = pathlib.Path(tempfile.mkdtemp(prefix="kinfk-big-"))
    rows: list[Row] = []
    try:
        robots = []
        if args.chain:
            path = folder / f"chain_{args.chain}.urdf"
            robots.append((f"chain {args.chain:,}", path, write_chain(path, args.chain), True))
        if args.wide:
            path = folder / f"wide_{args.wide}.urdf"
            robots.append((f"wide {args.wide:,}", path, write_wide(path, args.wide), False))
        unbuffered = (
            "PYTHONUNBUFFERED set (every write a system call)" if os.environ.get("PYTHONUNBUFFERED") else "buffered stdout"
        )
        print(
            f"python {sys.version.split()[0]}, {unbuffered}, address space capped at {args.max_gb:g} GB, peak RSS from {'/usr/bin/time' if os.path.exists(TIME) else 'getrusage'}"
        )
        where = subprocess.run(
            [sys.executable, "-c", "import kinfk; print(kinfk.__file__)"], cwd=args.repo, capture_output=True, text=True
        )
        print(f"kinfk: {where.stdout.strip() or where.stderr.strip()}")
        for name, path, _, _ in robots:
            print(f"{name}: {path.stat().st_size / 1e6:.1f} MB of URDF")
        print(f"{'robot':<16} {'command':<20} {'seconds':>8} {'peak MB':>8} {'exit':>7} {'stdout MB':>10}")
        for name, path, last, is_chain in robots:
            for label, cmd in commands(str(path), last, is_chain):
                if only and not any(label.startswith(prefix) for prefix in only):
                    continue
                row = measure(args.repo, name, label, cmd, args.timeout, args.max_gb)
                rows.append(row)
                peak = "?" if row.peak_mb is None else f"{row.peak_mb:.0f}"
                print(
                    f"{row.robot:<16} {row.command:<20} {row.seconds:8.1f} {peak:>8} {row.exit_code!s:>7} {row.out_bytes / 1e6:10.1f}",
                    flush=True,
                )
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    for row in rows:
        if row.error:
            print(f"{row.robot}, {row.command}: {row.error[:300]}")
    return 0 if all(r.exit_code in (0, 1) for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
