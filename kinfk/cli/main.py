"""``kinfk``'s entry point: the parser of the subcommands, and the one place that turns an error into
its one line on stderr and its exit code (listed in :mod:`kinfk.cli`)."""

from __future__ import annotations

import argparse
import importlib
import os
import signal
import sys
import threading
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from types import FrameType
from typing import Any

from .. import __version__
from ..errors import InvalidRobotError, KinfkError, OutputError, printable
from ..solver import kernel_description
from .command import EXIT_BAD_ROBOT, EXIT_CODES, EXIT_OK, EXIT_OUTPUT, EXIT_SIGNAL, EXIT_USAGE, Parser, refuse

STOP_SIGNALS = tuple(getattr(signal, name) for name in ("SIGTERM", "SIGHUP") if hasattr(signal, name))


class Stopped(BaseException):
    """SIGTERM or SIGHUP arrived: unwinds like KeyboardInterrupt, so outputs being written are removed."""

    def __init__(self, signum: int) -> None:
        self.signum = signum
        super().__init__(signum)


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``kinfk`` with ``argv`` (default ``sys.argv[1:]``); returns the exit code."""
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = _parser(argv)
    args, extra = parser.parse_known_args(argv)
    if extra:  # NAME:=VALUE after FILE is a xacro argument, as with xacro itself
        from .options.robot_file import take_xacro_args

        extra = take_xacro_args(args, extra)
        if extra:
            refuse(f"kinfk {args.command}", f"unrecognized arguments: {' '.join(extra)}")  # as parse_args says it
    stdout = sys.stdout
    try:
        with _stop_signals():
            sys.stdout = _Stdout(stdout)
            code = int(args.run(args))
            sys.stdout.flush()  # a full disk behind stdout shows at the last flush
            return code
    except InvalidRobotError as err:
        return _fail(err, EXIT_BAD_ROBOT)
    except OutputError as err:
        if err.file == "stdout":
            _discard_stdout(stdout)
        return _fail(err, EXIT_OUTPUT)
    except KinfkError as err:  # unknown names, bad values, missing files
        return _fail(err, EXIT_USAGE)
    except BrokenPipeError:  # `kinfk pose ... | head`
        _discard_stdout(stdout)
        return EXIT_OK
    # The last resorts: each is a KinfkError where it is known to happen; one nobody foresaw is
    # still one line naming what it can, not a traceback.
    except OSError as err:  # a path the system refused (a name too long, a loop of links, ...)
        where = f"{os.fsdecode(err.filename)}: " if err.filename is not None else ""
        print(f"kinfk: {printable(where + (err.strerror or str(err)), None)}", file=sys.stderr)
        return EXIT_USAGE
    except MemoryError:  # an input whose size is a documented limit (README, Limitations)
        print("kinfk: out of memory: the input is too large for the memory this process may use", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("kinfk: interrupted (SIGINT)", file=sys.stderr)
        return EXIT_SIGNAL + signal.SIGINT
    except Stopped as stop:
        print(f"kinfk: stopped by {signal.Signals(stop.signum).name}", file=sys.stderr)
        return EXIT_SIGNAL + stop.signum
    finally:
        sys.stdout = stdout


def _fail(err: KinfkError, code: int) -> int:
    print(f"kinfk: {printable(str(err), None)}", file=sys.stderr)  # a message can quote a file's names
    return code


class _Stdout:
    """sys.stdout while a command runs: a failed write is an :class:`OutputError` naming stdout."""

    def __init__(self, stream: Any) -> None:
        self._stream = stream

    # try/except written out in both: a context manager would cost each write more than the write
    # (pose --all prints a line at a time)
    def write(self, text: str) -> int:
        try:
            return int(self._stream.write(text))
        except BrokenPipeError:
            raise
        except OSError as err:
            raise OutputError("stdout", err.strerror or str(err)) from None

    def flush(self) -> None:
        try:
            self._stream.flush()
        except BrokenPipeError:
            raise
        except OSError as err:
            raise OutputError("stdout", err.strerror or str(err)) from None

    def __getattr__(self, name: str) -> Any:
        return getattr(self._stream, name)


def _discard_stdout(stdout: Any) -> None:
    """Point the real stdout at /dev/null, so the interpreter's flush at exit does not fail again."""
    try:
        os.dup2(os.open(os.devnull, os.O_WRONLY), stdout.fileno())
    except (OSError, ValueError, AttributeError):  # not a real file (captured in tests): nothing to flush at exit
        pass


@contextmanager
def _stop_signals() -> Iterator[None]:
    """SIGTERM and SIGHUP raise :class:`Stopped` while inside (once: a second signal during the
    clean-up is ignored, so the clean-up finishes). A signal already ignored (``nohup`` ignores
    SIGHUP) or handled by the caller is left so. Only the main thread can set handlers."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    stopping: list[int] = []

    def handler(signum: int, frame: FrameType | None) -> None:
        if not stopping:
            stopping.append(signum)
            raise Stopped(signum)

    previous = {sig: signal.signal(sig, handler) for sig in STOP_SIGNALS if signal.getsignal(sig) is signal.SIG_DFL}
    try:
        yield
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)


# command -> module that defines it; only the module of the command being run is imported, so a
# `kinfk pose` query does not pay for `check` or `view` (the top-level --help imports them all).
COMMANDS = {
    "pose": "kinfk.cli.commands.pose",
    "jacobian": "kinfk.cli.commands.jacobian",
    "ik": "kinfk.cli.commands.ik",
    "check": "kinfk.cli.commands.check",
    "view": "kinfk.cli.commands.view",
    "tree": "kinfk.cli.commands.tree",
    "info": "kinfk.cli.commands.info",
    "chain": "kinfk.cli.commands.chain",
    "robots": "kinfk.cli.commands.robots",
    "export": "kinfk.cli.commands.export",
    "expand": "kinfk.cli.commands.expand",
    "lsp": "kinfk.cli.commands.lsp",
}


def _parser(argv: Sequence[str]) -> argparse.ArgumentParser:
    parser = Parser(  # and every subcommand's parser: add_subparsers makes them of the parser's class
        prog="kinfk",
        description="Forward kinematics of URDF robots: where is every link at joint values q? (and kinfk ik: which q puts a link there)",
        epilog=f"{EXIT_CODES} Example: kinfk pose robots/ur5.urdf -q elbow_joint=90deg",
    )
    parser.add_argument("--version", action="version", version=f"kinfk {__version__} (kernel: {kernel_description()})")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    chosen = next((a for a in argv if not a.startswith("-")), None)
    modules = [COMMANDS[chosen]] if chosen in COMMANDS else list(dict.fromkeys(COMMANDS.values()))
    for name in modules:
        importlib.import_module(name).add_parser(sub)
    return parser


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
