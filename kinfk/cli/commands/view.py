"""``kinfk view``: the posed robot in the browser through meshcat, or a self-contained HTML page."""

from __future__ import annotations

import argparse
import contextlib
import signal
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from types import FrameType
from typing import TYPE_CHECKING

import numpy as np

from ...errors import KinfkError, printable
from ...numbers import positive, whole
from ...robot import Robot
from ...urdf.read_options import ReadOptions
from ...urdf.xacro.reads import recording
from ..command import EXIT_BAD_ROBOT, EXIT_OK, EXIT_USAGE, UsageError, add_command, exit_codes
from ..messages import note, plural, shown
from ..options.configs import add_strict_columns_option, read_configs
from ..options.free_joints import add_free_joint_options, free_joints, note_unset
from ..options.joint_values import add_q_options, configuration
from ..options.robot_file import (
    STDIN,
    add_mesh_arguments,
    add_robot_arguments,
    load_robot,
    read_options,
    robot_file,
)
from ..output import atomic_output

if TYPE_CHECKING:
    from ...view.viewer import Viewer
    from ...view.watch import Watch

EPILOG = """\
examples:
  kinfk view robots/ur5.urdf -q shoulder_lift_joint=-90deg          # then open the printed URL
  kinfk view robots/quadruped.urdf --frames --collision
  kinfk view robots/ur5.urdf --trajectory robots/ur5_configs.csv --fps 2
  kinfk view robots/ur5.urdf --html ur5.html                          # a page to mail or attach
  kinfk view my_robot.urdf.xacro --watch                              # redraws as you edit and save
The server listens on 127.0.0.1 only unless --host says otherwise; Ctrl-C stops it.
""" + exit_codes(EXIT_OK, EXIT_BAD_ROBOT, EXIT_USAGE, meanings={EXIT_USAGE: "bad usage (unknown joint, bad value, missing file)"})


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = add_command(
        sub,
        "view",
        run,
        help="show the posed robot in the browser (meshcat)",
        description="Show the robot at q in the browser, served by meshcat on loopback.",
        epilog=EPILOG,
    )
    add_q_options(parser)
    add_free_joint_options(parser)
    parser.add_argument("--collision", action="store_true", help="draw collision geometry instead of visuals")
    parser.add_argument("--frames", action="store_true", help="draw every link frame (axis triads) and joint axes")
    parser.add_argument("--host", default="127.0.0.1", help="address to serve on (default 127.0.0.1: this machine only)")
    parser.add_argument("--port", help="port for the page, 0 to 65535 (default 7000 or the next free one; 0 any free one)")
    parser.add_argument(
        "--trajectory", metavar="FILE", help="animate configurations from a .csv or .npy file (as pose --configs)"
    )
    add_strict_columns_option(parser, "not used")
    parser.add_argument("--fps", type=_fps, default=30.0, help="frames per second of the animation (default 30)")
    parser.add_argument("--html", metavar="OUT", help="write a self-contained page to OUT.html instead of serving")
    parser.add_argument(
        "--watch",
        action="store_true",
        help="re-read FILE, the files its xacro includes and its meshes when they change on disk: the page redraws"
        " (sliders kept) and lists kinfk check's findings; a file that fails to load shows its error and the last"
        " good robot stays (not with --html or --trajectory)",
    )
    add_robot_arguments(parser)
    add_mesh_arguments(parser)


def _fps(text: str) -> float:
    """``--fps``: a positive, finite number (``nan`` and ``inf`` were taken, and ``1_0`` as 10)."""
    value = positive(text)
    if value is None:
        raise argparse.ArgumentTypeError(
            f"'{shown(text)}' is not a frame rate; expected a number of frames per second > 0, e.g. 30"
        )
    return value


