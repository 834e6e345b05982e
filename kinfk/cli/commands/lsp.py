"""``kinfk lsp``: the language server for editors, on stdin and stdout (``pip install 'kinfk[lsp]'``)."""

from __future__ import annotations

import argparse
import importlib.util
import os
import sys

from ... import __version__
from ..command import EXIT_OK, EXIT_USAGE, UsageError, add_command, exit_codes
from ..options.time_budget import seconds

INSTALL = "pip install 'kinfk[lsp]'"


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = add_command(
        sub,
        "lsp",
        run,
        help="language server for editors: kinfk check's findings as you type (stdio)",
        description=(
            "Serve the Language Server Protocol on stdin and stdout for .urdf, .urdf.xacro and .xacro files:\n"
            "kinfk check's diagnostics on every change, quick fixes, hover and go to definition.\n"
            f"Needs pygls: {INSTALL}. Editors start it themselves; see docs/editors.md."
        ),
        epilog=f"examples:\n  kinfk lsp                       # what an editor runs\n{exit_codes(EXIT_OK, EXIT_USAGE)}",
    )
    parser.add_argument(
        "--time-budget",
        type=seconds(5),
        metavar="SECONDS",
        help="each check's time (default: as kinfk check FILE, 10 s plus 100 s per MB); a buffer past it is a check-budget error",
    )


def run(args: argparse.Namespace) -> int:
    if importlib.util.find_spec("pygls") is None:
        raise UsageError(f"lsp: the language server needs pygls: {INSTALL}")
    from ...lsp.server import make_server  # pygls loads only here

    # The protocol gets stdout's file to itself: fd 1 then points at stderr, so that nothing else
    # printed (by this process or the checker it starts) can break a message.
    sys.stdout.flush()
    protocol = os.fdopen(os.dup(sys.stdout.fileno()), "wb")
    os.dup2(sys.stderr.fileno(), sys.stdout.fileno())
    make_server(__version__, args.time_budget).start_io(sys.stdin.buffer, protocol)
    return EXIT_OK
