"""The ``kinfk`` command line: argparse subcommands, one module each in :mod:`.commands` (pose,
ik, jacobian, check, view, tree, info, chain, robots, export, expand, lsp), the options they share in
:mod:`.options` (the robot FILE, -q, --floating/--planar, --quat, --configs), and beside them the
subcommand's frame and exit codes (:mod:`.command`), the batch outputs (:mod:`.output`), the words
for joints (:mod:`.describe`) and of messages (:mod:`.messages`).

:func:`main` is the one place that turns a :class:`~kinfk.KinfkError` into a one-line message on
stderr and an exit code: 0 ok, 1 the robot file is bad, 2 bad usage (unknown joint or link,
unparsable value, missing or unreadable input file), 3 the output cannot be written (disk full, no
permission, read-only folder, stdout closed with an error; a closed pipe such as ``| head`` is not
an error), 4 a target ``kinfk ik`` was given is not reached. SIGINT, SIGTERM and SIGHUP end a command cleanly (an output being written is removed)
with exit code 128 + the signal number: 130, 143, 129. Nothing here computes kinematics or parses XML.
"""

from .main import main as main
