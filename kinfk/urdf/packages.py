"""Where a ROS package's folder is: the one search that ``package://`` mesh names, xacro's
``$(find NAME)`` and robot names (``kinfk pose example-robot-data/panda``) all use.

A folder is package NAME when it is called NAME or when its ``package.xml`` says
``<name>NAME</name>`` (a clone ``Universal_Robots_ROS2_Description/`` is ``ur_description``).
Package NAME is looked for, in order:

1. ``--package NAME=PATH`` (``packages={NAME: PATH}``);
2. the packages a crawl of each ``--package-dir`` folder finds (``package_dirs=``);
3. above the URDF up to the robot's own tree (:func:`robot_tree`), never higher: for each folder
   from the URDF's up, the folder itself when it is package NAME and its subfolders that are (not
   a symlink out of the tree), both: a clone ``acme_arm/`` may hold the package in
   ``acme_arm/acme_arm/``. At one folder, those whose ``package.xml`` says NAME come first (that
   is the package rospack and ament find), then the folder before its subfolder ``NAME/``;
4. each ``ROS_PACKAGE_PATH`` entry: ``entry/NAME`` or the entry itself when it is called NAME, then
   the packages a crawl of the entry finds;
5. each ``AMENT_PREFIX_PATH`` prefix's ``share/NAME``;
6. installed description packages (``cmeel.prefix/share/NAME`` in site-packages, as
   example-robot-data ships, or an importable regular Python package called NAME: one with an
   ``__init__.py``, not any folder on ``sys.path``).

NAME must be a package name (:func:`is_package_name`: not ``..``, ``.ssh`` or ``a/b``). Step 3 is
the one a robot file steers, so it stops at the tree: ``$(find work)`` from
``/home/runner/work/repo/repo/urdf/`` is not the runner's work folder.

A crawl is rospack's: it descends from the folder; a folder holding ``package.xml`` is a package
and is not descended further; a folder holding ``CATKIN_IGNORE``, ``COLCON_IGNORE`` or
``AMENT_IGNORE``, a hidden folder and a folder already seen (a symlink loop) are skipped; it goes
:data:`MAX_DEPTH` folders down at most, shallower packages first, and stops after
:data:`MAX_FOLDERS` folders. ``package.xml`` is untrusted text: it is read by
:func:`kinfk.urdf.safexml.read_xml` (no DTD, no entities, no network) and only when it is a
regular file of at most :data:`MAX_MANIFEST_BYTES`; a package whose ``package.xml`` cannot be read
is known by its folder's name alone.

A :class:`PackageSearch` keeps what it crawled and read; one is made per read (``kinfk.load``,
``check_file``, a viewer drawing the robot: :meth:`kinfk.urdf.read_options.ReadOptions.search`),
so the next read sees the files as they are then.
"""

from __future__ import annotations

import os
import re
import stat
from collections import deque
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType

from ..errors import CloseMatches, URDFSyntaxError
from .package_paths import ament_shares as ament_shares
from .package_paths import installed_shares as installed_shares
from .package_paths import python_package
from .package_paths import ros_package_path as ros_package_path
from .package_paths import unset_paths as unset_paths
from .safexml import read_xml

MAX_DEPTH = 8  # a workspace's src/ keeps packages a few folders down (src/repo/group/pkg)
MAX_FOLDERS = 20_000  # per crawl: a $HOME handed over by mistake stays a second's work
MAX_MANIFEST_BYTES = 1 << 20  # real package.xml files are a few kilobytes
IGNORE_MARKERS = ("CATKIN_IGNORE", "COLCON_IGNORE", "AMENT_IGNORE")
PACKAGE_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]*")  # never '', '.ssh' or 'a/../b'
MAX_NAME_BYTES = 255  # a folder name's limit on every common file system: a longer name is no folder
TREE_MARKERS = (".git", "package.xml")  # a checkout's root (a folder, or a file in a submodule) or a package's
SHOWN = 4  # places a message lists before "and N more"


@dataclass(frozen=True)
class Package:
    """A folder holding ``package.xml``; ``name`` is its ``<name>`` (None: absent or unreadable)."""

    path: Path
    name: str | None

    @property
    def names(self) -> tuple[str, ...]:
        """What it answers to: its ``<name>``, then its folder's name."""
        return tuple(dict.fromkeys(n for n in (self.name, self.path.name) if n))


