"""Where kinfk.cli still imports :func:`kernel_description` from; the solver is :mod:`kinfk.solver`
(this module goes once kinfk/cli imports it from there)."""

from .solver.choice import kernel_description as kernel_description

__all__ = ["kernel_description"]
