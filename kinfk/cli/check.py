"""``kinfk check FILE...``: validate robot files for people and CI."""

from __future__ import annotations

import argparse
import sys

from .. import __version__
from ..catalogue import RULES
from ..check.engine import check_file
from ..check.report import FORMATS, render, summary
from ..errors import KinfkError
from .command import EXIT_BAD_ROBOT, EXIT_OK, EXIT_USAGE, UsageError, add_command, exit_codes
from .robot_file import add_robot_arguments, read_options, robot_file

EXITS = exit_codes(
    EXIT_OK,
    EXIT_BAD_ROBOT,
    EXIT_USAGE,
    meanings={
        EXIT_OK: "no errors (warnings allowed)",
        EXIT_BAD_ROBOT: "a file has an error (--strict: or a warning)",
        EXIT_USAGE: "bad usage or a file that cannot be read",
    },
)
EPILOG = f"""\
{EXITS}
examples:
  kinfk check robots/*.urdf
  kinfk check --format github --strict robot.urdf          # annotations in a GitHub workflow
  kinfk check --format sarif robot.urdf > kinfk.sarif       # for code-scanning dashboards
  kinfk check --package my_description=src/my_description robot.urdf
rules: kinfk check --rules"""


def add_parser(sub: argparse._SubParsersAction) -> None:
    parser = add_command(
        sub,
        "check",
        run,
        help="validate URDF files: structure, meaning, meshes",
        description="Check URDF files and print one line per finding: file:line: severity CODE element: message; hint.",
        epilog=EPILOG,
    )
    parser.add_argument("--format", choices=FORMATS, default="text", help="output format (default: text)")
    parser.add_argument("--json", action="store_const", const="json", dest="format", help="same as --format json")
    parser.add_argument("--strict", action="store_true", help="fail (exit 1) on warnings too")
    add_robot_arguments(parser, several=True)
    parser.add_argument("--rules", action="store_true", help="list the rule catalogue and exit")


def run(args: argparse.Namespace) -> int:
    if args.rules:
        blocks = {"yes": "blocks", "no": "", "kinematic": "blocks in the kinematics"}
        for rule in RULES.values():
            print(f"{rule.code:30} {rule.severity:8} {blocks[rule.blocks]:24} {rule.title}: {rule.rationale}")
        return EXIT_OK
    if not args.files:
        raise UsageError("check: no FILE given; e.g. kinfk check robots/*.urdf")
    options = read_options(args)
    findings = [f for path in args.files for f in check_file(_robot_file_or_path(path), **options)]
    sys.stdout.write(render(findings, args.format, __version__))
    print(summary(len(args.files), findings), file=sys.stdout if args.format == "text" else sys.stderr)
    if any(f.code == "file-unreadable" for f in findings):
        return EXIT_USAGE
    failing = ("error", "warning") if args.strict else ("error",)
    return EXIT_BAD_ROBOT if any(f.severity in failing for f in findings) else EXIT_OK


def _robot_file_or_path(file: str) -> str:
    """A robot name becomes its file; anything else is checked as given (missing files are findings)."""
    try:
        return robot_file(file)
    except KinfkError:
        return file