@dataclass(frozen=True)
class Crawl:
    """The packages found below ``root``, in crawl order; ``complete`` is False when it stopped at
    :data:`MAX_FOLDERS`."""

    root: Path
    packages: tuple[Package, ...]
    complete: bool

    def __str__(self) -> str:
        count = len(self.packages)
        stopped = "" if self.complete else f", stopped after {MAX_FOLDERS} folders"
        return f"{self.root} [{count} package{'' if count == 1 else 's'}{stopped}]"


class PackageSearch:
    """One search for packages: the folders named explicitly (``named``: name -> folder, from
    ``--package``) and the folders to crawl (``package_dirs``, checked by
    :class:`~kinfk.urdf.read_options.ReadOptions`), with what it has crawled and read so far.
    Made by :meth:`ReadOptions.search <kinfk.urdf.read_options.ReadOptions.search>`, one per read.
    """

    def __init__(self, named: Mapping[str, str] | None = None, package_dirs: Iterable[Path] = ()) -> None:
        self._named = {str(k): str(v) for k, v in (named or {}).items()}
        self.package_dirs: tuple[Path, ...] = tuple(dict.fromkeys(package_dirs))
        self._crawls: dict[Path, Crawl] = {}
        self._held: dict[Path, tuple[Package, ...]] = {}
        self._manifests: dict[Path, str | None] = {}
        self._trees: dict[Path, Path] = {}
        self._real: dict[Path, Path | None] = {}

    @property
    def named(self) -> Mapping[str, str]:
        """The folders named explicitly, name -> folder as given (``--package NAME=PATH``)."""
        return MappingProxyType(self._named)

    def roots(self, name: str, base: Path) -> Iterator[Path]:
        """Folders of package ``name`` for a file in folder ``base``, in the documented order
        (existing ones only, each once), found as they are asked for: a caller that stops at the
        first one does not look further (nor crawl what comes after)."""
        seen: set[Path] = set()
        for root in self._candidates(name, base):
            if root not in seen and os.path.isdir(root):  # isdir: a name too long or a folder kinfk may not enter is none
                seen.add(root)
                yield root

    def tree(self, base: Path) -> Path:
        """:func:`robot_tree` of a file in the resolved folder ``base``, once per search."""
        if base not in self._trees:
            self._trees[base] = tree_of(base)
        return self._trees[base]

    def real(self, folder: Path) -> Path | None:
        """``folder`` with ``..`` and symlinks resolved (None: it cannot be), once per search."""
        if folder not in self._real:
            self._real[folder] = real_path(folder)
        return self._real[folder]

    def above(self, base: Path) -> list[Path]:
        """The folders step 3 looks in for a file in the resolved folder ``base``: from ``base`` up to
        its robot's tree, nearest first."""
        tree = self.tree(base)
        folders = [base, *base.parents]
        return folders[: folders.index(tree) + 1] if tree in folders else [base]

    def _candidates(self, name: str, base: Path) -> Iterator[Path]:
        if name in self._named:
            yield Path(self._named[name]).expanduser()
        if not is_package_name(name):  # '..', '.ssh', 'a/b', a 300-byte name: no folder of the search is one
            return
        for folder in self.package_dirs:
            yield from (p.path for p in self.crawl(folder).packages if name in p.names)
        for folder in self.above(base):
            yield from self._at(folder, name)
        for entry in ros_package_path():
            yield entry if entry.name == name else entry / name
            yield from (p.path for p in self.crawl(entry).packages if name in p.names)
        for share in ament_shares() + installed_shares():
            yield share / name
        yield from python_package(name)

    def _at(self, folder: Path, name: str) -> list[Path]:
        """Step 3 at one folder of :meth:`above`: ``folder`` and its subfolders that are package
        ``name`` (``folder/name``, not a symlink out of the tree, and those whose package.xml says
        ``name``), those whose package.xml says ``name`` first, else in that order."""
        found = [folder] if folder.name == name or self.manifest_name(folder) == name else []
        inner = folder / name
        if os.path.isdir(inner) and _kept(inner, self.tree(folder)):
            found.append(inner)
        found += [p.path for p in self.held(folder) if p.name == name]
        return sorted(found, key=lambda f: self.manifest_name(f) != name)  # stable: the order above among equals

    def looked(self, name: str, base: Path) -> str:
        """Where :meth:`roots` looked for ``name`` (the first :data:`SHOWN` places and a count),
        the package paths not set and the closest package name it saw, for a "package 'NAME' not
        found (...)" message: ``looked in A [3 packages], every folder from B up and C;
        AMENT_PREFIX_PATH is not set; did you mean 'D'?``."""
        places = [f"--package {name}={self._named[name]} (not a folder)"] if name in self._named else []
        places += [str(self.crawl(folder)) for folder in self.package_dirs]
        places.append(f"every folder from {base} up to {self.tree(base)}")
        places += [str(self.crawl(entry)) for entry in ros_package_path()]
        places += [str(share) for share in ament_shares() + installed_shares() if share.is_dir()]
        text = f"looked in {listing(places)}{unset_paths()}"
        close = CloseMatches()(
            name, sorted(self._seen(base) - {name}), n=1, cutoff=0.75
        )  # not a --package NAME that is no folder
        return text + (f"; did you mean '{close[0]}'?" if close else "")

    def crawl(self, root: Path) -> Crawl:
        """:func:`crawl` of ``root``, once per search."""
        if root not in self._crawls:
            self._crawls[root] = crawl(root, self.manifest_name)
        return self._crawls[root]

    def held(self, folder: Path) -> tuple[Package, ...]:
        """The subfolders of ``folder`` (a folder of :meth:`above`) that hold a readable
        ``package.xml`` (not hidden ones, nor symlinks out of its robot's tree), sorted."""
        if folder not in self._held:
            found = []
            tree = self.tree(folder)  # the tree of every base whose walk passes through folder
            for sub in _subfolders(folder):
                if not _kept(sub, tree):  # its package.xml is not read: a file outside says nothing
                    continue
                name = self.manifest_name(sub)
                if name is not None:
                    found.append(Package(sub, name))
            self._held[folder] = tuple(found)
        return self._held[folder]

    def manifest_name(self, folder: Path) -> str | None:
        """The ``<name>`` of ``folder/package.xml``, None when there is none that can be read."""
        if folder not in self._manifests:
            self._manifests[folder] = manifest_name(folder / "package.xml")
        return self._manifests[folder]

    def _seen(self, base: Path) -> set[str]:
        """Every package name this search came across (for "did you mean")."""
        names = set(self._named)
        for found in self._crawls.values():
            names.update(n for p in found.packages for n in p.names)
        for folder in self.above(base):
            names.update(p.name for p in self.held(folder) if p.name)
        for share in ament_shares() + installed_shares():
            names.update(p.name for p in _subfolders(share))
        return names


