"""Joint values read from a table: columns named like the joints, or one list column of states.

A table is a pyarrow ``Table`` or ``RecordBatch``, or a pandas ``DataFrame`` (a Dask partition).
Joint values come from columns named like the joints (``robot.joint_names``; a joint without a
column sits at 0, as in a batch CSV, and is listed in :attr:`Layout.missing`) or from one list /
fixed-size-list column (``state_column``, e.g. LeRobot's ``observation.state``) whose entries are
joints in ``state_order`` (default ``robot.joint_names``). Every problem is a
:class:`~kinfk.ConfigurationError` whose one-line message starts with ``where``
(``data/part-0.parquet, row group 3``) and names the column (and the row, 0-based in the table).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import CloseMatches, ConfigurationError, UnknownNameError
from .arrow import pyarrow

if TYPE_CHECKING:
    from ..robot import Robot

TYPO_RATIO = 0.8  # a column this close to a joint the table lacks is refused, as a batch CSV's header does


@dataclass(frozen=True)
class Layout:
    """Where a table's joint values are: ``joints`` maps column -> joint index in q (named columns),
    or ``state_column`` holds ``order`` (joint indices) per row; ``missing`` names the joints that
    sit at 0; ``copied`` the table's other columns, in its order."""

    joints: tuple[tuple[str, int], ...]
    state_column: str | None
    order: tuple[int, ...]
    missing: tuple[str, ...]
    copied: tuple[str, ...]

    @property
    def read(self) -> tuple[str, ...]:
        """The columns holding joint values."""
        return (self.state_column,) if self.state_column is not None else tuple(c for c, _ in self.joints)


def layout(
    names: Sequence[str],
    robot: Robot,
    *,
    state_column: str | None = None,
    state_order: Sequence[str] | None = None,
    where: str = "",
) -> Layout:
    """The :class:`Layout` of a table with columns ``names`` for ``robot``.

    Raises:
        ConfigurationError: ``state_column`` is not a column; no column is a joint; a column is
            named like a joint that takes no value in q (mimic, fixed, floating, planar) or close
            to a joint the table lacks (a likely typo); ``state_order`` repeats a joint.
        UnknownNameError: ``state_order`` names a joint the robot does not have.
    """
    at = f"{where}: " if where else ""
    index = {name: k for k, name in enumerate(robot.joint_names)}
    if state_column is not None:
        if state_column not in names:
            raise ConfigurationError(f"{at}no column '{state_column}'{_close(state_column, names)}; expected the state column")
        order_names = tuple(robot.joint_names if state_order is None else state_order)
        for name in order_names:
            if name not in index:
                raise UnknownNameError("joint", name, robot.joint_names, robot.name, looked="state order")
        repeated = [n for k, n in enumerate(order_names) if n in order_names[:k]]
        if repeated:
            raise ConfigurationError(f"state order: joint '{repeated[0]}' appears twice")
        order = tuple(index[n] for n in order_names)
        missing = tuple(n for n in robot.joint_names if n not in order_names)
        copied = tuple(n for n in names if n != state_column)
        return Layout((), state_column, order, missing, copied)
    if state_order is not None:
        raise ConfigurationError("state_order applies to a state_column; named columns say their joints")
    others = {j.name for j in robot.joints if j.name not in index}
    taken = [n for n in names if n in others]
    if taken:
        kind = robot.joint(taken[0]).type
        why = "a mimic follower" if taken[0] in robot.model.mimic_of else f"a {kind} joint"
        raise ConfigurationError(f"{at}column '{taken[0]}' is {why}, which takes no value in q; drop or rename the column")
    joints = tuple((n, index[n]) for n in names if n in index)
    if not joints:
        raise ConfigurationError(
            f"{at}no column is a joint of robot '{robot.name}' (columns: {_shown(names)}); expected columns named like"
            f" its joints ({_shown(robot.joint_names)}) or a state column (--state-column)"
        )
    close_matches = CloseMatches()  # one budget for every column: a table of many against a robot of many
    given = {n for n, _ in joints}
    lowered = {n.lower(): n for n in robot.joint_names if n not in given}
    for name in names:
        close = close_matches(name.lower(), lowered, n=1, cutoff=TYPO_RATIO) if name not in given else []
        if close:
            raise ConfigurationError(
                f"{at}column '{name}' is not a joint of robot '{robot.name}'; did you mean '{lowered[close[0]]}'? (a column"
                " this close to a joint's name is refused as a likely typo; rename it if it is not one)"
            )
    missing = tuple(n for n in robot.joint_names if n not in given)
    return Layout(joints, None, (), missing, tuple(n for n in names if n not in given))


def _shown(names: Sequence[str], limit: int = 8) -> str:
    return ", ".join(names[:limit]) + (", ..." if len(names) > limit else "")


def _close(name: str, names: Sequence[str]) -> str:
    close = CloseMatches()(name, names, n=1, cutoff=0.6)
    return f" (did you mean '{close[0]}'?)" if close else f" (columns: {_shown(names)})"


