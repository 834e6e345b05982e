"""The words of the page's ``kinfk pose`` (and after a drag ``kinfk ik``) command line that come from the robot and how it was read,
quoted for a POSIX shell (the page adds ``-q NAME=VALUE`` from its sliders: kinematics.js).

The command must run as printed, from the folder the viewer ran in, and give the pose the page
shows: so it names the file that was read (a xacro file, not ``FILE#expanded``, the name kinfk's
messages give its output) and repeats how it was read: the xacro arguments, ``--package``,
``--package-dir``, ``--xacro``, ``--xacro-env`` and ``--trust-xacro`` of the
:class:`~kinfk.ReadOptions` the viewer was given (the mesh options are left out: ``kinfk pose``
reads no mesh).

File, link and joint names come from untrusted files, so every word is quoted
(:func:`shell_word`), and the text never holds a raw control, bidi or invisible character.
"""

from __future__ import annotations

import re
import shlex
from collections.abc import Sequence

from ..model import RobotModel
from ..urdf.read_options import ReadOptions

EXPANDED = "#expanded"  # kinfk.urdf.reader's suffix for the URDF xacro made of a file
_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")  # a xacro argument kinfk takes as NAME:=VALUE after FILE


def shell_word(text: str) -> str:
    """``text`` as one word of a shell command line: :func:`shlex.quote` (POSIX), or when ``text``
    holds a character ``str.isprintable`` refuses (controls such as a newline or ESC, bidi
    overrides, invisible format characters, a non-UTF-8 file name's bytes), ANSI-C quoting
    ``$'...'`` with those characters as their UTF-8 bytes ``\\xHH`` (POSIX.1-2024 and bash, zsh,
    ksh, busybox sh; not dash 0.5): the text shown is then plain ASCII where it could mislead."""
    if text.isprintable():
        return shlex.quote(text)
    out = []
    for character in text:
        if character in "\\'":
            out.append("\\" + character)
        elif character.isprintable():
            out.append(character)
        else:
            try:
                data = character.encode("utf-8", "surrogateescape")  # a file name's undecodable byte
            except UnicodeEncodeError:
                data = character.encode("utf-8", "surrogatepass")
            out.append("".join(f"\\x{byte:02x}" for byte in data))
    return "$'" + "".join(out) + "'"


def option_word(option: str, value: str) -> str:
    """``option value`` as shell words; ``option=value`` when ``value`` starts with ``-`` (which
    argparse would take for an option)."""
    return f"{option}={shell_word(value)}" if value.startswith("-") else f"{option} {shell_word(value)}"


def head(model: RobotModel, options: ReadOptions, verb: str = "pose") -> str:
    """``kinfk pose FILE [how it was read]`` (or another ``verb`` reading the robot as pose does:
    ``ik``), quoted: the command up to ``--link``."""
    file = model.file.removesuffix(EXPANDED)
    expanded = file != model.file
    words = ["kinfk", verb, shell_word("./" + file if file.startswith("-") else file)]
    if expanded:
        for name, value in options.xacro_args.items():
            argument = f"{name}:={value}"
            words.append(shell_word(argument) if _IDENTIFIER.fullmatch(name) else option_word("--xacro-arg", argument))
        if options.xacro and not file.endswith(".xacro"):
            words.append("--xacro")
        words += [option_word("--package", f"{name}={path}") for name, path in options.packages.items()]
        words += [option_word("--package-dir", str(folder)) for folder in options.package_dirs]
        words += [option_word("--xacro-env", name) for name in options.xacro_env]
        if options.trust_xacro:
            words.append("--trust-xacro")
    return " ".join(words)


def names(values: Sequence[str], option: str) -> list[str]:
    """Each of ``values`` (link or joint names) as the start of its option's words: ``--link NAME``,
    or for ``-q`` the ``-q NAME`` the page appends ``=VALUE`` to (``-q=NAME`` for a name starting
    with ``-``)."""
    return [option_word(option, value) for value in values]
