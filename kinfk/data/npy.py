""".npy files of configurations: the header checked against the file before any row is read, then
the rows read a chunk at a time (resident memory stays one chunk, whatever the file's length)."""

from __future__ import annotations

import os
import re
from collections.abc import Iterator
from typing import IO

import numpy as np

from ..errors import ConfigurationError


def read_header(path: str, dof: int) -> tuple[int, np.dtype, int]:
    """(rows, dtype, data offset) of a C-order (rows, dof) numeric .npy file, read without loading it.

    numpy's header reader evaluates literals only (no pickle); everything it lets through that
    would make a wrong or unreadable output is refused here: negative or non-integer dims, another
    width, non-numeric dtypes, Fortran order, and a data length other than the header's.

    Raises:
        ConfigurationError: naming ``path`` and what is wrong with it.
    """
    try:
        with open(path, "rb") as handle:
            version = np.lib.format.read_magic(handle)
            readers = {(1, 0): np.lib.format.read_array_header_1_0, (2, 0): np.lib.format.read_array_header_2_0}
            if version not in readers:
                raise ValueError(f"format version {version} is not supported; save it with numpy.save")
            shape, fortran, dtype = readers[version](handle)
            offset = handle.tell()
        data_bytes = os.path.getsize(path) - offset
    except (ValueError, TypeError, OSError) as err:
        reason = re.sub(r"<ast\.(\w+) object at 0x[0-9a-f]+>", r"a \1", str(err).splitlines()[0] if str(err) else "")
        raise ConfigurationError(f"{path}: not a readable .npy file ({reason[:200] or type(err).__name__})") from None
    if any(type(n) is not int or n < 0 for n in shape):
        raise ConfigurationError(f"{path}: impossible shape {shape} in the header; expected (N, {dof}) with N >= 0")
    if len(shape) != 2 or shape[1] != dof:
        raise ConfigurationError(
            f"{path}: array of shape {shape}; expected (N, {dof}), one row of joint values per configuration"
        )
    if fortran or dtype.kind not in "fiu" or dtype.hasobject:
        raise ConfigurationError(
            f"{path}: expected a C-order array of numbers, got dtype {dtype}{' (Fortran order)' if fortran else ''}"
        )
    if data_bytes != shape[0] * shape[1] * dtype.itemsize:
        raise ConfigurationError(
            f"{path}: the header says {shape[0]} rows of {shape[1]} {dtype} ({shape[0] * shape[1] * dtype.itemsize}"
            f" bytes) but the file holds {data_bytes} bytes of data; expected a complete numpy.save file"
        )
    return shape[0], dtype, offset


def read_rows(
    handle: IO[bytes], path: str, header: tuple[int, np.dtype, int], width: int, chunk_rows: int
) -> Iterator[tuple[int, np.ndarray]]:
    """``(first row, (n <= chunk_rows, width) float values)`` of the file ``handle`` reads, whose
    :func:`read_header` is ``header``; the values as stored (finiteness is the caller's to check)."""
    # Read chunk by chunk rather than memory-mapping, so resident memory stays one chunk.
    rows, dtype, offset = header
    handle.seek(offset)
    for start in range(0, rows, chunk_rows):
        n = min(chunk_rows, rows - start)
        chunk = np.fromfile(handle, dtype=dtype, count=n * width)
        if chunk.size != n * width:  # the file shrank after its header was checked
            raise ConfigurationError(f"{path}: file ends after {start + chunk.size // max(width, 1)} of {rows} rows")
        yield start, chunk.reshape(n, width).astype(float)  # binary numbers (dtype checked): no text to read
