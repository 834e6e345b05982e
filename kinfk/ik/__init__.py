"""Inverse kinematics: which ``q`` puts a link (or several) at a target pose.

:meth:`kinfk.Robot.ik` is the entry point; this package holds its parts, one concept each:
:mod:`.target` (what is asked: :class:`IKTarget`, checked targets), :mod:`.bounds` (the box ``q``
stays in, mimic followers' limits folded onto their leaders), :mod:`.levenberg` (the damped
least-squares iteration, batched), :mod:`.free_base` (floating and planar joints as unknowns),
:mod:`.result` (:class:`IKResult`), :mod:`.draws` (the counter-based restart draws) and :mod:`.solve`
(putting them together). One link without a free base runs the same iteration compiled
(:mod:`.compiled`, over :mod:`kinfk.solver.run_ik`), a single plain target through :mod:`.lean`
without the batch checks' overhead. docs/ik.md explains the method, its options and how it fails.
"""

from .result import IKResult as IKResult
from .target import IKTarget as IKTarget

__all__ = ["IKResult", "IKTarget"]
