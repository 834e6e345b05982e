"""The result of forward kinematics: link name -> pose, backed by one (N, L, 4, 4) array."""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .typing import Array


class Poses(Mapping[str, np.ndarray]):
    """A read-only mapping link name -> ``T_root_link``: (4, 4), or (N, 4, 4) for a batch.

    Entries are views into :attr:`array`, shape (L, 4, 4) for one configuration or (N, L, 4, 4)
    for a batch. Nothing is copied when it is built, which keeps a single-configuration call cheap.
    Built by :meth:`kinfk.Robot.fk`.

    Attributes:
        array: the poses, float64, metres, in the order of :attr:`names`: for ``fk(q)`` all links
            (``robot.link_names``); for ``fk(q, links=...)`` only those links (the other frames
            of their paths are computed in the kernel's scratch and not kept).
        names: the links of the mapping: ``robot.link_names``, or the ``links`` asked for, in
            their order without repeats.
    """

    __slots__ = ("_index", "array", "names")

    def __init__(self, array: Array, names: tuple[str, ...], index: Mapping[str, int]) -> None:
        self.array = array
        self.names = names
        self._index = index

    def __getitem__(self, link: str) -> Array:
        """``T_root_link`` of ``link``, a view into :attr:`array`.

        Args:
            link: one of :attr:`names`.

        Returns:
            (4, 4), or (N, 4, 4) for a batch.

        Raises:
            KeyError: ``link`` is not in these poses.
        """
        k = self._index[link]
        return self.array[k] if self.array.ndim == 3 else self.array[:, k]

    def __iter__(self) -> Iterator[str]:
        """The link names, in the order of :attr:`names`."""
        return iter(self.names)

    def __len__(self) -> int:
        """The number of links in :attr:`names`."""
        return len(self.names)

    def __contains__(self, link: object) -> bool:
        """Whether ``link`` is one of :attr:`names`."""
        return link in self._index

    def __repr__(self) -> str:
        shape = "(4, 4)" if self.array.ndim == 3 else f"({self.array.shape[0]}, 4, 4)"
        return f"<Poses of {len(self.names)} links, each {shape}>"
