"""The one grammar of a number written as text, and what its written digits say about its value.

Every text number kinfk reads follows :data:`NUMBER`: URDF attributes (:mod:`kinfk.urdf.document`
and the raw-text scan of :mod:`kinfk.urdf.safexml`), ``-q``, ``--floating``, ``--planar`` and
``--point`` values, batch CSV cells (with a ``deg`` suffix, :data:`CELL`), copied CSV cells and
``--time-budget`` / ``--fps``; whole numbers (``--port``, ``--max-indent``, the port of a viewer
request's Host header, the PID in a partial output's name) follow :data:`WHOLE`. It is ASCII
decimal as C's ``strtod`` (urdfdom) reads it, where Python's ``float()`` would also take ``1_0`` as
10, Arabic-Indic or fullwidth digits and Unicode blanks around them. ``inf``, ``infinity`` and
``nan`` (in any case of their ASCII letters) are numbers of the grammar, so that each caller
refuses them as not finite in its own words. :data:`JSON_NUMBER` is the part of it that JSON
(RFC 8259) holds as written, for copied cells written to JSON Lines.

Not read here, and why: ``<robot version>`` parts are urdfdom's unsigned integers (leading blanks
and ``+``, :mod:`kinfk.urdf.reader`), not decimals; xacro expressions are Python, evaluated as
xacro evaluates them; .npy, Parquet and Arrow inputs hold binary numbers (their dtypes are checked,
text columns refused); meshes are read by trimesh in their formats' own grammars.

Every pattern here is unambiguous: each character of a text has one place to go in it, so a match
that fails backtracks over each character at most once and takes time linear in the text. The CLI
once had ``[0-9]+\\.?[0-9]*``, which splits a run of n digits in n ways, so a long cell of digits
ending in a letter took time growing with the square to refuse (docs/performance.md, "Measured
once"; tests/oracles/test_number_grammar.py feeds every path 1 MB).
The letters of inf and nan are spelt out as ASCII classes, not matched under ``re.IGNORECASE``:
Unicode case folding matches the dotless and dotted i (``ınf``, ``İnf``), which ``float()`` then
refuses with a ValueError instead of a finding.

The second half, :func:`written_range` and :func:`not_unit`, reads a number's digits: ``0.707106``
is what rounding or truncating anything in [0.7071055, 0.707107] to six decimals prints.
"""

from __future__ import annotations

import math
import re

# A finite decimal: digits with an optional fraction, or a fraction alone, then an optional exponent.
DECIMAL = r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?"
NUMBER = rf"{DECIMAL}|[+-]?(?:[iI][nN][fF](?:[iI][nN][iI][tT][yY])?|[nN][aA][nN])"
BLANK = r"[ \t\r\n]"  # XML's whitespace: what may surround a number, and separate a list of them
DEGREES = r"[ \t]*deg"  # the CLI's suffix for an angle: 90deg, 90 deg (lower case only)

NUMBER_TEXT = re.compile(NUMBER)  # fullmatch: one number, nothing around it
# A whole attribute of numbers separated by XML whitespace (none at all is an empty list).
NUMBERS = re.compile(rf"{BLANK}*(?:(?:{NUMBER})(?:{BLANK}+(?:{NUMBER}))*)?{BLANK}*")
# count -> that many finite numbers separated by single spaces: how exporters write them, read fast.
PLAIN_NUMBERS = {count: re.compile(" ".join([DECIMAL] * count)) for count in (1, 3, 4)}
# A -q value or a batch CSV cell: a number, maybe with the degrees suffix, blanks around it.
_SUFFIXED = rf"{BLANK}*({NUMBER})({DEGREES})?{BLANK}*"
SUFFIXED_TEXT = re.compile(_SUFFIXED)
CELL = re.compile(_SUFFIXED.encode())  # the same, for the bytes of a CSV cell
# RFC 8259's number: no '+', no leading zeros, digits on both sides of a '.'; a copied cell in this
# grammar goes to JSON Lines as written (a nanosecond time stamp keeps every digit).
JSON_NUMBER = re.compile(r"-?(?:0|[1-9][0-9]*)(?:\.[0-9]+)?(?:[eE][+-]?[0-9]+)?")


