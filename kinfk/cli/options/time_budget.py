"""``--time-budget SECONDS`` (check, lsp): a positive, finite number of seconds, in the one number
grammar (:mod:`kinfk.numbers`: no ``1_0``)."""

from __future__ import annotations

import argparse
from collections.abc import Callable

from ...numbers import positive
from ..messages import shown


def seconds(example: int) -> Callable[[str], float]:
    """The argparse type of ``--time-budget``, its refusal giving ``example`` seconds."""

    def parse(text: str) -> float:
        value = positive(text)
        if value is None:
            raise argparse.ArgumentTypeError(
                f"'{shown(text)}' is not a time budget; expected a number of seconds > 0, e.g. {example}"
            )
        return value

    return parse
