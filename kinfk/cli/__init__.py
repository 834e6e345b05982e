"""The ``kinfk`` command line: argparse subcommands, one module each (pose, check, view,
tree, info, chain, robots), and the options and output they share.

:func:`main` is the one place that turns a :class:`~kinfk.KinfkError` into a one-line message on
stderr and an exit code: 0 ok, 1 the robot file is bad, 2 bad usage (unknown joint or link,
unparsable value, missing or unreadable input file), 3 the output cannot be written (disk full, no
permission, read-only folder, stdout closed with an error; a closed pipe such as ``| head`` is not
an error). SIGINT, SIGTERM and SIGHUP end a command cleanly (an output being written is removed)
with exit code 128 + the signal number: 130, 143, 129. Nothing here computes kinematics or parses XML.
"""

from .main import main as main