def read_number(text: str) -> tuple[float, bool] | None:
    """``'30deg'`` -> ``(30.0, True)``, ``' 0.5 '`` -> ``(0.5, False)``: a number of the grammar,
    maybe suffixed with ``deg`` (XML blanks around it, spaces or TABs before ``deg``).

    Returns:
        The value as written (degrees are not converted) and whether it carried the suffix; None
        when ``text`` is not such a number. inf and nan are returned, for the caller to refuse.
    """
    match = SUFFIXED_TEXT.fullmatch(text)
    if match is None:
        return None
    return float(match.group(1)), match.group(2) is not None


def positive(text: str) -> float | None:
    """A finite number > 0 written as ``text`` (nothing around it), else None: an option's value
    such as ``--time-budget 60`` or ``--fps 2``."""
    if not NUMBER_TEXT.fullmatch(text):
        return None
    value = float(text)
    return value if math.isfinite(value) and value > 0.0 else None


WHOLE = re.compile(r"[0-9]{1,18}")  # a count or a port: ASCII digits, as many as any such value needs


def whole(text: str) -> int | None:
    """A whole number >= 0 written as ``text`` (ASCII digits, nothing around it, at most 18 of
    them), else None: an option's value such as ``--port 7000`` or ``--max-indent 32``. ``int()``
    would also take ``' 7_000 '``, ``+7`` and Arabic-Indic digits, and refuse 4,301 digits with a
    ValueError of its own."""
    return int(text) if WHOLE.fullmatch(text) else None


def written_range(word: str) -> tuple[float, float]:
    """The values whose rounding or truncation to the digits of ``word`` prints ``word``.

    With u one unit in the last written digit (``0.707106``: 1e-6; ``1.5e-3``: 1e-4), rounding
    prints w for anything within u/2 of it, and truncating toward zero (what C's ``%f`` does not,
    but many exporters' own formatting does) for anything from w to u further from zero. Their
    union is [w - u/2, w + u] for w > 0, [w - u, w + u/2] for w < 0 and [-u, u] for a zero written
    with decimals. A number written without a decimal point is read as exact (exporters write
    ``0`` and ``1`` for exact values, and ``1e-05`` is the usual ``%g`` of 0.00001).

    Args:
        word: one number of :data:`DECIMAL` (``float(word)`` must succeed).

    Returns:
        (low, high), low <= float(word) <= high; infinite bounds for a number whose unit overflows.
    """
    value = float(word)
    mantissa, _, exponent = word.lower().partition("e")
    if "." not in mantissa:
        return value, value
    try:
        unit = 10.0 ** (int(exponent or 0) - len(mantissa.partition(".")[2]))
    except OverflowError:  # "1.5e999" is refused as not finite elsewhere; here it is just huge
        unit = math.inf
    if value > 0.0:
        return value - unit / 2.0, value + unit
    if value < 0.0:
        return value - unit, value + unit / 2.0
    return -unit, unit


# Float noise allowed on top of the written digits: a unit vector computed in double precision and
# printed with 17 digits is off by about 1e-16; 1e-9 leaves room for exporters' longer chains.
UNIT_TOL = 1e-9


def not_unit(norm: float, text: str) -> bool:
    """Whether a vector written as ``text`` (an axis, a quaternion) of length ``norm`` is not of unit
    length, judged by its own digits: True when no unit vector prints as ``text`` by rounding or
    truncating each component to the digits it is written with (plus :data:`UNIT_TOL`).

    Each component lies in its :func:`written_range`, so the vector meant lies in the box of those
    ranges. The box holds a unit vector exactly when its point nearest the origin is no further than
    1 and its point furthest from it no nearer (the box is connected and the length continuous);
    both are found component by component. So ``0 0.707106 0.707106`` (length 0.9999989, six
    decimals truncated) and ``0.707107 0.707107 0`` (rounded) are unit, and so is
    ``0 0 1.0000000000000002``; ``0 0 2`` is not, nor is an axis 1e-9 off written with 17 digits.

    Args:
        norm: the length of the vector as read (``math.hypot`` of its values).
        text: the attribute as written, numbers separated by blanks.
    """
    if norm == 1.0:
        return False
    nearest, furthest = [], []
    for word in text.split():
        low, high = written_range(word)
        furthest.append(max(-low, high))
        nearest.append(0.0 if low <= 0.0 <= high else min(abs(low), abs(high)))
    return math.hypot(*nearest) > 1.0 + UNIT_TOL or math.hypot(*furthest) < 1.0 - UNIT_TOL
