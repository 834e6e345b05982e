"""``kinfk check FILE|DIR|-...``: validate robot files for people and CI."""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
from dataclasses import dataclass

from ... import __version__
from ...catalogue import RULES
from ...check.config import ConfigFinder, parse_codes
from ...check.engine import check_path, check_text, run_deadline
from ...check.files import macro_file, robot_files
from ...check.report import FORMATS, render, summary
from ...errors import Finding, KinfkError, printable
from ...urdf.read_options import ReadOptions
from ...urdf.safexml import MAX_FILE_BYTES
from ..command import EXIT_BAD_ROBOT, EXIT_OK, EXIT_USAGE, UsageError, add_command, exit_codes
from ..messages import note, plural
from ..options.robot_file import add_mesh_arguments, add_robot_arguments, read_options, robot_file
from ..options.time_budget import seconds

EXITS = exit_codes(
    EXIT_OK,
    EXIT_BAD_ROBOT,
    EXIT_USAGE,
    meanings={
        EXIT_OK: "no errors (warnings allowed)",
        EXIT_BAD_ROBOT: "a file has an error (--strict: or a warning)",
        EXIT_USAGE: "bad usage, a bad config file or a file that cannot be read",
    },
)
EPILOG = f"""\
{EXITS}
examples:
  kinfk check robots/*.urdf
  kinfk check urdf/                                         # every robot file below urdf/
  kinfk check --format github --strict robot.urdf          # annotations in a GitHub workflow
  kinfk check --format sarif robot.urdf > kinfk.sarif       # for code-scanning dashboards
  kinfk check --ignore mass-not-positive,mesh-missing robot.urdf
  xacro robot.urdf.xacro | kinfk check -                    # URDF on stdin
  kinfk check --package my_description=src/my_description robot.urdf
silencing rules: [tool.kinfk.check] in pyproject.toml (or kinfk.toml) with select, ignore,
per-file-ignores and strict; <!-- kinfk: ignore[CODE] --> on the line before an element. Nothing
silences a finding that blocks loading or means a file was not checked. A pull request from
elsewhere: --config BASE-BRANCH-FILE (or --no-config) --no-inline. See docs/check.md.
rules: kinfk check --rules"""
STDIN = "-"
STDIN_LABEL = "<stdin>"


@dataclass(frozen=True)
class Target:
    """One thing to check, named ``label``: the file at ``path``, or stdin (``stdin``), whose
    config file and per-file-ignores follow ``path`` (``--stdin-filename``; None: the working
    directory's config, no per-file-ignores)."""

    label: str
    path: str | None
    stdin: bool = False


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = add_command(
        sub,
        "check",
        run,
        help="validate URDF files: structure, meaning, meshes",
        description=(
            "Check URDF and xacro files (a folder: every robot file below it; -: URDF on stdin) and print\n"
            "one line per finding: file:line: severity CODE element: message; hint."
        ),
        epilog=EPILOG,
    )
    parser.add_argument("--format", choices=FORMATS, default="text", help="output format (default: text)")
    parser.add_argument("--json", action="store_const", const="json", dest="format", help="same as --format json")
    parser.add_argument("--strict", action="store_true", help="fail (exit 1) on warnings too (those reported, not ignored)")
    parser.add_argument(
        "--time-budget",
        type=seconds(60),
        metavar="SECONDS",
        help="the whole run's time (default: 10 s plus 100 s per MB of the robot files checked); a file left"
        " out for it is a check-budget error",
    )
    rules = parser.add_argument_group("choosing rules")
    rules.add_argument(
        "--select",
        action="append",
        metavar="CODE[,CODE...]",
        help="report only these rules (comma-separated, repeatable); replaces the config file's select and ignore",
    )
    rules.add_argument(
        "--ignore",
        action="append",
        default=[],
        metavar="CODE[,CODE...]",
        help="do not report these rules (comma-separated, repeatable); added to the config file's ignore",
    )
    rules.add_argument(
        "--no-inline",
        action="store_true",
        help="read no <!-- kinfk: ignore --> comment in the files (for files you do not trust; see docs/check.md)",
    )
    where = rules.add_mutually_exclusive_group()
    where.add_argument(
        "--config",
        metavar="FILE",
        help="take select, ignore, per-file-ignores and strict from FILE (a kinfk.toml or a pyproject.toml with"
        " [tool.kinfk.check]) for every file, instead of the nearest config file above each",
    )
    where.add_argument("--no-config", action="store_true", help="read no config file (every rule unless --select/--ignore)")
    files = parser.add_argument_group("choosing files")
    files.add_argument(
        "--robots-only",
        action="store_true",
        help="skip a .xacro FILE that defines no robot (macros, properties or materials only), as a folder walk does;"
        " for pre-commit and other tools that name every file",
    )
    files.add_argument("--show-files", action="store_true", help="list the files that would be checked, and exit")
    files.add_argument(
        "--stdin-filename",
        metavar="PATH",
        help="the name findings of - (stdin) carry; its config file, per-file-ignores and relative meshes follow PATH",
    )
    add_robot_arguments(parser, several=True)
    add_mesh_arguments(parser)
    parser.add_argument("--rules", action="store_true", help="list the rule catalogue and exit")


