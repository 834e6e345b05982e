"""What every subcommand is made of: its parser (:class:`Parser`), the exit codes it ends with (and
the sentence of its epilog that lists them), and :class:`UsageError`, the command line's own error."""

from __future__ import annotations

import argparse
import re
import sys
from collections.abc import Callable, Mapping
from typing import Any, NoReturn

from ..errors import KinfkError, printable

EXIT_OK, EXIT_BAD_ROBOT, EXIT_USAGE, EXIT_OUTPUT, EXIT_UNSOLVED = 0, 1, 2, 3, 4
EXIT_SIGNAL = 128  # stopped by a signal: 128 + its number, as shells report it
MEANINGS = {
    EXIT_OK: "ok",
    EXIT_BAD_ROBOT: "the robot file is bad",
    EXIT_USAGE: "bad usage",
    EXIT_OUTPUT: "the output cannot be written (disk full, no permission)",
    EXIT_UNSOLVED: "a target was not solved",
}
STOPPED = "128+N stopped by signal N (130 SIGINT, 143 SIGTERM, 129 SIGHUP)"
EPILOG_WIDTH = 104  # the epilogs' widest line; RawDescriptionHelpFormatter prints them as written


class UsageError(KinfkError, ValueError):
    """A command-line value that cannot be used (exit code 2), e.g. ``-q elbow=abc``."""


def exit_codes(*codes: int, meanings: Mapping[int, str] | None = None, stopped: bool = False) -> str:
    """The epilog's sentence ``exit codes: 0 ok, 1 the robot file is bad, 2 bad usage.`` for a command
    that ends with ``codes``; ``meanings`` words a code the command's own way, ``stopped`` adds the
    signals. Broken between codes, never inside one, so each line stays within :data:`EPILOG_WIDTH`."""
    said = {**MEANINGS, **(meanings or {})}
    items = [f"{code} {said[code]}" for code in codes] + ([STOPPED] if stopped else [])
    lines = ["exit codes:"]
    for k, item in enumerate(items):
        item += "." if k == len(items) - 1 else ","
        if len(lines[-1]) + 1 + len(item) > EPILOG_WIDTH:
            lines.append(item)
        else:
            lines[-1] += " " + item
    return "\n".join(lines)


# The top-level --help's: every code main can return.
EXIT_CODES = exit_codes(EXIT_OK, EXIT_BAD_ROBOT, EXIT_USAGE, EXIT_OUTPUT, EXIT_UNSOLVED, stopped=True)


ARGPARSE_SHOWN = 300  # characters of argparse's own message shown (it may quote a value of 1 MB)


class Parser(argparse.ArgumentParser):
    """kinfk's parser and, as argparse makes every subparser of the parser's own class, each
    subcommand's: a usage error is one line, ``kinfk: error: MESSAGE; see kinfk pose --help``,
    exit code 2 (argparse's own prints its whole usage block first); and a value starting with ``-`` and
    a digit is a value (``-q -1.2,0,0.5``, ``--point 0 0 -2e-3``), as Python 3.13's argparse reads
    it (3.11 takes only ``-1`` and ``-1.5`` for negative numbers, anything else for an unknown option)."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = re.compile(r"-\.?[0-9]")  # no kinfk option starts so

    def error(self, message: str) -> NoReturn:
        refuse(self.prog, message)


def refuse(prog: str, message: str) -> NoReturn:
    """Say argparse's ``message`` about command ``prog`` (``kinfk pose``) on one line; exit 2."""
    print(f"kinfk: error: {printable(message, ARGPARSE_SHOWN)}; see {prog} --help", file=sys.stderr)
    raise SystemExit(EXIT_USAGE)


def add_command(
    sub: argparse._SubParsersAction[argparse.ArgumentParser],
    name: str,
    run: Callable[[argparse.Namespace], int],
    *,
    help: str,
    description: str,
    epilog: str,
) -> argparse.ArgumentParser:
    """The parser of subcommand ``name``, whose ``run(args)`` returns the exit code; the epilog is
    printed as written (its examples and exit codes keep their lines)."""
    parser = sub.add_parser(
        name, help=help, description=description, epilog=epilog, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.set_defaults(run=run)
    return parser
