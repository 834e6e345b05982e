"""Run ``kinfk view FILE --html`` over every URDF under the given folders and report each file.

    python scripts/view_sweep.py FOLDER... [--out sweep.tsv] [--jobs 2] [--timeout 120]
    python scripts/view_sweep.py --erd          # every example-robot-data robot
    python scripts/view_sweep.py ROBOT.urdf --first-draw 3   # and time the page in headless Chromium

Each file goes through the command's own code (``kinfk.cli.main``) in a worker process that has
imported the viewer stack once, so a file costs its own work only; a worker that hangs past
``--timeout`` is replaced. One tab-separated row per file:

    status   ok | refused (kinfk's one-line load error, exit 1) | traceback (an exception escaped) |
             timeout | usage (exit 2)
    seconds, page_bytes (the written page), mesh_bytes (the distinct visual mesh files the URDF
    names that exist on disk), warnings (visuals not drawn, one stderr line each), file, detail
    (the first such warning, else the last stderr line, or the exception)

and a summary line on stderr: the counts, and page bytes against mesh bytes over the files drawn.
With ``--first-draw N`` each page drawn is also opened N times from file:// in Debian's headless
Chromium (a fresh profile each time, every host but loopback unresolvable), and the row gains
first_draw_ms: the median time from navigation to every visual's mesh in the scene and two
animation frames drawn. Not a test: real robot collections are large and not shipped with kinfk.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import multiprocessing
import multiprocessing.pool
import sys
import tempfile
import time
import traceback
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

FIELDS = ("status", "seconds", "page_bytes", "mesh_bytes", "warnings", "first_draw_ms", "file", "detail")
CHROMIUM = "/usr/lib/chromium/chromium"  # the real binary; /usr/bin/chromium is a wrapper script
CHROMIUM_FLAGS = (  # as tests/browser.py: WebGL on SwiftShader, offline, nothing but loopback resolves
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--enable-unsafe-swiftshader",
    "--disable-dev-shm-usage",
    "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1, EXCLUDE localhost",
)
# performance.now() once the kinfk subtree holds `count` meshes with vertices, then two frames
_JS_DRAWN = """(count) => {
    const meshcat = window.viewer && viewer.scene_tree.children["meshcat"];
    const root = meshcat && meshcat.children["kinfk"];
    if (!root) return false;
    let drawn = 0;
    root.object.traverse((o) => { if (o.isMesh && o.geometry.attributes.position.count > 0) drawn += 1; });
    if (drawn < count) return false;
    return new Promise((resolve) => requestAnimationFrame(() => requestAnimationFrame(() => resolve(performance.now()))));
}"""


@dataclass(frozen=True)
class Row:
    status: str
    seconds: float
    page_bytes: int
    mesh_bytes: int
    warnings: int
    file: str
    detail: str
    first_draw_ms: float | None = None

    def tsv(self) -> str:
        detail = " ".join(self.detail.split())[:300]
        ms = "" if self.first_draw_ms is None else f"{self.first_draw_ms:.0f}"
        return f"{self.status}\t{self.seconds:.2f}\t{self.page_bytes}\t{self.mesh_bytes}\t{self.warnings}\t{ms}\t{self.file}\t{detail}"


def _warm() -> None:
    """Import the CLI and the viewer stack once per worker."""
    import kinfk.cli
    import kinfk.view.viewer  # noqa: F401


def view_one(file: str, first_draws: int = 0) -> Row:
    """``kinfk view FILE --html`` in this process, measured; the page timed in Chromium
    ``first_draws`` times."""
    import kinfk.cli

    started = time.perf_counter()
    err = io.StringIO()
    with tempfile.TemporaryDirectory() as folder:
        page = Path(folder) / "page.html"
        try:
            with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
                rc = kinfk.cli.main(["view", file, "--html", str(page)])
        except BaseException as escaped:  # what the sweep is looking for: anything the command did not handle
            lines = traceback.format_exception_only(type(escaped), escaped)
            return Row("traceback", time.perf_counter() - started, 0, 0, 0, file, lines[-1])
        seconds = time.perf_counter() - started
        page_bytes = page.stat().st_size if page.is_file() else 0
        lines = [line for line in err.getvalue().splitlines() if line.strip()]
        drawing = [line for line in lines if line.endswith("; not drawn")]  # kinfk.view.scene's one line per visual
        status = {0: "ok", 1: "refused", 2: "usage"}.get(rc, f"exit {rc}")
        detail = drawing[0] if drawing else lines[-1] if lines else ""
        disk, visuals = on_disk(file) if rc == 0 else (0, 0)
        ms = first_draw(page, visuals - len(drawing), first_draws, Path(folder)) if rc == 0 and first_draws else None
    return Row(status, seconds, page_bytes, disk, len(drawing), file, detail, ms)


def first_draw(page: Path, meshes: int, times: int, scratch: Path) -> float:
    """Median milliseconds from navigating to ``page`` to ``meshes`` meshes drawn, over ``times``
    fresh Chromium profiles."""
    import statistics

    from playwright.sync_api import sync_playwright

    found = []
    with sync_playwright() as playwright:
        for i in range(times):
            context = playwright.chromium.launch_persistent_context(
                str(scratch / f"profile{i}"), executable_path=CHROMIUM, headless=True, args=list(CHROMIUM_FLAGS)
            )
            try:
                tab = context.new_page()
                tab.goto(page.as_uri(), wait_until="commit")
                found.append(float(tab.wait_for_function(_JS_DRAWN, arg=meshes, timeout=300_000).json_value()))
            finally:
                context.close()
    return statistics.median(found)


def on_disk(file: str) -> tuple[int, int]:
    """Bytes of the distinct visual mesh files ``file`` names that are found on disk, and its
    number of visuals."""
    import kinfk
    from kinfk.urdf import meshes

    try:
        model = kinfk.load(file).model
    except kinfk.KinfkError:
        return 0, 0
    found = set()
    for link in model.links:
        for visual in link.visuals:
            if visual.geometry.kind == "mesh" and visual.geometry.filename is not None:
                path = meshes.resolve(visual.geometry.filename, model.file).path
                if path is not None and path.is_file():
                    found.add(path.resolve())
    return sum(path.stat().st_size for path in found), sum(len(link.visuals) for link in model.links)


def urdfs(folders: list[str]) -> list[str]:
    out: list[str] = []
    for folder in folders:
        root = Path(folder)
        out += [str(root)] if root.is_file() else sorted(str(p) for p in root.rglob("*.urdf") if p.is_file())
    return out


def erd_robots() -> str:
    import importlib.metadata

    share = importlib.metadata.distribution("example-robot-data").locate_file("cmeel.prefix/share/example-robot-data/robots")
    return str(share)


def sweep(files: list[str], jobs: int, timeout: float, out: io.TextIOBase, first_draws: int = 0) -> list[Row]:
    """Rows for ``files`` in order, each written to ``out`` as it arrives."""
    context = multiprocessing.get_context("fork")
    pool = context.Pool(jobs, initializer=_warm)
    rows: list[Row] = []
    try:
        pending = [(file, pool.apply_async(view_one, (file, first_draws))) for file in files]
        for i, (file, result) in enumerate(pending):
            try:
                row = result.get(timeout)
            except multiprocessing.TimeoutError:
                row = Row("timeout", timeout, 0, 0, 0, file, f"no answer in {timeout:g} s")
                pool.terminate()  # the hung worker and the queue behind it: start again after this file
                pool = context.Pool(jobs, initializer=_warm)
                pending[i + 1 :] = [(f, pool.apply_async(view_one, (f, first_draws))) for f, _ in pending[i + 1 :]]
            rows.append(row)
            print(row.tsv(), file=out, flush=True)
    finally:
        pool.terminate()
    return rows


def summary(rows: list[Row]) -> str:
    counts = Counter(row.status for row in rows)
    drawn = [row for row in rows if row.status == "ok"]
    page, disk = sum(r.page_bytes for r in drawn), sum(r.mesh_bytes for r in drawn)
    larger = sum(r.page_bytes > r.mesh_bytes for r in drawn if r.mesh_bytes)
    parts = ", ".join(f"{status} {n}" for status, n in counts.most_common())
    return (
        f"{len(rows)} files: {parts}; drawn pages {page / 1e6:.1f} MB for {disk / 1e6:.1f} MB of meshes on disk "
        f"({larger} of {sum(1 for r in drawn if r.mesh_bytes)} pages with meshes larger than their meshes); "
        f"{sum(r.warnings for r in drawn)} visuals not drawn in {sum(r.warnings > 0 for r in drawn)} files; "
        f"{sum(r.seconds for r in rows):.0f} s in all"
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("folders", nargs="*", help="folders searched for *.urdf (or URDF files)")
    parser.add_argument("--erd", action="store_true", help="add example-robot-data's robots folder")
    parser.add_argument("--out", help="write the rows to this file (default stdout)")
    parser.add_argument("--jobs", type=int, default=1, help="worker processes (default 1)")
    parser.add_argument("--timeout", type=float, default=120.0, help="seconds per file before its worker is replaced")
    parser.add_argument("--first-draw", type=int, default=0, metavar="N", help="time each page N times in headless Chromium")
    args = parser.parse_args(argv)
    folders = list(args.folders) + ([erd_robots()] if args.erd else [])
    if not folders:
        parser.error("name a folder or --erd")
    files = urdfs(folders)
    with open(args.out, "w") if args.out else contextlib.nullcontext(sys.stdout) as out:
        print("\t".join(FIELDS), file=out, flush=True)
        rows = sweep(files, max(args.jobs, 1), args.timeout, out, args.first_draw)
    print(summary(rows), file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
