"""``kinfk robots``: the robot descriptions installed on this machine, by name."""

from __future__ import annotations

import argparse
import json

from ..urdf.names import descriptions, share_folders, shortest_name
from .command import EXIT_OK, EXIT_USAGE, add_command, exit_codes


def add_parser(sub: argparse._SubParsersAction) -> None:
    parser = add_command(
        sub,
        "robots",
        run,
        help="list installed robot descriptions (usable by name: kinfk pose panda ...)",
        description="List the URDF and xacro files of installed description packages (example-robot-data, ...) and of "
        "ROS_PACKAGE_PATH / AMENT_PREFIX_PATH, with the name every other subcommand accepts in place of a FILE.",
        epilog="examples:\n  kinfk robots\n  kinfk robots panda              # only names containing 'panda'\n"
        f"  kinfk pose panda --link panda_hand\n{exit_codes(EXIT_OK, EXIT_USAGE)}",
    )
    parser.add_argument("filter", nargs="?", default="", metavar="TEXT", help="show only names containing TEXT")
    parser.add_argument("--json", action="store_true", help="print JSON: a list of {name, package, path}")


def run(args: argparse.Namespace) -> int:
    known = descriptions()
    rows = [(shortest_name(d, known), d) for d in known]
    rows = [(name, d) for name, d in rows if args.filter.lower() in name.lower()]
    if args.json:
        print(json.dumps([{"name": name, "package": d.package, "path": str(d.path)} for name, d in rows], indent=2))
        return EXIT_OK
    if not rows:
        where = ", ".join(str(f) for f in share_folders()) or "no share folder found"
        print(f"no robot descriptions{f' matching {args.filter!r}' if args.filter else ''} (looked in: {where})")
        return EXIT_OK
    width = max(len(name) for name, _ in rows)
    for name, d in rows:
        print(f"{name:<{width}}  {d.path}")
    return EXIT_OK
