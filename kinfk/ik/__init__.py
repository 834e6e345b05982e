"""Inverse kinematics: which ``q`` puts a link (or several) at a target pose.

:meth:`kinfk.Robot.ik` is the entry point; this package holds its parts, one concept each:
:mod:`.target` (what is asked: :class:`IKTarget`, checked targets), :mod:`.bounds` (the box ``q``
stays in, mimic followers' limits folded onto their leaders), :mod:`.levenberg` (the damped
least-squares iteration, batched), :mod:`.free_base` (floating and planar joints as unknowns),
:mod:`.result` (:class:`IKResult`) and :mod:`.solve` (putting them together). docs/ik.md explains
the method, its options and how it fails.
"""

from .result import IKResult as IKResult
from .target import IKTarget as IKTarget

__all__ = ["IKResult", "IKTarget"]
