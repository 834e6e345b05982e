"""The robot FILE argument of the subcommands, the options that say how to read it (--xacro-arg,
--package, --package-dir, --xacro, --xacro-env, --trust-xacro), where its mesh files may be read
from (--mesh-dir, --trust-meshes: the subcommands that read meshes), and the robot they load.

FILE ``-`` is standard input (``xacro robot.urdf.xacro | kinfk pose -``), read as a file is (at
most the reader's size limit) and named ``<stdin>`` in messages; it is URDF unless ``--xacro``
says xacro. Relative mesh paths and xacro includes in it are resolved from the working directory,
the folder a file named there would sit in.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
from collections.abc import Sequence

from ...errors import InputFileError, UnknownNameError
from ...robot import Robot
from ...urdf.read_options import ReadOptions
from ...urdf.reader import parse, read_robot_file
from ..command import UsageError
from ..messages import note

# xacro's own positional form, ``xacro robot.urdf.xacro prefix:=left_``: a NAME:=VALUE after FILE
# is an argument, not a file (a name that is not an identifier, say './a:=b', stays a file name).
XACRO_ARG = re.compile(r"[A-Za-z_][A-Za-z0-9_]*:=.*", re.DOTALL)
FILE_HELP = "'-' reads it from stdin (URDF; xacro with --xacro); NAME:=VALUE arguments after it set <xacro:arg> values"
FILES_HELP = "NAME:=VALUE arguments among them set <xacro:arg> values, as with xacro itself"
STDIN, STDIN_LABEL = "-", "<stdin>"


def add_robot_arguments(parser: argparse.ArgumentParser, several: bool = False) -> None:
    """FILE (one, or with ``several`` any number: ``args.files``) and how to read it, for every
    subcommand that reads a robot file (or name). Positionals are listed apart from options, so
    calling this after some options leaves FILE where it was in the help."""
    if several:
        parser.add_argument(
            "files",
            nargs="*",
            action=_FilesAndXacroArgs,
            metavar="FILE",
            help=f"URDF or xacro files, or installed robots' names (kinfk robots); {FILES_HELP}",
        )
    else:
        parser.add_argument(
            "file", metavar="FILE", help=f"URDF or xacro file, or an installed robot's name (kinfk robots); {FILE_HELP}"
        )
    parser.add_argument(
        "--xacro-arg",
        action="append",
        default=[],
        metavar="NAME:=VALUE",
        help="value of a <xacro:arg> of a .xacro file (repeatable; NAME:=VALUE after FILE is the same)",
    )
    parser.add_argument(
        "--package",
        action="append",
        default=[],
        metavar="NAME=PATH",
        help="where package://NAME/ and $(find NAME) live (repeatable)",
    )
    parser.add_argument(
        "--package-dir",
        action="append",
        default=[],
        metavar="DIR",
        help="a folder to crawl for packages (by package.xml name or folder name), as ROS_PACKAGE_PATH is (repeatable)",
    )
    parser.add_argument(
        "--xacro",
        action="store_true",
        default=None,
        help="expand the file with xacro whatever its name (files named *.xacro always are)",
    )
    parser.add_argument(
        "--xacro-env",
        action="append",
        default=[],
        metavar="NAME",
        help="environment variable that $(env NAME) and $(optenv NAME) may read (repeatable; default none)",
    )
    parser.add_argument(
        "--trust-xacro",
        action="store_true",
        help="run xacro with its full behaviour (Python expressions, any file, any environment variable): only for files you trust",
    )


def add_mesh_arguments(parser: argparse.ArgumentParser) -> None:
    """--mesh-dir and --trust-meshes, for every subcommand that reads (or resolves) mesh files."""
    parser.add_argument(
        "--mesh-dir",
        action="append",
        default=[],
        metavar="DIR",
        help="a folder mesh files may also be read from (repeatable); by default only the robot's own tree (up to its"
        " .git or package.xml), its packages' folders and --package/--package-dir folders are",
    )
    parser.add_argument(
        "--trust-meshes",
        action="store_true",
        help="read mesh files (and the files they name) wherever they are: only for robot files you trust",
    )


class _FilesAndXacroArgs(argparse.Action):
    """FILE... of ``several``: the NAME:=VALUE items among them are xacro arguments (``args.xacro_arg``)."""

    def __call__(
        self, parser: argparse.ArgumentParser, namespace: argparse.Namespace, values: object, option: object = None
    ) -> None:
        items = list(values) if isinstance(values, list) else []
        setattr(namespace, self.dest, [v for v in items if not XACRO_ARG.fullmatch(v)])
        take_xacro_args(namespace, items)


def take_xacro_args(args: argparse.Namespace, extra: Sequence[str]) -> list[str]:
    """Append the NAME:=VALUE items of ``extra`` (what the parser left over: those after FILE) to
    ``args.xacro_arg`` when the subcommand reads a robot file; returns the other items."""
    if not hasattr(args, "xacro_arg"):
        return list(extra)
    given = [item for item in extra if XACRO_ARG.fullmatch(item)]
    args.xacro_arg = [*args.xacro_arg, *given]  # a new list: never the parser's default
    return [item for item in extra if not XACRO_ARG.fullmatch(item)]


def read_options(args: argparse.Namespace) -> ReadOptions:
    """The options of :func:`add_robot_arguments` (and :func:`add_mesh_arguments`, where the
    subcommand has them) as the one value everything that reads the file is handed.

    Raises:
        UsageError: a ``--package`` or ``--xacro-arg`` is not NAME=PATH, NAME:=VALUE.
        ArgumentError: a ``--package-dir`` or ``--mesh-dir`` is not a folder.
    """
    return ReadOptions.of(
        xacro_args=parse_xacro_args(args.xacro_arg),
        packages=parse_packages(args.package),
        package_dirs=args.package_dir,
        xacro=args.xacro,
        trust_xacro=args.trust_xacro,
        xacro_env=args.xacro_env,
        mesh_dirs=getattr(args, "mesh_dir", ()),
        trust_meshes=getattr(args, "trust_meshes", False),
    )


def parse_packages(items: Sequence[str]) -> dict[str, str]:
    """``["pkg=/path"]`` -> ``{"pkg": "/path"}``."""
    packages = {}
    for item in items:
        name, sep, path = item.partition("=")
        if not sep or not name or not path:
            raise UsageError(f"--package {item}: expected NAME=PATH, e.g. --package my_robot=src/my_robot")
        packages[name] = path
    return packages


def parse_xacro_args(items: Sequence[str]) -> dict[str, str]:
    """``["prefix:=left_"]`` -> ``{"prefix": "left_"}`` (xacro's own NAME:=VALUE form)."""
    values = {}
    for item in items:
        name, sep, value = item.partition(":=")
        if not sep or not name:
            raise UsageError(f"--xacro-arg {item}: expected NAME:=VALUE, e.g. --xacro-arg prefix:=left_")
        values[name] = value
    return values


def robot_file(file: str, options: ReadOptions) -> str:
    """``file`` if it exists, else the file of the installed robot description of that name (also
    looked for in the packages of ``options.package_dirs``)."""
    if os.path.exists(file):
        return file
    from ...urdf.names import find_robot  # only names need the package search

    try:
        return str(find_robot(file, package_dirs=options.package_dirs))
    except UnknownNameError:
        if file.endswith((".urdf", ".xacro", ".xml")):  # meant as a file, not a name
            raise InputFileError(file, "no such file (nor an installed robot of that name; see kinfk robots)") from None
        raise


def read_stdin() -> bytes:
    """The robot file on stdin: at most one byte past the size limit (the reader refuses that many).
    A terminal is refused rather than waited on: nothing was piped in."""
    stream = getattr(sys.stdin, "buffer", None)
    if stream is None:
        raise InputFileError(STDIN_LABEL, "cannot be read (no standard input)")
    if sys.stdin.isatty():
        raise UsageError("FILE -: stdin is a terminal; pipe a robot into it, e.g. xacro robot.urdf.xacro | kinfk pose -")
    from ...urdf.safexml import MAX_FILE_BYTES

    try:
        return bytes(stream.read(MAX_FILE_BYTES + 1))
    except OSError as err:
        raise InputFileError(STDIN_LABEL, f"cannot be read: {err.strerror or err}") from None


def load_robot(args: argparse.Namespace, options: ReadOptions | None = None) -> Robot:
    """The robot of ``args.file`` (a path, a robot name or ``-``: stdin, URDF, or with --xacro a
    xacro file expanded as if it sat in the working directory), read as ``options`` (None:
    :func:`read_options` of ``args``) say. Errors that leave the poses defined are said on one
    stderr line: the first of them (one of :data:`~kinfk.catalogue.POSE_RULES`, a pose that is not
    what the file seems to say, first), how many there are and where to see them all."""
    options = read_options(args) if options is None else options
    stdin = args.file == STDIN
    file = STDIN_LABEL if stdin else robot_file(args.file, options)
    text = read_robot_file(file, options, data=read_stdin() if stdin else None)
    robot = Robot(parse(text.data, text.label, sources=text.sources))
    if args.xacro_arg and not options.expands(file):
        names = ", ".join(dict.fromkeys(item.partition(":=")[0] for item in args.xacro_arg))
        note(f"{file} is read as URDF, not expanded with xacro: its xacro arguments are not used ({names}); --xacro expands it")
    errors = [f for f in robot.findings if f.severity == "error"]
    if errors:
        from ...catalogue import POSE_RULES
        from ...check.report import line

        flag = (" --xacro" if args.xacro else "") + (" --trust-xacro" if args.trust_xacro else "")
        how = (
            f"kinfk check - lists them, given {'the URDF xacro makes of it' if args.xacro else 'the same input'}"
            if stdin else f"kinfk check{flag} {file} lists them"
        )  # fmt: skip
        first = next((f for f in errors if f.code in POSE_RULES), errors[0])
        count = "the file's one error" if len(errors) == 1 else f"the first of {len(errors)} errors"
        why = "it changes a pose, but blocks none" if first.code in POSE_RULES else "none blocks posing"
        note(f"{line(first)} ({count}; {why}; {how})")
    return robot
