"""Fresh batch results in memory that an earlier result of the same robot has released.

The first write to newly mapped memory faults page by page while the kernel writes the result,
and on some machines that costs more than the kinematics. A :class:`Recycler` keeps the few large
flat blocks it handed out; a result is a view of one (``block[:count].reshape(shape)``, whose
``.base`` is the block, as is that of every array, :class:`~kinfk.Poses` or memoryview derived from
it), and a block is handed out again only once nothing but the recycler references it, so a later
call never writes into a result that is still alive. Each robot has its own
(:class:`kinfk.Robot` documents the limits); small results are plain ``np.empty``, which the
allocator already serves from memory freed before.
"""

from __future__ import annotations

import math
import os
import sys
import threading
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from ..typing import Array


MIN_BYTES = 1 << 20  # smaller results: np.empty (glibc reuses freed memory of this size itself)
# fk's, pose's and the Jacobian's results in turn, or two results of one size while a loop's
# `Ts = robot.fk(Q)` still holds the last one as the next is computed.
MAX_BLOCKS = 4
MAX_BYTES = 2 << 30  # two all-link results of a 60-link robot at 10^5 configurations (768 MB each)


def _references(blocks: list[Array], i: int) -> int:
    """The references to ``blocks[i]``, counted as :meth:`Recycler.empty` counts them."""
    return sys.getrefcount(blocks[i])


# What a block that nothing but its list references counts, measured through the same call (an
# interpreter that borrows references on its stack counts fewer, and must not make a block in use
# look free).
_UNREFERENCED = _references([np.empty(1)], 0)


class Recycler:
    """Up to ``max_blocks`` flat float64 blocks (``max_bytes`` together) that fresh results view.

    ``empty(shape)`` is ``np.empty(shape)`` (float64, C-contiguous, writeable, contents undefined)
    in a block no result references any more: the smallest free one of at least the request and
    at most twice it (a small result never pins a far larger block), else a new block, kept in
    the room that dropping the free blocks handed out least recently makes. A request under
    ``min_bytes`` or over ``max_bytes`` is a plain ``np.empty``, as is one for which the blocks
    in use leave no room. Blocks are claimed under a lock: two threads never get one block.
    Free blocks stay allocated (the sizes of this robot's recent results, at most ``max_bytes``)
    until a request drops them or the recycler goes.
    """

    def __init__(self, max_blocks: int = MAX_BLOCKS, max_bytes: int = MAX_BYTES, min_bytes: int = MIN_BYTES) -> None:
        self.max_blocks, self.max_bytes, self.min_bytes = max_blocks, max_bytes, min_bytes
        self._blocks: list[Array] = []  # the blocks kept, least recently handed out first
        # The lock of each process: a fork while another thread held one leaves the child's copy
        # held forever, so a child takes its own (dict.setdefault is atomic: its threads agree on one).
        self._locks: dict[int, threading.Lock] = {}

    @property
    def held_bytes(self) -> int:
        """The bytes of the blocks kept, in use or free."""
        return sum(block.nbytes for block in self._blocks)

    def empty(self, shape: tuple[int, ...]) -> Array:
        """An uninitialised float64 array of ``shape``, C-contiguous and writeable, that nothing else views."""
        count = math.prod(shape)
        if not self.min_bytes <= 8 * count <= self.max_bytes or self.max_blocks < 1:
            return np.empty(shape)
        pid = os.getpid()
        lock = self._locks.get(pid) or self._locks.setdefault(pid, threading.Lock())
        with lock:  # the view references its block before another thread can count the references
            block = self._claim(count)
            return np.empty(shape) if block is None else block[:count].reshape(shape)

    def _claim(self, count: int) -> Array | None:
        """A free kept block of ``count`` to ``2 count`` elements, else a new one kept in the room
        that dropping free blocks makes (least recently handed out first), else None."""
        blocks = self._blocks
        free = [i for i in range(len(blocks)) if _references(blocks, i) <= _UNREFERENCED]
        fits = [i for i in free if count <= blocks[i].size <= 2 * count]
        if fits:
            block = blocks.pop(min(fits, key=lambda i: blocks[i].size))
            blocks.append(block)
            return block
        kept, held, nbytes = len(blocks), self.held_bytes, 8 * count
        drop = []
        for i in free:
            if kept < self.max_blocks and held + nbytes <= self.max_bytes:
                break
            drop.append(i)
            kept, held = kept - 1, held - blocks[i].nbytes
        if kept >= self.max_blocks or held + nbytes > self.max_bytes:
            return None  # no room even without the free blocks: they stay for the sizes they serve
        for i in reversed(drop):
            del blocks[i]
        blocks.append(np.empty(count))
        return blocks[-1]
