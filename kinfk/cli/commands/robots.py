"""``kinfk robots``: the robot descriptions installed on this machine, by name."""

from __future__ import annotations

import argparse
import json
import sys

from ...errors import UnknownNameError, printable
from ...urdf.names import descriptions, looked, none_installed, shortest_name
from ...urdf.read_options import ReadOptions
from ..command import EXIT_OK, EXIT_USAGE, add_command, exit_codes


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = add_command(
        sub,
        "robots",
        run,
        help="list installed robot descriptions (usable by name: kinfk pose panda ...)",
        description="List the URDF and xacro files of installed description packages (example-robot-data, ...) and of "
        "ROS_PACKAGE_PATH / AMENT_PREFIX_PATH / --package-dir, with the name every other subcommand accepts in place of a FILE.",
        epilog="examples:\n  kinfk robots\n  kinfk robots panda              # only names containing 'panda'\n"
        "  kinfk robots --package-dir ~/ws/src\n"
        f"  kinfk pose panda --link panda_hand\n{exit_codes(EXIT_OK, EXIT_USAGE)}",
    )
    parser.add_argument("filter", nargs="?", default="", metavar="TEXT", help="show only names containing TEXT")
    parser.add_argument("--json", action="store_true", help="print JSON: a list of {name, package, path}")
    parser.add_argument(
        "--package-dir",
        action="append",
        default=[],
        metavar="DIR",
        help="also list the robots of the packages found in DIR, crawled as ROS_PACKAGE_PATH is (repeatable)",
    )


def run(args: argparse.Namespace) -> int:
    search = ReadOptions.of(package_dirs=args.package_dir).search()  # a --package-dir that is no folder: one error
    known = descriptions(search)
    everything = [(shortest_name(d, known), d) for d in known]
    rows = [(name, d) for name, d in everything if args.filter.lower() in name.lower()]
    if args.filter and not rows:  # a name that matches nothing is a lookup like any other: exit 2
        names = sorted({n for _, d in everything for n in (*d.names[:2], shortest_name(d, known))})
        raise UnknownNameError("robot", args.filter, names, looked=looked(search) if names else "", empty=none_installed(search))
    if args.json:
        print(json.dumps([{"name": name, "package": d.package, "path": str(d.path)} for name, d in rows], indent=2))
        return EXIT_OK
    if not rows:  # nothing installed: not an error, but say how to get some
        print(f"kinfk robots: {printable(none_installed(search), None)}", file=sys.stderr)
        return EXIT_OK
    shown = [(printable(name), printable(str(d.path), None)) for name, d in rows]  # folder and file names
    width = max(len(name) for name, _ in shown)
    for name, path in shown:
        print(f"{name:<{width}}  {path}")
    return EXIT_OK
