"""The one place pyarrow is imported, on first use: ``import kinfk`` (and ``kinfk.data``) never
loads it, and without it every Parquet entry point says how to get it."""

from __future__ import annotations

from types import ModuleType

from ..errors import ArgumentError

MISSING = "install kinfk[data] for Parquet (pyarrow is not installed)"


def pyarrow() -> tuple[ModuleType, ModuleType, ModuleType]:
    """``(pyarrow, pyarrow.compute, pyarrow.parquet)``.

    Raises:
        ArgumentError: pyarrow is not installed (``pip install kinfk[data]``).
    """
    try:
        import pyarrow as pa
        import pyarrow.compute as pc
        import pyarrow.parquet as pq
    except ImportError:
        raise ArgumentError(MISSING) from None
    return pa, pc, pq
