"""The words of the command line's messages: a value as a message quotes it (:func:`shown`), a note
on stderr (:func:`note`), numbers (:func:`fmt`) and counts (:func:`plural`)."""

from __future__ import annotations

import sys
from collections.abc import Sequence

import numpy as np

from ..errors import printable

SHOWN_VALUE = 60  # characters of a refused value a message quotes: enough to know it, one short line for 1 MB


def shown(text: str) -> str:
    """A value from the command line or a file, as a message quotes it (escaped, at most
    :data:`SHOWN_VALUE` characters and a count of the rest)."""
    return printable(text, SHOWN_VALUE)


def note(message: str) -> None:
    print(f"kinfk: {printable(message, None)}", file=sys.stderr)  # notes name joints, columns, files


def fmt(values: Sequence[float] | np.ndarray, width: int = 0) -> str:
    """Numbers to 6 decimals, -0 shown as 0."""
    return " ".join(f"{round(float(v), 6) + 0.0: {width}.6f}" for v in values)  # + 0.0 turns -0.0 into 0.0


def plural(count: int, noun: str) -> str:
    """``1 link``, ``2 links``."""
    return f"{count} {noun}{'' if count == 1 else 's'}"
