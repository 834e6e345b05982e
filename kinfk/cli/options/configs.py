"""``--configs`` and ``--trajectory``: the batch file options of ``pose``, ``jacobian``, ``view`` and
``export``. CSV and .npy are read by :func:`kinfk.data.read_configs`; here the command line says
what it did with their columns, and plans the Parquet jobs of ``pose`` (:func:`kinfk.data.pose_file`
writes them)."""

from __future__ import annotations

import argparse
import os
from collections.abc import Sequence

from ...data.columns import PoseColumns
from ...data.configs import ConfigSource, folder_holds, holding
from ...data.configs import read_configs as read_config_file
from ...data.files import dataset_files
from ...data.parquet import check_row_groups, open_parquet
from ...robot import Robot
from ..command import UsageError
from ..messages import note
from .joint_values import why_not_in_q


def add_strict_columns_option(parser: argparse.ArgumentParser, extra_use: str) -> None:
    parser.add_argument(
        "--strict-columns",
        action="store_true",
        help=f"refuse a batch CSV column that is not a joint (default: listed on stderr and {extra_use}; a column"
        " named close to a joint the header lacks is refused either way, as a likely typo)",
    )


def read_configs(
    path: str, robot: Robot, *, strict_columns: bool = False, all_degrees: bool = False, extra_use: str = "not used"
) -> ConfigSource:
    """The configurations in ``path`` for ``robot``; joints its CSV header leaves out (they sit at 0)
    and columns that are not joints (``extra_use`` says what becomes of them) are said once on stderr."""
    independent = set(robot.joint_names)
    not_in_q = {j.name: why_not_in_q(robot, j.name) for j in robot.joints if j.name not in independent}
    source = read_config_file(path, robot, strict_columns=strict_columns, all_degrees=all_degrees, not_in_q=not_in_q)
    if source.extra_names:
        note(
            f"columns of {path} that are not joints, {extra_use}: {_column_list(source.extra_names)} (--strict-columns refuses them)"
        )
    if source.missing:
        note(f"joints not in {path} sit at 0: {', '.join(source.missing)}")
    return source


def _column_list(names: Sequence[str]) -> str:
    """Column names for a note, quoted where a bare name would mislead (empty, padded, holding a comma)."""
    return ", ".join(f'"{n}"' if not n or n != n.strip() or "," in n else n for n in names)


def is_parquet(path: str) -> bool:
    """Whether ``--configs path`` means Parquet: a .parquet file, a folder, or a glob pattern."""
    if os.path.isfile(path):
        return path.lower().endswith(".parquet")
    return os.path.isdir(path) or path.lower().endswith(".parquet") or any(c in path for c in "*?[")


def refuse_folder_without_parquet(path: str) -> None:
    """``--configs DIR`` reads DIR's Parquet files: a folder holding none is refused, saying what it
    holds (a folder of CSV logs is the likely one) and how to give them."""
    if not os.path.isdir(path):
        return
    holds = folder_holds(path)
    if holds[".parquet"]:
        return
    example = next((files[0] for files in holds.values() if files), None)
    but = f" but {holding(holds)}: give one file at a time, e.g. --configs {example}" if example else ""
    raise UsageError(
        f"--configs {path}: a folder is read as a Parquet dataset (its *.parquet files, written to -o FOLDER),"
        f" and it holds no Parquet files{but}"
    )


def parquet_jobs(
    configs: str, output: str | None, robot: Robot, columns: PoseColumns, strict_columns: bool
) -> list[tuple[str, str, int]]:
    """``(input, output, rows)`` of every Parquet file of ``configs`` (a file, a folder, a glob),
    each file's columns checked for ``robot`` as ``columns`` reads them (a bad one is an error
    before anything is written);
    joints they leave at 0 and the columns they copy are said once on stderr, as for a CSV."""
    refuse_folder_without_parquet(configs)
    if output is None:
        raise UsageError("Parquet --configs needs -o OUT.parquet or -o FOLDER (Parquet is not printed)")
    files = dataset_files(configs)
    one = os.path.isfile(configs)
    folder = os.path.isdir(output) or output.endswith(("/", os.sep))
    if not one and not folder and os.path.exists(output):
        raise UsageError(f"-o {output}: is a file; a folder or a glob of Parquet files is written to a folder")
    if not one and output.lower().endswith(".parquet") and not folder:
        raise UsageError(f"-o {output}: {configs} holds {len(files)} file(s); give a folder, one output per input")
    if one and not folder and not output.lower().endswith(".parquet"):
        raise UsageError(f"-o {output}: Parquet output must be OUT.parquet or a folder")
    said: dict[tuple[tuple[str, ...], tuple[str, ...]], list[str]] = {}
    jobs = []
    for source, relative in files:
        reader = open_parquet(source)
        check_row_groups(reader, str(source))  # every file's row groups within the limit before any is written
        plan = columns.layout(reader.schema_arrow.names, robot, where=str(source))
        if strict_columns and plan.copied:
            raise UsageError(f"{source}: columns that are not joints: {', '.join(plan.copied)} (--strict-columns)")
        said.setdefault((plan.copied, plan.missing), []).append(str(source))
        target = os.path.join(output, *relative.parts) if (folder or not one) else output
        jobs.append((str(source), target, int(reader.metadata.num_rows)))
    for (copied, missing), sources in said.items():
        where = sources[0] if len(sources) == 1 else configs if len(said) == 1 else f"{sources[0]} (and {len(sources) - 1} more)"
        if copied:
            note(
                f"columns of {where} that are not joints, copied to the output: {_column_list(copied)} (--strict-columns refuses them)"
            )
        if missing:
            note(f"joints not in {where} sit at 0: {', '.join(missing)}")
    return jobs
