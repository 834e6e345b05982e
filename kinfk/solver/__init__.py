"""The solver: ``T_root_child = T_root_parent @ C_i @ M_i(phi_i)`` in topological order.

- :mod:`~kinfk.solver.program`: a model flattened once into the kernel's constant arrays.
- :mod:`~kinfk.solver.run`: a batch through a program's kernel, on the caller's threads, fork-safe;
  :mod:`~kinfk.solver.run_ik` the same for the compiled IK loop (``kinfk_ik_solve`` in ``_kernel.h``,
  :mod:`kinfk.ik.levenberg`'s iteration for one link, a target per thread).
- :mod:`~kinfk.solver.recycle`: a robot's fresh batch results in memory its earlier results released.
- :mod:`~kinfk.solver.choice`: the kernels this installation has, and a robot's kernel and
  threads settings with their defaults.
- :mod:`~kinfk.solver.protocol`: the motion kinds and the interface every kernel implements.
- the kernels: the compiled one (``_kernel.pyx``, its C in ``_kernel.h``, ``_kernel_solve.h`` and
  ``_kernel_trig.h`` declared for Cython in ``_kernel.pxd``, threading over configurations for large batches) where it was
  built, and :mod:`~kinfk.solver.numpy_kernel`, the same recursion in NumPy, always there.

The kernels return arrays; :class:`kinfk.Robot` wraps them in :class:`~kinfk.Poses`.
"""

from .choice import KERNELS as KERNELS
from .choice import kernel_description as kernel_description
from .program import Program as Program
from .program import compile_program as compile_program
from .run import THREADED_FROM as THREADED_FROM

# The functions of run.py are not re-exported: `run` would hide the module kinfk.solver.run.