def run(args: argparse.Namespace) -> int:
    if args.rules:
        blocks = {"yes": "blocks", "no": "", "kinematic": "blocks in the kinematics"}
        for rule in RULES.values():
            print(f"{rule.code:30} {rule.severity:8} {blocks[rule.blocks]:24} {rule.title}: {rule.rationale}")
        return EXIT_OK
    if not args.files:
        raise UsageError("check: no FILE given; e.g. kinfk check robots/*.urdf, kinfk check urdf/ or kinfk check -")
    select = parse_codes(args.select, "--select") if args.select is not None else None
    ignore = parse_codes(args.ignore, "--ignore", ignoring=True)
    configs = ConfigFinder(args.config, isolated=args.no_config)
    options = read_options(args)  # a --package-dir or --mesh-dir that is no folder: before any work
    targets, macro_files = _targets(args, options)
    if args.show_files:
        for target in targets:
            print(printable(target.label, None))  # a file name is the pull request's choice
        return EXIT_OK
    stdin = _read_stdin() if any(t.stdin for t in targets) else b""
    deadline = run_deadline(_input_bytes(targets, macro_files) + len(stdin), args.time_budget)
    findings: list[Finding] = []
    failed = False
    for target in targets:
        settings = configs.for_file(target.path).overridden(select, ignore, args.strict, inline=not args.no_inline)
        if target.stdin:
            found = check_text(stdin, target.label, options, inline=settings.inline, deadline=deadline)
        else:
            assert target.path is not None
            found = check_path(target.path, options, inline=settings.inline, deadline=deadline)
        off = settings.ignored(target.path)
        kept = [f for f in found if settings.keeps(f, off)]
        failing = ("error", "warning") if settings.strict else ("error",)
        failed |= any(f.severity in failing for f in kept)
        findings += kept
    sys.stdout.write(render(findings, args.format, __version__))
    print(summary(len(targets), findings), file=sys.stdout if args.format == "text" else sys.stderr)
    if any(f.code == "file-unreadable" for f in findings):
        return EXIT_USAGE
    return EXIT_BAD_ROBOT if failed else EXIT_OK


def _targets(args: argparse.Namespace, options: ReadOptions) -> tuple[list[Target], list[str]]:
    """What the FILE arguments name, in order: files as given, a folder's robot files, stdin; and
    the macro files below the folders (not checked, but counted in the run's time budget)."""
    if args.files.count(STDIN) > 1:
        raise UsageError("check: - (stdin) is given twice; it can be read once")
    if STDIN in args.files and args.xacro:
        raise UsageError("check -: stdin is read as URDF, not expanded; expand it first: xacro FILE | kinfk check -")
    if args.stdin_filename is not None and STDIN not in args.files:
        raise UsageError("check: --stdin-filename names what - (stdin) reads, and no - is given")
    targets: list[Target] = []
    macro_files: list[str] = []
    for file in args.files:
        if file == STDIN:
            targets.append(Target(args.stdin_filename or STDIN_LABEL, args.stdin_filename, stdin=True))
        elif os.path.isdir(file):
            walk = robot_files(file)
            if not walk.files:
                skipped = f" ({plural(len(walk.macro_files), '.xacro file')} of macros only)" if walk.macro_files else ""
                note(f"check: no robot files in {file}{skipped}; it looks for *.urdf and *.xacro files that describe a robot")
            targets += [Target(path, path) for path in walk.files]
            macro_files += walk.macro_files
            for link in walk.outside:  # the pull request's link to a file of the runner's: never read
                note(f"check: {link}: a symbolic link out of the folder's tree; not followed (name its target to check it)")
        elif args.robots_only and macro_file(file):
            continue
        else:
            path = _robot_file_or_path(file, options)
            targets.append(Target(path, path))
    return targets, macro_files


def _input_bytes(targets: list[Target], macro_files: list[str]) -> int:
    """The bytes of the robot files a run checks, for its time budget: each file given and every
    .urdf and .xacro file below each folder given, the macro files a folder's robot files include
    among them (a file that cannot be sized counts nothing; it is reported as it is checked)."""
    paths = {t.path for t in targets if t.path is not None and not t.stdin} | set(macro_files)
    total = 0
    for path in paths:
        with contextlib.suppress(OSError):
            total += os.stat(path).st_size
    return total


def _read_stdin() -> bytes:
    """stdin's bytes, never more than one past the size limit (the reader then refuses them)."""
    if sys.stdin is None:  # pythonw, or a service started without one
        raise UsageError("check -: there is no stdin to read")
    return sys.stdin.buffer.read(MAX_FILE_BYTES + 1)


def _robot_file_or_path(file: str, options: ReadOptions) -> str:
    """A robot name becomes its file; anything else is checked as given (missing files are findings)."""
    try:
        return robot_file(file, options)
    except KinfkError:
        return file