def robot_tree(file: str | os.PathLike[str]) -> Path:
    """The robot's own tree, for the package search's step 3 and the mesh files kinfk reads
    (:mod:`kinfk.urdf.meshes`): the checkout holding the file (the nearest folder from the file's
    (resolved) up that holds ``.git``), else its ROS package (the nearest that holds a
    ``package.xml``), else the file's folder. A marker in the home folder or above it (a dotfiles
    repository at ``~/.git``) is not taken. The checkout comes first so that the sibling packages
    of a repository (``bringup/`` beside ``description/``) find each other, as in a workspace;
    it is also the boundary a pull request cannot cross.

    Args:
        file: the robot file (it need not exist: ``<stdin>`` stands for one in the working directory).

    Returns:
        the tree's folder, resolved.
    """
    return tree_of(Path(file).resolve().parent)


def tree_of(folder: Path) -> Path:
    """:func:`robot_tree` of a file in the resolved folder ``folder`` (also the tree of ``kinfk check FOLDER``)."""
    try:
        home: Path | None = Path.home().resolve()
    except (RuntimeError, KeyError, OSError):  # no HOME and no password entry: no home folder to keep out
        home = None
    for marker in TREE_MARKERS:  # the checkout, then the package
        marked = next((f for f in (folder, *folder.parents) if os.path.lexists(f / marker)), None)
        if marked is not None and (marked == folder or home is None or not (marked == home or marked in home.parents)):
            return marked
    return folder


def broad_folder(real: Path) -> bool:
    """Whether the resolved folder ``real`` is one a ``$(find)`` must not open as a package: a
    top-level folder, the home folder or one above it (``$(find alice)`` from
    ``/home/alice/robot.xacro``)."""
    if len(real.parts) <= 2:
        return True
    try:
        home = Path.home().resolve()
    except (RuntimeError, KeyError, OSError):  # no home folder to keep out
        return False
    return real == home or real in home.parents


