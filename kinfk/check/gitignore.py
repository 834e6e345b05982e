"""Git's ignore rules for ``kinfk check DIR``, read from the rule files themselves: no git runs.

A checked folder may hold what git takes for a repository (``HEAD``, ``objects/``, ``refs/`` and a
``config`` naming ``core.fsmonitor``, a command git runs), and a vendored folder its own ``.git``:
so kinfk reads no git configuration and runs no git. It reads rule files only, as git would:

- the work tree holding a folder is its nearest ancestor (the folder itself included) holding
  ``.git``, a folder or a file (a submodule's, a worktree's); outside one, nothing is ignored;
- its rules are the ``.gitignore`` of each folder from the top down, a deeper file taking
  precedence, and below them ``.git/info/exclude`` (when ``.git`` is a folder): the last matching
  pattern of the first file with one decides (:mod:`kinfk.check.gitpattern` says what matches);
- a folder ignored as a whole is not entered (git cannot re-include below it), and a folder below
  holding ``.git`` is a repository of its own: its rules start afresh, as git's do there.

Not read: ``core.excludesFile`` (the user's global ignore file: git configuration is what a checked
folder must not get to choose, so none is read), ``core.ignoreCase``, and the index (a file git
tracks although a rule matches it is skipped like an untracked one). A rule file is read only when
it is a regular file (a symbolic link is not followed, as git does for ``.gitignore``) of at most
:data:`MAX_RULE_FILE_BYTES`; otherwise its rules do not apply, which only leaves files to check.
"""

from __future__ import annotations

import os
import stat
from collections.abc import Collection
from dataclasses import dataclass, field

from .gitpattern import Pattern, parse

MAX_RULE_FILE_BYTES = 1 << 20  # real .gitignore files are a few kB


def read_rules(path: str, base: tuple[str, ...]) -> tuple[Pattern, ...]:
    """The patterns of the rule file at ``path``, whose folder is ``base`` below the work tree's
    top (names as :func:`segment` has them); none when it is missing, not a regular file, a
    symbolic link, over :data:`MAX_RULE_FILE_BYTES`, or unreadable."""
    try:
        if not stat.S_ISREG(os.lstat(path).st_mode):
            return ()
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_NONBLOCK", 0))
    except OSError:
        return ()
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode) or info.st_size > MAX_RULE_FILE_BYTES:
            return ()
        with os.fdopen(fd, "rb", closefd=False) as file:
            data = file.read(MAX_RULE_FILE_BYTES + 1)
    except OSError:
        return ()
    finally:
        os.close(fd)
    if len(data) > MAX_RULE_FILE_BYTES:
        return ()  # grew since fstat
    lines = data.removeprefix(b"\xef\xbb\xbf").split(b"\n")
    return tuple(p for p in (parse(line, base) for line in lines) if p is not None)


@dataclass(frozen=True)
class Rules:
    """The rules in effect for the entries of one folder: its own rule files' ``patterns`` (lowest
    precedence first) and ``parent``'s; ``rel`` is the folder below the work tree's top, as
    :func:`segment` has its names."""

    parent: Rules | None
    patterns: tuple[Pattern, ...]
    rel: tuple[str, ...]
    _fixed_work: int = field(init=False, repr=False)  # patterns' work, here and above
    _spanning_work: int = field(init=False, repr=False)  # that of patterns with '**', per name

    def __post_init__(self) -> None:
        up = self.parent
        fixed = sum(p.work for p in self.patterns if not p.spans) + (up._fixed_work if up else 0)
        spanning = sum(p.work for p in self.patterns if p.spans) + (up._spanning_work if up else 0)
        object.__setattr__(self, "_fixed_work", fixed)
        object.__setattr__(self, "_spanning_work", spanning)

    @property
    def read_work(self) -> int:
        """What reading this folder's own rule files cost, in cheap comparisons."""
        return sum(p.read_work for p in self.patterns)

    @property
    def match_work(self) -> int:
        """What :meth:`ignored` may cost for one entry, in cheap comparisons."""
        return self._fixed_work + self._spanning_work * (len(self.rel) + 1)

    def ignored(self, name: str, is_dir: bool) -> bool:
        """Whether git ignores the entry ``name`` of this folder (``is_dir``: a folder, not a link
        to one): the last pattern matching it, deepest rule file first, unless that one is ``!``."""
        path = (*self.rel, segment(name))
        rules: Rules | None = self
        while rules is not None:
            for pattern in reversed(rules.patterns):
                if pattern.matches(path, is_dir):
                    return not pattern.negated
            rules = rules.parent
        return False


def folder_rules(parent: Rules | None, folder: str, names: Collection[str]) -> Rules | None:
    """The rules for the entries of ``folder`` (which holds ``names``), its parent folder's rules
    being ``parent``: a repository's own when it holds ``.git``, else ``parent``'s and its
    ``.gitignore``'s; None outside a work tree."""
    ignore = os.path.join(folder, ".gitignore")
    if ".git" in names:
        git = os.path.join(folder, ".git")
        exclude = _is_folder(git) and _is_folder(os.path.join(git, "info"))
        own = read_rules(os.path.join(git, "info", "exclude"), ()) if exclude else ()
        return Rules(None, own + (read_rules(ignore, ()) if ".gitignore" in names else ()), ())
    if parent is None:
        return None
    rel = (*parent.rel, segment(os.path.basename(os.path.normpath(folder))))
    return Rules(parent, read_rules(ignore, rel) if ".gitignore" in names else (), rel)


def start_rules(folder: str) -> Rules | None:
    """The rules for the entries of ``folder`` as :func:`folder_rules` has them, the work tree's
    top found by looking for ``.git`` in ``folder`` and then its ancestors (links resolved, as git
    resolves the working directory); None outside a work tree."""
    chain = [os.path.realpath(folder)]
    while not os.path.lexists(os.path.join(chain[-1], ".git")):
        up = os.path.dirname(chain[-1])
        if up == chain[-1]:
            return None
        chain.append(up)
    rules: Rules | None = None
    for i, path in enumerate(reversed(chain)):
        rules = folder_rules(rules, path, (".git", ".gitignore") if i == 0 else (".gitignore",))
    return rules


def segment(name: str) -> str:
    """``name`` as git compares it: its bytes on disk, one latin-1 character a byte."""
    return os.fsencode(name).decode("latin-1")


def _is_folder(path: str) -> bool:
    """A real folder, not a link to one (a checked ``.git`` may point anywhere)."""
    try:
        return stat.S_ISDIR(os.lstat(path).st_mode)
    except OSError:
        return False
