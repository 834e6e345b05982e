"""Which kernel a robot runs and on how many threads: the kernels this installation has, and the
settings a :class:`~kinfk.Robot` is given (``kinfk.load(..., kernel=..., threads=...)``).

Nothing here is rewritten at run time: :data:`KERNELS` is what was installed, and a robot's
settings are its own. The defaults, for a setting left at None:

- ``kernel``: the environment variable ``KINFK_KERNEL`` (``compiled`` or ``numpy``), read when
  the robot is built; unset, the compiled kernel where it was built, else the NumPy one.
- ``threads``: :data:`DEFAULT_THREADS`, this machine's cores, at most 8 (a batch of at least
  :data:`kinfk.solver.run.THREADED_FROM` configurations is split over them; the NumPy kernel runs
  on one core whatever the setting).
"""

from __future__ import annotations

import importlib
import os
from collections.abc import Callable, Mapping
from types import MappingProxyType

from ..errors import ArgumentError, ConfigurationError
from . import numpy_kernel
from .protocol import Kernel

NAMES = ("compiled", "numpy")
DEFAULT_THREADS = min(os.cpu_count() or 1, 8)


def _installed() -> tuple[Mapping[str, Callable[..., Kernel]], str]:
    """The kernels this installation has, by name, best first, and how the compiled one runs
    batches ('' without it) and whose sin and cos it calls: ``OpenMP, 4 lanes AVX2, kinfk sin/cos``, say
    (``libm sin/cos`` where built with KINFK_TRIG=libm)."""
    kernels: dict[str, Callable[..., Kernel]] = {"numpy": numpy_kernel.Kernel}
    try:
        compiled = importlib.import_module(f"{__package__}._kernel")  # `from . import` would raise ImportError
    except ModuleNotFoundError as err:
        if err.name != f"{__package__}._kernel":
            raise  # the module is there but needs something missing: not a build without a compiler
        return MappingProxyType(kernels), ""  # installed without a C compiler (setup.py builds it where it can)
    how = f"{'OpenMP, ' if compiled.OPENMP else ''}{compiled.LANES} lanes {compiled.LANES_ISA}, {compiled.TRIG} sin/cos"
    return MappingProxyType({"compiled": compiled.Kernel, **kernels}), how


KERNELS, _COMPILED_HOW = _installed()  # read-only: what this installation has


def from_environment() -> tuple[str, str]:
    """The kernel ``KINFK_KERNEL`` selects now, and why it cannot be used ('' when it can): unset
    or empty means the best installed one. A bad value is reported when a robot is built (a
    one-line ConfigurationError, exit 2 on the command line), not at import."""
    asked = os.environ.get("KINFK_KERNEL", "")
    default = next(iter(KERNELS))
    if asked == "":
        return default, ""
    if asked not in NAMES:
        return default, f"KINFK_KERNEL={asked!r}: expected 'compiled' or 'numpy', or unset for the compiled kernel where built"
    if asked not in KERNELS:
        return default, (
            "KINFK_KERNEL=compiled, but this kinfk was installed without its compiled kernel (no C compiler at install "
            "time); unset KINFK_KERNEL to run the NumPy kernel"
        )
    return asked, ""


def kernel(asked: str | None) -> str:
    """The kernel a robot given ``kernel=asked`` runs (None: the default, see the module).

    Raises:
        ArgumentError: ``asked`` is not 'compiled', 'numpy' or None, or names the compiled kernel
            where it was not built.
        ConfigurationError: ``asked`` is None and KINFK_KERNEL is set to something unusable.
    """
    if asked is None:
        name, problem = from_environment()
        if problem:
            raise ConfigurationError(problem)
        return name
    if asked not in NAMES:
        raise ArgumentError(f"kernel={asked!r}: expected 'compiled', 'numpy' or None (KINFK_KERNEL, else the compiled kernel)")
    if asked not in KERNELS:
        raise ArgumentError(
            "kernel='compiled', but this kinfk was installed without its compiled kernel (no C compiler at install time); "
            "pass kernel='numpy' or None"
        )
    return asked


def threads(asked: int | None) -> int:
    """The threads a robot given ``threads=asked`` may run a batch on (None: :data:`DEFAULT_THREADS`).

    Raises:
        ArgumentError: ``asked`` is not a positive integer or None.
    """
    if asked is None:
        return DEFAULT_THREADS
    if isinstance(asked, bool) or not isinstance(asked, int) or asked < 1:
        raise ArgumentError(f"threads={asked!r}; expected a positive integer, or None for {DEFAULT_THREADS} (this machine)")
    return asked


def kernel_description(name: str | None = None) -> str:
    """``compiled, OpenMP, 4 lanes AVX2, kinfk sin/cos`` (no OpenMP: one thread), or ``numpy``: the kernel
    ``name``, by default the one a robot runs when not told (what ``kinfk --version`` says)."""
    chosen = from_environment()[0] if name is None else name
    return f"compiled, {_COMPILED_HOW}" if chosen == "compiled" else chosen
