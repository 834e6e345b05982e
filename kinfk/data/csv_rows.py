"""The rows of a CSV of configurations, a chunk of lines at a time: RFC 4180 cells (a quoted cell
may hold commas), numbers of the one grammar (:mod:`kinfk.numbers`: ASCII decimal, no ``1_0``, XML
blanks around, maybe a ``deg`` suffix), and the cells of the columns that are not joints, as text.
Every problem names its line."""

from __future__ import annotations

import csv
import operator
from collections.abc import Sequence

import numpy as np

from ..errors import ConfigurationError, printable
from ..numbers import CELL  # a cell: a number of the one grammar, XML blanks around it, maybe a deg suffix
from .csv_header import Header, expected_csv

_PLAIN = b"0123456789.eE+-, \t\r\n"  # a chunk of only these bytes needs no per-field check (see parse_rows)
_BLANKS = b" \t\r\n"  # around a cell, as around a number


def parse_rows(
    path: str,
    rows: list[tuple[int, bytes]],
    header: Header,
    joint_names: Sequence[str],
    angular: np.ndarray,
    all_degrees: bool,
) -> tuple[np.ndarray, list[list[str]]]:
    """Rows of (line number, bytes) -> (n, dof) joint values in ``joint_names`` order (radians and
    metres; joints the header lacks at 0) and the other columns' cells.

    ``angular`` (dof,) says which joints take degrees (a ``deg`` cell, or every cell with
    ``all_degrees``); the others are prismatic and take metres only.

    Raises:
        ConfigurationError: naming ``path``, the line and what is wrong.
    """
    columns = list(header.joints)
    width, extra = header.width, header.extra
    if extra and any(b'"' in line for _, line in rows):  # a quoted cell may hold a comma
        fields = [_split_quoted(path, n, line) if b'"' in line else line.split(b",") for n, line in rows]
    else:
        fields = [line.split(b",") for _, line in rows]
    for (line_no, _), row in zip(rows, fields, strict=True):
        if len(row) != width:
            what = f"{width} values per row (the header names {width} columns)" if extra else (
                f"{width} numbers per row (the header names {width} joints)"
            )  # fmt: skip
            raise ConfigurationError(f"{path}:{line_no}: {len(row)} values; expected {what}")
    copied: list[list[str]] = []
    if extra:
        places = [k for k, _ in extra]
        try:  # one decode per cell, no call: the common case of a valid UTF-8 file
            copied = [[row[k].strip(_BLANKS).decode() for k in places] for row in fields]
        except UnicodeDecodeError:  # find and name the line
            copied = [[_cell(path, n, row[k]) for k in places] for (n, _), row in zip(rows, fields, strict=True)]
    # Digits, signs, '.', 'e' and blanks alone can only spell what both the grammar and float()
    # take (or what float() refuses too); only other bytes (inf, nan, '_', 'deg', non-ASCII) need a check.
    text = b"".join(line for _, line in rows)
    plain = not text.translate(None, _PLAIN)
    if extra:
        pick = operator.itemgetter(*header.positions)
        fields = [[pick(row)] for row in fields] if len(header.positions) == 1 else list(map(pick, fields))
        if not plain:  # the other columns' text may be what is not plain: look at the joints' cells alone
            text = b",".join(b",".join(row) for row in fields)
            plain = not text.translate(None, _PLAIN)
    suffixed = None
    try:
        if not plain and not all(CELL.fullmatch(t) for row in fields for t in row):
            raise ValueError
        if not plain and b"deg" in text:
            suffixed = np.array([[t.rstrip().endswith(b"deg") for t in row] for row in fields], dtype=bool).reshape(
                len(fields), len(columns)
            )
            fields = [[t.replace(b"deg", b"") for t in row] for row in fields]
        values = np.array(fields, dtype=float).reshape(len(fields), len(columns))
    except ValueError:
        # the grammar is a subset of float()'s, so a field numpy refused is one the grammar refuses
        line_no, c, t = next(
            (n, c, t) for (n, _), row in zip(rows, fields, strict=True) for c, t in enumerate(row) if not CELL.fullmatch(t)
        )
        expected = f"a number for joint '{joint_names[columns[c]]}'" if extra else f"{width} numbers per row"
        raise ConfigurationError(f"{path}:{line_no}: '{_shown(t)}' is not a number; expected {expected}") from None
    bad = np.flatnonzero(~np.isfinite(values).all(axis=1))
    if bad.size:
        raise ConfigurationError(f"{path}:{rows[int(bad[0])][0]}: NaN or infinite joint value; expected finite numbers")
    angular = angular[columns]  # per joint column
    if suffixed is not None:
        wrong = suffixed & ~angular
        if wrong.any():
            r, c = (int(i) for i in np.argwhere(wrong)[0])
            joint = joint_names[columns[c]]
            raise ConfigurationError(f"{path}:{rows[r][0]}: joint '{joint}' is prismatic; give metres, not degrees")
    degrees = suffixed
    if all_degrees:
        degrees = np.broadcast_to(angular, values.shape) if degrees is None else degrees | angular
    if degrees is not None:
        values = np.where(degrees, np.radians(values), values)
    q = np.zeros((values.shape[0], len(joint_names)))
    q[:, columns] = values
    return q, copied


def _shown(text: bytes) -> str:
    """A cell as a message shows it: at most 60 characters, escaped as every output is (printable)."""
    return printable(text.strip()[:60].decode("utf-8", "backslashreplace"), None)


def _split_quoted(path: str, line_no: int, line: bytes) -> list[bytes]:
    """The cells of a line holding a quoted cell, read as RFC 4180 (a quoted cell may hold commas)."""
    try:
        text = line.decode("utf-8")
    except UnicodeDecodeError:
        raise ConfigurationError(f"{path}:{line_no}: not UTF-8; expected a UTF-8 CSV") from None
    try:
        return [cell.encode("utf-8") for cell in next(csv.reader([text.rstrip("\r\n")]), [])]
    except csv.Error as err:  # a cell over the csv module's field limit, a bare CR
        raise ConfigurationError(f"{path}:{line_no}: not CSV ({err}); {expected_csv()}") from None


def _cell(path: str, line_no: int, cell: bytes) -> str:
    """A cell of a column that is not a joint, as text (blanks around it dropped)."""
    try:
        return cell.strip(_BLANKS).decode("utf-8")
    except UnicodeDecodeError:
        raise ConfigurationError(f"{path}:{line_no}: '{_shown(cell)}' is not UTF-8; expected a UTF-8 CSV") from None