def column_names(table: Any) -> list[str]:
    """The column names of a pyarrow Table or RecordBatch, or a pandas DataFrame."""
    if hasattr(table, "schema") and hasattr(table, "column_names"):
        return list(table.column_names)
    return [str(c) for c in table.columns]


def states(
    table: Any,
    robot: Robot,
    *,
    state_column: str | None = None,
    state_order: Sequence[str] | None = None,
    where: str = "",
    plan: Layout | None = None,
) -> np.ndarray:
    """The joint values of every row of ``table``: (n, dof) float64, C-contiguous, in
    ``robot.joint_names`` order (radians, metres); joints the table does not hold sit at 0.

    ``plan`` (a :func:`layout` of the table's columns) skips working the layout out again, for
    the row groups of one file.

    Raises:
        ConfigurationError: as :func:`layout` says; a joint column or the state column's values
            are not numbers (or are null); a state entry's length is not that of the order; a
            value is NaN or infinite. The message starts with ``where`` and names the column.
        UnknownNameError: ``state_order`` names a joint the robot does not have.
        ArgumentError: pyarrow is not installed.
    """
    names = column_names(table)
    plan = plan or layout(names, robot, state_column=state_column, state_order=state_order, where=where)
    at = f"{where}: " if where else ""
    n = len(table)
    q = np.zeros((n, robot.dof))
    if plan.state_column is not None:
        q[:, plan.order] = _list_values(_arrow_column(table, plan.state_column), len(plan.order), plan.state_column, at)
    else:
        for name, k in plan.joints:
            q[:, k] = _numbers(_arrow_column(table, name), name, at)
    return q


def _arrow_column(table: Any, name: str) -> Any:
    """Column ``name`` as one pyarrow Array (a pandas column converted: NaN stays NaN, not null)."""
    pa = pyarrow()[0]
    if isinstance(table, pa.RecordBatch):
        return table.column(name)
    if isinstance(table, pa.Table):
        return table.column(name).combine_chunks()
    try:
        return pa.array(table[name], from_pandas=False)
    except (pa.ArrowException, TypeError, ValueError) as err:
        raise ConfigurationError(f"column '{name}' cannot be read as numbers or lists of numbers ({_first(err)})") from None


def _first(err: BaseException) -> str:
    return (str(err).splitlines() or [type(err).__name__])[0][:200]


def _numeric(array: Any, name: str, at: str, what: str) -> np.ndarray:
    """A numeric pyarrow Array as float64 numpy values; anything else, or a null, is an error."""
    pa = pyarrow()[0]
    kind = array.type
    if not (pa.types.is_integer(kind) or pa.types.is_floating(kind)):
        raise ConfigurationError(f"{at}column '{name}' holds {what}{kind}; expected numbers (joint values)")
    if array.null_count:
        row = int(np.flatnonzero(~np.asarray(array.is_valid()))[0])
        raise ConfigurationError(f"{at}column '{name}', row {row}: null joint value; expected numbers")
    return np.asarray(array.to_numpy(zero_copy_only=False), dtype=np.float64)


def _finite(values: np.ndarray, name: str, at: str) -> None:
    bad = ~np.isfinite(values)
    if bad.any():
        row = int(np.flatnonzero(bad.reshape(len(values), -1).any(axis=1))[0])
        raise ConfigurationError(f"{at}column '{name}', row {row}: NaN or infinite joint value; expected finite numbers")


def _numbers(array: Any, name: str, at: str) -> np.ndarray:
    values = _numeric(array, name, at, "")
    _finite(values, name, at)
    return values


def _joints(count: int) -> str:
    return f"{count} joint{'' if count == 1 else 's'}"


def _list_values(array: Any, width: int, name: str, at: str) -> np.ndarray:
    """(n, width) values of a list or fixed-size-list column whose every entry has ``width`` numbers."""
    pa, pc, _ = pyarrow()
    kind = array.type
    fixed = pa.types.is_fixed_size_list(kind)
    if not (fixed or pa.types.is_list(kind) or pa.types.is_large_list(kind)):
        raise ConfigurationError(f"{at}column '{name}' holds {kind}; expected a list of {width} joint values per row")
    if array.null_count:
        row = int(np.flatnonzero(~np.asarray(array.is_valid()))[0])
        raise ConfigurationError(f"{at}column '{name}', row {row}: null state; expected a list of {width} joint values")
    if fixed and kind.list_size != width:
        raise ConfigurationError(
            f"{at}column '{name}' holds lists of {kind.list_size} values; the state order names {_joints(width)}"
        )
    if not fixed:
        lengths = np.asarray(pc.list_value_length(array))
        wrong = np.flatnonzero(lengths != width)
        if wrong.size:
            row = int(wrong[0])
            raise ConfigurationError(
                f"{at}column '{name}', row {row}: a list of {int(lengths[row])} values; the state order names {_joints(width)}"
            )
    values = _numeric(array.flatten(), name, at, "lists of ")
    values = values.reshape(len(array), width)
    _finite(values, name, at)
    return values