def within(path: Path, folder: Path) -> bool:
    """Whether ``path``, symlinks and ``..`` resolved, is ``folder`` (resolved) or below it."""
    real = real_path(path)
    return real is not None and real.is_relative_to(folder)


def real_path(path: Path) -> Path | None:
    """``path`` with ``..`` and symlinks resolved, None when it cannot be (a NUL in the name)."""
    try:
        return Path(os.path.realpath(path))  # not Path.resolve: it stats the target too, which is looking at it
    except (OSError, ValueError):  # ValueError: a NUL in the name
        return None


def _kept(entry: Path, tree: Path) -> bool:
    """Whether ``entry``, named in a resolved folder inside ``tree``, stays inside it: only a symlink can leave."""
    return not os.path.islink(entry) or within(entry, tree)


def is_package_name(name: str) -> bool:
    """Whether ``name`` can be a package's folder: :data:`PACKAGE_NAME`, at most :data:`MAX_NAME_BYTES` bytes."""
    return len(name) <= MAX_NAME_BYTES and PACKAGE_NAME.fullmatch(name) is not None  # ASCII: one byte a character


def crawl(root: Path, name_of: Callable[[Path], str | None] | None = None) -> Crawl:
    """The packages below ``root`` (``root`` itself when it holds package.xml), as rospack finds
    them (the module docstring); ``name_of`` reads a package folder's ``<name>``."""
    read = name_of or (lambda folder: manifest_name(folder / "package.xml"))
    packages: list[Package] = []
    seen: set[tuple[int, int]] = set()
    queue = deque([(root, 0)])
    while queue:
        folder, depth = queue.popleft()
        try:
            info = folder.stat()  # follows a symlink: in a loop, its target is what is seen twice
        except OSError:
            continue
        if (info.st_dev, info.st_ino) in seen:
            continue
        if len(seen) >= MAX_FOLDERS:
            return Crawl(root, tuple(packages), False)
        seen.add((info.st_dev, info.st_ino))
        try:
            with os.scandir(folder) as scan:
                entries = sorted(scan, key=lambda e: e.name)
        except OSError:
            continue
        names = {e.name for e in entries}
        if names.intersection(IGNORE_MARKERS):
            continue
        if "package.xml" in names:
            packages.append(Package(folder, read(folder)))
            continue
        if depth < MAX_DEPTH:
            queue.extend((Path(e.path), depth + 1) for e in entries if not e.name.startswith(".") and _is_dir(e))
    return Crawl(root, tuple(packages), True)


def manifest_name(path: Path) -> str | None:
    """The ``<name>`` of the package.xml at ``path``, read safely; None when the file is missing,
    not a regular file, over :data:`MAX_MANIFEST_BYTES`, not safe XML, not a ``<package>`` or its
    name is not a package name."""
    try:
        info = path.stat()
        if not stat.S_ISREG(info.st_mode) or info.st_size > MAX_MANIFEST_BYTES:  # a FIFO would block the read
            return None
        with path.open("rb") as handle:
            data = handle.read(MAX_MANIFEST_BYTES + 1)
        root, _ = read_xml(data, str(path))
    except (OSError, URDFSyntaxError):
        return None
    element = root.find("name") if root.tag == "package" else None
    text = (element.text or "").strip() if element is not None else ""
    return text if PACKAGE_NAME.fullmatch(text) else None


def listing(items: list[str], shown: int = SHOWN) -> str:
    """``a, b, c, d and 3 more`` (``nowhere`` for none)."""
    if not items:
        return "nowhere"
    head = items[:shown]
    if len(items) > shown:
        return f"{', '.join(head)} and {len(items) - shown} more"
    return head[0] if len(head) == 1 else f"{', '.join(head[:-1])} and {head[-1]}"


def _subfolders(folder: Path) -> list[Path]:
    """The folders in ``folder`` (symlinks to folders included, hidden ones not), sorted; none when
    it cannot be listed."""
    try:
        with os.scandir(folder) as scan:
            return sorted(Path(e.path) for e in scan if not e.name.startswith(".") and _is_dir(e))
    except OSError:
        return []


def _is_dir(entry: os.DirEntry[str]) -> bool:
    try:
        return entry.is_dir()
    except OSError:
        return False
