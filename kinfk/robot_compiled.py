"""A robot's compiled programs and solver settings: what every question to a :class:`kinfk.Robot` runs on.

:class:`CompiledRobot` compiles the model once (and the path to each set of links asked for, on
first use, cached), holds the kernel and threads the robot was given, and checks a call's
configuration into the kernel's inputs. :class:`kinfk.Robot` adds the questions (fk, pose,
transform, jacobian, ik, scene).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, TypeVar

import numpy as np

from . import configuration
from .model import RobotModel
from .poses import Poses
from .robot_base import RobotBase
from .solver import choice
from .solver.program import Program, compile_program
from .solver.recycle import Recycler

if TYPE_CHECKING:
    from numpy.typing import NDArray

    from .solver.protocol import Kernel
    from .typing import Array, Configuration, FreeValues
    from .urdf.kinematics import DeferredModel


_R = TypeVar("_R", bound="CompiledRobot")


class CompiledRobot(RobotBase):
    """The compiled program of ``model`` on a kernel, with ``threads`` (see :class:`kinfk.Robot`)."""

    def __init__(
        self, model: RobotModel, *, kernel: str | None = None, threads: int | None = None, details: DeferredModel | None = None
    ) -> None:
        super().__init__(model, details)
        self._asked = (kernel, threads)  # as given: what pickling keeps
        self._kernel_name, self._threads = choice.kernel(kernel), choice.threads(threads)
        self._program = compile_program(model, kernel=self._kernel_name)
        self._dof = len(model.joint_names)
        self._paths: dict[frozenset[str], Program] = {}
        self._selections: dict[tuple[str, ...], tuple[Program, tuple[str, ...], NDArray[np.intp], dict[str, int]]] = {}
        self._position = {name: k for k, name in enumerate(self._program.link_names)}
        self._fk_lean = _lean_poses(self._kernel_name, self._program.kernel, self._dof, self._link_names, self._position)
        self._link_kernels: dict[str, Kernel] = {}  # link -> the kernel of its path: pose's and jacobian's lean paths
        self._results = Recycler()  # the memory of fresh batch results (see kinfk.Robot)

    def __reduce__(self) -> tuple[Callable[..., CompiledRobot], tuple[object, ...]]:
        # Pickled as its model (frozen values) and its settings as given, the compiled kernel
        # rebuilt on loading: the kernel holds typed views Cython cannot pickle, and what it holds
        # follows from the model anyway. A model not read in full yet travels as its kinematics
        # and its file's text (read in full where it is asked for).
        return _unpickle, (type(self), *self._source(), *self._asked)

    def _source(self) -> tuple[RobotModel, DeferredModel | None]:
        """What this robot was built from: its full model, or its kinematics and the text to read the rest from."""
        return (self._tree, self._details) if self._model is None else (self._model, None)

    @property
    def kernel(self) -> str:
        """The kernel this robot's poses run on: ``"compiled"`` or ``"numpy"``."""
        return self._kernel_name

    @property
    def threads(self) -> int:
        """The threads a batch of at least ``kinfk.solver.run.THREADED_FROM`` configurations may
        run on (the compiled kernel with OpenMP; smaller batches run on one)."""
        return self._threads

    def with_settings(self: _R, *, kernel: str | None = None, threads: int | None = None) -> _R:
        """This robot with other solver settings, a new object (this one is not changed).

        Args:
            kernel: ``"compiled"`` or ``"numpy"``; None keeps this robot's.
            threads: a positive integer; None keeps this robot's.

        Returns:
            a robot of the same class and model; with the same kernel it shares this robot's
            compiled programs and the memory its results are recycled in (cheap enough to call
            once per task).

        Raises:
            ArgumentError: as for :class:`kinfk.Robot`.
        """
        asked = (self._asked[0] if kernel is None else kernel, self._asked[1] if threads is None else threads)
        if kernel is not None and choice.kernel(kernel) != self._kernel_name:
            model, details = self._source()
            return type(self)(model, kernel=kernel, threads=asked[1], details=details)
        robot = object.__new__(type(self))  # not copy.copy, which would go through __reduce__ and recompile
        robot.__dict__.update(self.__dict__)  # the programs and caches shared: they follow from the model and kernel
        robot._asked, robot._threads = asked, choice.threads(asked[1])
        return robot

    def _lean(self, q: Configuration) -> Array | None:
        """``q`` when it is one C-contiguous float64 configuration (the call kept lean), else None."""
        if type(q) is np.ndarray and q.dtype == np.float64 and q.shape == (self.dof,) and q.flags.c_contiguous:
            return q
        return None

    def _link_kernel(self, link: str) -> Kernel:
        """The kernel of the path to ``link`` (its program's), cached by name for the lean paths."""
        kernel = self._link_kernels.get(link)
        if kernel is None:
            kernel = self._link_kernels[link] = self._selection((link,))[0].kernel
        return kernel

    def _selection(self, links: tuple[str, ...]) -> tuple[Program, tuple[str, ...], NDArray[np.intp], dict[str, int]]:
        """(program of the paths to ``links``, the links without repeats, their positions in the
        program (intp), link -> index in those), cached."""
        if links not in self._selections:
            wanted = tuple(dict.fromkeys(links))
            for link in wanted:
                self._check_link(link)  # raises UnknownNameError with close matches
            key = frozenset(wanted)
            if key not in self._paths:
                self._paths[key] = compile_program(self._tree, wanted, kernel=self._kernel_name)
            program = self._paths[key]
            position = {name: k for k, name in enumerate(program.link_names)}
            positions = np.array([position[link] for link in wanted], dtype=np.intp)
            positions.setflags(write=False)
            self._selections[links] = (program, wanted, positions, {link: i for i, link in enumerate(wanted)})
        return self._selections[links]

    def _inputs(
        self,
        program: Program,
        q: Configuration,
        floating: FreeValues,
        planar: FreeValues,
        out: Array | None = None,
        out_tail: tuple[int, ...] | None = None,
        point: Array | None = None,
    ) -> tuple[Array, dict[str, Array], bool]:
        q_batch, single = configuration.batch(q, self.joint_names, self._joint_set, self.name)
        return configuration.checked(program, q_batch, single, self.joint, floating, planar, out, out_tail, point)


def _lean_poses(
    kernel_name: str, kernel: Kernel, dof: int, names: tuple[str, ...], index: dict[str, int]
) -> Callable[[object], Poses | None]:
    """``fk(q)``'s lean path: ``q`` -> every link's :class:`~kinfk.Poses`, or None where
    ``kernel.solve_lean`` gives None. On the compiled kernel one C call that also builds the Poses
    (:class:`kinfk.solver._kernel.LeanPoses`); on NumPy's, the same in Python."""
    if kernel_name == "compiled":
        from .solver import _kernel  # importable: choice.kernel picked it

        return _kernel.LeanPoses(kernel, dof, Poses, names, index).poses

    def poses(q: object) -> Poses | None:
        array = kernel.solve_lean(q, dof)
        return None if array is None else Poses(array, names, index)

    return poses


def _unpickle(
    cls: type[CompiledRobot], model: RobotModel, details: DeferredModel | None, kernel: str | None, threads: int | None
) -> CompiledRobot:
    """A pickled robot, rebuilt from its model and the settings it was given (Robot.__reduce__)."""
    return cls(model, kernel=kernel, threads=threads, details=details)
