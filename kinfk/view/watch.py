"""Files on disk, polled for changes: what ``kinfk view --watch`` re-reads the robot on.

The files are a list computed per load (:func:`robot_files`: the robot file, the files its xacro
expansion read, the meshes its links name), never a folder walk, and each is polled with
``os.stat``: a change of modification time, size or inode (an editor that saves by renaming a
new file over the old one), a file deleted or created. Polling needs no dependency, works on
every file system (network shares and containers included, where change notifications often do
not arrive) and costs about a microsecond per file per look.

Editors write a file in steps (truncate, write, rename), so a change is reported once the files
have stayed the same for :data:`SETTLE_S`: one save, one reload.
"""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Iterable
from pathlib import Path

from ..model import RobotModel
from ..urdf import meshes
from ..urdf.packages import PackageSearch

POLL_S = 0.2  # between looks while nothing changes
SETTLE_S = 0.1  # a change counts once the files stay as they are this long
MAX_SETTLE_S = 2.0  # a file that never stops changing (a log, a build) is reloaded at least this often

Stamp = tuple[int, int, int]  # (st_mtime_ns, st_size, st_ino)


def stamp(path: Path) -> Stamp | None:
    """What tells one version of the file at ``path`` from another; None when there is none (or
    it cannot be looked at)."""
    try:
        info = os.stat(path)
    except OSError:
        return None
    return info.st_mtime_ns, info.st_size, info.st_ino


def robot_files(
    file: str | os.PathLike[str],
    model: RobotModel | None,
    where: PackageSearch | None = None,
    read: Iterable[Path] = (),
) -> tuple[Path, ...]:
    """The files a load of the robot file ``file`` depends on, each once, in this order: the file,
    ``read`` (what its xacro expansion read, see :func:`kinfk.urdf.xacro.reads.recording`), then
    for every mesh of a visual or collision of ``model`` (None: none) the file it resolves to, or,
    when it resolves to nothing yet, every place looked at (creating one of them changes the robot)."""
    files = [Path(os.path.abspath(file)), *read]
    uris = {
        geometry.filename: None
        for link in (model.links if model is not None else ())
        for geometry in [v.geometry for v in link.visuals] + [c.geometry for c in link.collisions]
        if geometry.kind == "mesh" and geometry.filename
    }
    for uri in uris:
        resolution = meshes.resolve(uri, file, where)
        files.extend([resolution.path] if resolution.path is not None else [Path(p) for p in resolution.looked])
    return tuple(dict.fromkeys(Path(os.path.abspath(f)) for f in files))


class Watch:
    """The files ``paths`` as they are now; :meth:`wait` returns once some of them change.

    >>> watch = Watch(robot_files("arm.urdf", robot.model))
    >>> while watch.wait(stop):          # stop: a threading.Event, set to end
    ...     robot = reload()
    ...     watch.follow(robot_files("arm.urdf", robot.model))
    """

    def __init__(self, paths: Iterable[Path]) -> None:
        self._stamps = {Path(p): stamp(Path(p)) for p in paths}

    @property
    def paths(self) -> tuple[Path, ...]:
        """The files watched, in the order given."""
        return tuple(self._stamps)

    def changed(self) -> list[Path]:
        """The files that differ from what the watch last took them to be (one look, no waiting)."""
        return [path for path, seen in self._stamps.items() if stamp(path) != seen]

    def wait(self, stop: threading.Event) -> bool:
        """Look every :data:`POLL_S` until a file has changed and then stayed the same for
        :data:`SETTLE_S` (or kept changing for :data:`MAX_SETTLE_S`); True then, with the watch
        taking the files as they are now. False as soon as ``stop`` is set."""
        while not stop.wait(POLL_S):
            if not self.changed():
                continue
            settled = self._look()
            deadline = time.monotonic() + MAX_SETTLE_S
            while not stop.wait(SETTLE_S):
                now = self._look()
                if now == settled or time.monotonic() > deadline:
                    break
                settled = now
            if stop.is_set():
                return False
            self._stamps = settled
            return True
        return False

    def follow(self, paths: Iterable[Path]) -> None:
        """Watch ``paths`` from now on (the files of the robot just loaded). A file watched before
        keeps the state :meth:`wait` last saw, so a change made while the robot was loading is
        still a change; a file new to the watch is taken as it is now."""
        self._stamps = {Path(p): self._stamps[Path(p)] if Path(p) in self._stamps else stamp(Path(p)) for p in paths}

    def _look(self) -> dict[Path, Stamp | None]:
        return {path: stamp(path) for path in self._stamps}
