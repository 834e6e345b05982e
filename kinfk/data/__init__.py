"""Datasets: joint values read from tables (pyarrow, pandas) and link poses written beside them,
Parquet files streamed row group by row group (:func:`pose_file`), CSV and .npy files of
configurations streamed chunk by chunk (:func:`read_configs`).

pyarrow is imported only when a table is read or written (see :mod:`kinfk.data.arrow`).
"""

from .columns import pose_columns as pose_columns
from .columns import pose_units as pose_units
from .columns import pose_values as pose_values
from .columns import poses_in as poses_in
from .configs import ConfigSource as ConfigSource
from .configs import read_configs as read_configs
from .files import dataset_files as dataset_files
from .parquet import open_parquet as open_parquet
from .parquet import pose_file as pose_file
from .parquet import schema_metadata as schema_metadata
from .states import Layout as Layout
from .states import layout as layout
from .states import states as states

__all__ = [
    "ConfigSource",
    "Layout",
    "dataset_files",
    "layout",
    "open_parquet",
    "pose_columns",
    "pose_file",
    "pose_units",
    "pose_values",
    "poses_in",
    "read_configs",
    "schema_metadata",
    "states",
]
