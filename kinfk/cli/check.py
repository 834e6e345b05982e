"""``kinfk check FILE...``: validate robot files for people and CI."""

from __future__ import annotations

import argparse
import sys

from .. import __version__
from ..catalogue import RULES
from ..check.engine import check_file
from ..check.report import FORMATS, render, summary
from ..errors import KinfkError, UsageError
from .args import add_robot_options, parse_packages, parse_xacro_args, robot_file

EPILOG = """\
exit codes: 0 no errors (warnings allowed), 1 a file has an error (--strict: or a warning),
2 bad usage or a file that cannot be read.
examples:
  kinfk check robots/*.urdf
  kinfk check --format github --strict robot.urdf          # annotations in a GitHub workflow
  kinfk check --format sarif robot.urdf > kinfk.sarif       # for code-scanning dashboards
  kinfk check --package my_description=src/my_description robot.urdf
rules: kinfk check --rules"""


def add_parser(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser(
        "check",
        help="validate URDF files: structure, meaning, meshes",
        description="Check URDF files and print one line per finding: file:line: severity CODE element: message; hint.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("files", nargs="*", metavar="FILE", help="URDF or xacro files, or installed robots' names (kinfk robots)")
    parser.add_argument("--format", choices=FORMATS, default="text", help="output format (default: text)")
    parser.add_argument("--json", action="store_const", const="json", dest="format", help="same as --format json")
    parser.add_argument("--strict", action="store_true", help="fail (exit 1) on warnings too")
    add_robot_options(parser)
    parser.add_argument("--rules", action="store_true", help="list the rule catalogue and exit")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    if args.rules:
        blocks = {"yes": "blocks", "no": "", "kinematic": "blocks in the kinematics"}
        for rule in RULES.values():
            print(f"{rule.code:30} {rule.severity:8} {blocks[rule.blocks]:24} {rule.title}: {rule.rationale}")
        return 0
    if not args.files:
        raise UsageError("check: no FILE given; e.g. kinfk check robots/*.urdf")
    packages, xacro_args = parse_packages(args.package), parse_xacro_args(args.xacro_arg)
    trust = {"trust_xacro": args.trust_xacro, "xacro_env": args.xacro_env}
    findings = [
        f for path in args.files for f in check_file(_robot_file_or_path(path), packages, xacro_args, args.xacro, **trust)
    ]
    sys.stdout.write(render(findings, args.format, __version__))
    print(summary(len(args.files), findings), file=sys.stdout if args.format == "text" else sys.stderr)
    if any(f.code == "file-unreadable" for f in findings):
        return 2
    failing = ("error", "warning") if args.strict else ("error",)
    return 1 if any(f.severity in failing for f in findings) else 0


def _robot_file_or_path(file: str) -> str:
    """A robot name becomes its file; anything else is checked as given (missing files are findings)."""
    try:
        return robot_file(file)
    except KinfkError:
        return file