def run(args: argparse.Namespace) -> int:
    port = None if args.port is None else whole(args.port)  # ASCII digits: int() took 7_000, ' 7000', ٧٠٠٠
    if args.port is not None and (port is None or port > 65535):  # the OS would take 99999 as 34463
        raise UsageError(f"--port {shown(args.port)}: expected 0 to 65535 (0 picks a free port)")
    if args.watch and (args.html or args.trajectory):
        raise UsageError(
            "--watch redraws a served page as FILE changes; --html writes a page once" if args.html
            else "--watch and --trajectory cannot be combined (a reloaded robot is posed with the page's sliders)"
        )  # fmt: skip
    if args.watch and args.file == STDIN:
        raise UsageError("--watch re-reads FILE when it changes on disk; stdin (-) is read once")
    options = read_options(args)  # a --package-dir or --mesh-dir that is no folder: before any work
    robot, watch = _load(args, options)
    if args.trajectory and args.q:
        raise UsageError("--trajectory and -q cannot be combined")
    free = free_joints(robot, args)  # a trajectory's every frame has them there
    trajectory = _trajectory(robot, args) if args.trajectory else None
    q = configuration(robot, args) if trajectory is None else None
    note_unset(robot, free)
    if args.html and Path(args.html).suffix.lower() not in (".html", ".htm"):
        raise UsageError(f"--html {args.html}: expected a file name ending in .html")
    from ...view.viewer import Viewer  # the viewer stack (meshcat, trimesh) loads only here

    viewer = Viewer(
        robot, host=args.host, port=port, collision=args.collision, frames=args.frames,
        options=options, serve=not args.html,
    )  # fmt: skip
    try:
        started = time.perf_counter()
        if trajectory is not None:
            viewer.animate(trajectory, fps=args.fps, floating=free.floating, planar=free.planar)
        else:
            assert q is not None
            viewer.update(q, floating=free.floating, planar=free.planar)
        for warning in viewer.warnings:
            note(f"warning: {warning}")
        if args.html:
            with atomic_output(args.html, binary=False) as handle:
                handle.write(viewer.static_html())
            note(f"wrote {args.html} ({Path(args.html).stat().st_size / 1e6:.1f} MB): open it in a browser, no server needed")
            return EXIT_OK
        if args.host not in ("127.0.0.1", "localhost", "::1"):
            note(f"warning: serving on {args.host}: anyone who can reach this address can see the robot")
        with _interrupts() as stop:  # handlers first, so a signal right after the URL line ends cleanly
            sent = time.perf_counter() - started
            print(f"{printable(robot.name)}: open {viewer.url}  (scene sent in {sent:.2f} s; Ctrl-C to stop)", flush=True)
            if watch is not None:
                _follow(viewer, args, options, watch, stop)
            while not stop.wait(0.5):  # (already set when --watch returns)
                pass
        return EXIT_OK
    finally:
        viewer.close()


def _load(args: argparse.Namespace, options: ReadOptions) -> tuple[Robot, Watch | None]:
    """The robot, and with ``--watch`` the files it was read from, as they were before reading
    (a save while it loads is a change)."""
    if not args.watch:
        return load_robot(args, options), None
    from ...view.watch import Watch, robot_files

    file = robot_file(args.file, options)
    watch = Watch(robot_files(file, None))
    with recording() as read:
        robot = load_robot(args, options)
    watch.follow(robot_files(file, robot.model, options.search(), read))
    return robot, watch


def _follow(viewer: Viewer, args: argparse.Namespace, options: ReadOptions, watch: Watch, stop: threading.Event) -> None:
    """``--watch``: until ``stop`` is set, reload the robot file when a file it depends on changes, and
    redraw it with its findings (as kinfk check prints them), or show why it no longer loads, the
    last good robot staying on screen. Each reload is one line on stderr."""
    from ...check.engine import check_path, load_and_check
    from ...check.report import line
    from ...view.watch import robot_files

    file = robot_file(args.file, options)
    viewer.show_findings([line(f) for f in check_path(file, options)])
    files = watch.paths
    while watch.wait(stop):
        with recording() as read:
            try:
                model, found = load_and_check(file, options)  # one read (and xacro expansion) for both
            except KinfkError as err:
                note(str(err))
                viewer.show_error(str(err))
                files = tuple(dict.fromkeys([*files, *robot_files(file, None, None, read)]))  # the fix may be in either
                watch.follow(files)
                continue
        robot, lines = Robot(model), [line(f) for f in found]
        viewer.set_robot(robot, lines)  # clears a shown error
        files = robot_files(file, robot.model, options.search(), read)
        watch.follow(files)
        note(f"reloaded {file} ({plural(len(lines), 'finding')})")
        for warning in viewer.warnings:
            note(f"warning: {warning}")


def _trajectory(robot: Robot, args: argparse.Namespace) -> np.ndarray:
    path = args.trajectory
    rows = list(read_configs(path, robot, strict_columns=args.strict_columns, all_degrees=args.deg))
    if not rows:
        raise UsageError(f"{path}: no configurations in it")
    return np.vstack(rows)


@contextlib.contextmanager
def _interrupts() -> Iterator[threading.Event]:
    """An event set by Ctrl-C or SIGTERM while inside; both end the command cleanly."""
    stop = threading.Event()

    def handler(signum: int, frame: FrameType | None) -> None:
        stop.set()

    previous = {sig: signal.signal(sig, handler) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield stop
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)
        print(file=sys.stderr)
