"""The header line of a CSV of configurations: which column holds which joint, and which columns are not joints.

A column that is not a joint (a log's ``time``, pandas' unnamed index column ``""`` or
``Unnamed: 0``) is kept aside, to be copied to the output, unless ``strict`` refuses it. Two kinds
are always refused, since ignoring them would pose a configuration the file did not mean:

- a name close to a joint the header lacks (``elbw_joint`` for ``elbow_joint``, ``Elbow_Joint``):
  a typo, whose joint would otherwise sit at 0 unnoticed. Close is difflib's ratio of the
  lower-cased names >= :data:`TYPO_RATIO`; a column close to a joint the header does hold
  (``elbow_joint_velocity`` next to ``elbow_joint``) is not a typo of it.
- the name of a joint that is not in q (a mimic follower, a fixed, floating or planar joint).

A first line of numbers only (``0,0.5,-1.2``, as a ROS log or ``np.savetxt`` writes) is a file
without a header: said so, with the header it needs, rather than read as columns named ``0``.
"""

from __future__ import annotations

import csv
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from ..errors import CloseMatches, ConfigurationError, UnknownNameError
from ..numbers import read_number

TYPO_RATIO = 0.8  # 'elbw' ~ 'elbow' (0.89) and 'shoulder_pan' ~ 'shoulder_pan_joint' (0.8); 'index' ~ 'index_joint' (0.63) is not


@dataclass(frozen=True)
class Header:
    """Columns of a CSV header: ``joints[k]`` is the joint index (in q) of the k-th joint column,
    found at row position ``positions[k]``; ``extra`` holds (position, name) of the other columns."""

    width: int
    joints: tuple[int, ...]
    positions: tuple[int, ...]
    extra: tuple[tuple[int, str], ...]

    @property
    def extra_names(self) -> tuple[str, ...]:
        return tuple(name for _, name in self.extra)


def expected_csv() -> str:
    """What a csv.Error's message says was expected (the header's and the rows' alike)."""
    return f"expected RFC 4180 CSV (lines ending in LF or CRLF, cells under {csv.field_size_limit()} characters)"


def read_header(
    path: str,
    line: bytes,
    joint_names: Sequence[str],
    robot_name: str,
    not_in_q: Mapping[str, str],
    strict: bool,
) -> Header:
    """The header ``line`` of ``path`` -> its :class:`Header`; every problem names line 1.

    ``not_in_q`` maps the robot's other joints to why they take no value (refused as columns);
    ``strict`` refuses every column that is not a joint (``--strict-columns``).
    """
    if line.startswith((b"\xff\xfe", b"\xfe\xff")) or b"\x00" in line:
        raise ConfigurationError(f"{path}:1: UTF-16 text; expected a UTF-8 (or ASCII) CSV")
    body = line.removeprefix(b"\xef\xbb\xbf")
    try:
        text = body.decode("utf-8")
    except UnicodeDecodeError as err:
        raise ConfigurationError(f"{path}:1: not UTF-8 (byte 0x{body[err.start]:02x}, Latin-1?); expected a UTF-8 CSV") from None
    try:
        row = next(csv.reader([text.rstrip("\r\n")], skipinitialspace=True), [])  # RFC 4180: "a,b" is one name
    except csv.Error as err:  # a name over the csv module's field limit, a bare CR (old Mac line endings)
        raise ConfigurationError(f"{path}:1: the header is not CSV ({err}); {expected_csv()}") from None
    columns = [c.strip() for c in row]
    expected = f"expected a header of joint names, e.g. {','.join(joint_names[:3])}"
    if columns and all(read_number(c) is not None for c in columns):  # 0,0.5,-1.2: a row where the header should be
        raise ConfigurationError(f"{path}:1: {_no_header(len(columns), joint_names, robot_name)}")
    if not text.strip() or (strict and any(not c for c in columns)):
        raise ConfigurationError(f"{path}:1: {expected}" + (" (--strict-columns: a column has no name)" if text.strip() else ""))
    index = {name: k for k, name in enumerate(joint_names)}
    seen: dict[str, int] = {}  # name -> its column (1-based): one pass, however long the header
    joints, positions, extra = [], [], []
    for number, column in enumerate(columns, start=1):
        if column in seen:
            kind = "joint" if column in index else "column"
            raise ConfigurationError(
                f"{path}:1: {kind} '{column}' appears twice in the header (columns {seen[column]} and {number})"
            )
        seen[column] = number
        if column in index:
            joints.append(index[column])
            positions.append(number - 1)
        elif column in not_in_q:
            raise ConfigurationError(f"{path}:1: header: column '{column}': {not_in_q[column]}; drop the column")
        elif strict:
            raise ConfigurationError(
                f"{path}:1: header: {UnknownNameError('joint', column, joint_names, robot_name)} (--strict-columns)"
            )
        else:
            extra.append((number - 1, column))
    if extra:
        _refuse_typos(path, extra, [n for n in joint_names if n not in seen], robot_name)
    if extra and not joints:
        raise ConfigurationError(f"{path}:1: no column of the header is a joint of robot '{robot_name}'; {expected}")
    return Header(len(columns), tuple(joints), tuple(positions), tuple(extra))


def _no_header(width: int, joint_names: Sequence[str], robot_name: str) -> str:
    """What to say of a first line of ``width`` numbers: the header it lacks, in joint_names order."""
    names = ",".join(joint_names[:12]) + (",..." if len(joint_names) > 12 else "")
    return (
        f"no header: line 1 is {width} number{'s' if width != 1 else ''}; a CSV of configurations starts with a line"
        f" naming the joint of each column, e.g. {names} (the {len(joint_names)} joints of robot '{robot_name}', in order)"
    )


def _refuse_typos(path: str, extra: list[tuple[int, str]], absent: list[str], robot_name: str) -> None:
    """A column whose name is close to a joint the header lacks is a usage error naming both."""
    lowered = {name.lower(): name for name in absent}
    close_matches = CloseMatches()  # one budget for every column
    for _, column in extra:
        close = close_matches(column.lower(), lowered, n=1, cutoff=TYPO_RATIO)
        if close and column:
            raise ConfigurationError(
                f"{path}:1: header: column '{column}' is not a joint of robot '{robot_name}'; did you mean"
                f" '{lowered[close[0]]}'? (a column this close to a joint's name is refused as a likely typo;"
                " rename it if it is not one)"
            )
