"""A robot file's URDF text as read: one value for the bytes, the name messages give them and, for
a xacro file, where each of their lines came from."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .xacro.located import SourceMap


@dataclass(frozen=True)
class RobotText:
    """URDF bytes ``data`` named ``label`` in messages (the file's path; ``PATH#expanded`` for what
    xacro made of a file, whose line numbers count in xacro's output) and, for those, ``sources``:
    the :class:`~kinfk.urdf.xacro.located.SourceMap` that puts each line back at the xacro source
    that wrote it (None for a URDF file, whose lines are its own)."""

    data: bytes
    label: str
    sources: SourceMap | None = None
