"""``kinfk check``'s settings from a config file: ``[tool.kinfk.check]`` in a pyproject.toml, or a
kinfk.toml (the same keys at its top level, or under ``[check]``).

Keys: ``select`` (report only these rules), ``ignore`` (never these), ``per-file-ignores`` (glob ->
rules not reported for the files it matches), ``strict`` (warnings fail too) and ``inline`` (false:
``kinfk: ignore`` comments are not read, as ``--no-inline``)::

    [tool.kinfk.check]
    ignore = ["mass-not-positive"]
    strict = true
    per-file-ignores = { "legacy/**" = ["mesh-missing", "package-unresolved"], "*_sim.urdf" = ["joint-floating"] }

Which file, as ruff finds its own: for each checked file, the nearest folder above it with a
kinfk.toml, or a pyproject.toml that has a ``[tool.kinfk.check]`` table (kinfk.toml first when a
folder has both); a file with none above it (an installed robot, stdin) takes the one found from
the working directory; none at all means every rule, nothing ignored. Globs are relative to the
config file's folder, ``*`` stays within a folder and ``**`` spans folders; a glob without ``/``
matches a file's name in any folder, and a glob that matches a folder covers the files in it
(:mod:`.pathglob` matches them in linear time).

None of it can leave out a finding that means the file was not checked, or one that blocks loading
(:func:`kinfk.catalogue.silenceable`): a config file may come from the pull request being checked.
Naming such a rule in ``ignore`` or ``per-file-ignores`` (or ``--ignore``) is an error; ``select``
simply keeps them.
"""

from __future__ import annotations

import difflib
import os
import stat
import sys
from collections.abc import Iterable
from dataclasses import dataclass
from functools import cached_property
from typing import Any

from ..catalogue import RULES, silenceable
from ..errors import ArgumentError, Finding
from .pathglob import Glob, GlobError
from .suppress import unknown_rule

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

KINFK_TOML, PYPROJECT = "kinfk.toml", "pyproject.toml"
KEYS = ("select", "ignore", "per-file-ignores", "strict", "inline")
TABLE = "[tool.kinfk.check]"
MAX_CONFIG_BYTES = 1 << 20  # a config file is a few lines; this bounds what tomllib is handed
MAX_PER_FILE_IGNORES = 256  # globs, each matched against every checked path


class ConfigFileError(ArgumentError):
    """A config file kinfk cannot use: not TOML, an unknown key, a value of the wrong kind or an
    unknown rule code. ``file`` and ``key`` ("" for the whole file) say where."""

    def __init__(self, file: str, key: str, reason: str, line: int = 0) -> None:
        self.file, self.key, self.reason, self.line = file, key, reason, line
        where = f"{file}:{line}" if line else file
        super().__init__(f"{where}: {key}: {reason}" if key else f"{where}: {reason}")


@dataclass(frozen=True)
class Settings:
    """Which rules ``kinfk check`` reports for a file, and whether warnings fail it.

    ``select`` None means every rule; ``per_file_ignores`` holds (glob, codes) pairs, globs relative
    to ``root``; ``file`` is the config file they come from ("" for none); ``inline`` False: the
    file's ``kinfk: ignore`` comments are not read. None of them leaves out a finding that is not
    :func:`~kinfk.catalogue.silenceable` (see :meth:`keeps`)."""

    select: frozenset[str] | None = None
    ignore: frozenset[str] = frozenset()
    per_file_ignores: tuple[tuple[str, frozenset[str]], ...] = ()
    strict: bool = False
    file: str = ""
    root: str = ""
    inline: bool = True

    @cached_property
    def _globs(self) -> tuple[tuple[Glob, bool, frozenset[str]], ...]:
        """Each glob compiled, whether it matches names in any folder (no ``/``), and its codes."""
        return tuple((Glob(glob), "/" not in glob.strip("/"), codes) for glob, codes in self.per_file_ignores)

    def overridden(self, select: Iterable[str] | None, ignore: Iterable[str], strict: bool, *, inline: bool = True) -> Settings:
        """These settings with the command line's, which come later (as ruff layers them): ``select``
        (when given) replaces the file's select and ignore, ``ignore`` adds to what is left,
        ``strict`` turns strict on, ``inline`` False turns comments off. Per-file ignores stay.
        (Neither side can turn strict or comments back on once the other turned them off: a
        config file from a pull request cannot undo ``--strict`` or ``--no-inline``.)"""
        chosen: frozenset[str] | None = frozenset(select) if select is not None else self.select
        ignored = frozenset(ignore) if select is not None else self.ignore | frozenset(ignore)
        return Settings(
            chosen, ignored, self.per_file_ignores, self.strict or strict, self.file, self.root, self.inline and inline
        )

    def ignored(self, path: str | None) -> frozenset[str]:
        """The rules per-file-ignores turns off for the file at ``path`` (None: no file, stdin)."""
        if path is None or not self._globs:
            return frozenset()
        full = os.path.abspath(path)
        try:
            relative = os.path.relpath(full, self.root or os.getcwd()).replace(os.sep, "/")
        except ValueError:  # another drive (Windows)
            relative = "../"
        inside = not relative.startswith("../")
        off: set[str] = set()
        for regex, by_name, codes in self._globs:
            if (inside and regex.fullmatch(relative)) or (by_name and regex.fullmatch(os.path.basename(full))):
                off |= codes
        return frozenset(off)

    def reports(self, code: str, ignored: frozenset[str] = frozenset()) -> bool:
        """Whether rule ``code`` is reported, given the per-file ``ignored`` rules (a rule whose
        findings all are, :attr:`~kinfk.catalogue.Rule.always`, is)."""
        if RULES[code].always:
            return True
        return (self.select is None or code in self.select) and code not in self.ignore and code not in ignored

    def keeps(self, finding: Finding, ignored: frozenset[str] = frozenset()) -> bool:
        """Whether ``finding`` is reported, given the per-file ``ignored`` rules: every finding that
        is not :func:`~kinfk.catalogue.silenceable` (its file was not checked, or it blocks loading)
        is, whatever the settings say."""
        return not silenceable(finding) or self.reports(finding.code, ignored)


def read_config(path: str) -> Settings | None:
    """The settings of the config file at ``path``; None for a pyproject.toml without a
    ``[tool.kinfk.check]`` table. Raises :class:`ConfigFileError`."""
    shown = _shown(path)
    try:
        # Opened without blocking and checked on the descriptor: a FIFO named kinfk.toml would wait for a writer
        with open(os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0)), "rb") as handle:
            if not stat.S_ISREG(os.fstat(handle.fileno()).st_mode):
                raise ConfigFileError(shown, "", "is not a regular file; expected a TOML file")
            data = handle.read(MAX_CONFIG_BYTES + 1)
        if len(data) > MAX_CONFIG_BYTES:
            raise ConfigFileError(shown, "", f"over {MAX_CONFIG_BYTES >> 20} MiB; a config file is a few lines")
        text = data.decode("utf-8")
        doc = tomllib.loads(text)
    except OSError as err:
        raise ConfigFileError(shown, "", f"cannot be read: {err.strerror or err}") from None
    except tomllib.TOMLDecodeError as err:
        raise ConfigFileError(shown, "", f"not valid TOML: {err}") from None
    except UnicodeDecodeError as err:
        raise ConfigFileError(shown, "", f"not valid TOML: not UTF-8 ({err.reason})") from None
    except RecursionError:  # tomllib recurses once per level of [[[...]]] or {a = {b = ...}}
        raise ConfigFileError(shown, "", "not valid TOML: nested too deeply; a config file is a few lines") from None
    source = _Source(shown, path, text)
    if os.path.basename(path) == PYPROJECT:
        tool = doc.get("tool", {})
        kinfk = tool.get("kinfk") if isinstance(tool, dict) else None
        if kinfk is None:
            return None
        if not isinstance(kinfk, dict):
            raise ConfigFileError(shown, "[tool.kinfk]", "expected a table")
        extra = sorted(set(kinfk) - {"check"})
        if extra:
            raise ConfigFileError(shown, "[tool.kinfk]", f"unknown key '{extra[0]}'; kinfk reads {TABLE}")
        if "check" not in kinfk:
            return None
        return _settings(kinfk["check"], source, TABLE)
    if "check" in doc:
        extra = sorted(set(doc) - {"check"})
        if extra:
            raise ConfigFileError(shown, extra[0], "unknown key; with a [check] table, every key goes in it")
        return _settings(doc["check"], source, "[check]")
    return _settings(doc, source, "")


@dataclass(frozen=True)
class _Source:
    """The config file being read: its name as shown, its path and its text."""

    shown: str
    path: str
    text: str

    def line_of(self, code: str) -> int:
        """The first line (1-based) that names ``code`` in quotes, outside a ``select`` (0: none);
        tomllib keeps no lines, and this is where an error about ``code`` should point."""
        for number, line in enumerate(self.text.splitlines(), 1):
            value = line.split("#", 1)[0]
            if (f'"{code}"' in value or f"'{code}'" in value) and not value.lstrip().startswith("select"):
                return number
        return 0


def _settings(table: Any, source: _Source, where: str) -> Settings:
    shown = source.shown

    def key(name: str) -> str:
        return f"{where} {name}" if where else name

    if not isinstance(table, dict):
        raise ConfigFileError(shown, where, "expected a table")
    for name in table:
        if name not in KEYS:
            close = difflib.get_close_matches(name.replace("_", "-"), KEYS, n=1, cutoff=0.6)
            hint = f"did you mean '{close[0]}'?" if close else f"expected one of {', '.join(KEYS)}"
            raise ConfigFileError(shown, key(name), f"unknown key; {hint}")
    strict = table.get("strict", False)
    if not isinstance(strict, bool):
        raise ConfigFileError(shown, key("strict"), "expected true or false")
    inline = table.get("inline", True)
    if not isinstance(inline, bool):
        raise ConfigFileError(shown, key("inline"), "expected true or false")
    per_file = table.get("per-file-ignores", {})
    if not isinstance(per_file, dict):
        raise ConfigFileError(shown, key("per-file-ignores"), 'expected a table of glob = ["code", ...]')
    if len(per_file) > MAX_PER_FILE_IGNORES:
        raise ConfigFileError(shown, key("per-file-ignores"), f"{len(per_file)} globs; at most {MAX_PER_FILE_IGNORES}")
    globs = []
    for glob, codes in per_file.items():
        glob_key = key(f'per-file-ignores "{glob if len(glob) <= 60 else glob[:60] + "..."}"')
        try:
            Glob(glob)
        except GlobError as err:
            raise ConfigFileError(shown, glob_key, str(err)) from None
        globs.append((glob, _codes(codes, source, glob_key)))
    return Settings(
        select=_codes(table["select"], source, key("select"), ignoring=False) if "select" in table else None,
        ignore=_codes(table.get("ignore", []), source, key("ignore")),
        per_file_ignores=tuple(globs),
        strict=strict,
        file=shown,
        root=os.path.dirname(os.path.abspath(source.path)),
        inline=inline,
    )


def _codes(value: Any, source: _Source, key: str, ignoring: bool = True) -> frozenset[str]:
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise ConfigFileError(source.shown, key, 'expected a list of rule codes, e.g. ["mass-not-positive"]')
    for code in value:
        if code not in RULES:
            raise ConfigFileError(source.shown, key, unknown_rule(code))
        if ignoring and RULES[code].always:
            raise ConfigFileError(source.shown, key, not_ignorable(code), source.line_of(code))
    return frozenset(value)


def not_ignorable(code: str) -> str:
    """Why rule ``code`` (one whose :attr:`~kinfk.catalogue.Rule.always` is set) cannot be ignored."""
    return f"{code}: {RULES[code].always}; it is always reported, whatever is ignored"


def _shown(path: str) -> str:
    """``path`` relative to the working directory when it is below it (messages stay short)."""
    try:
        relative = os.path.relpath(path)
    except ValueError:  # another drive (Windows)
        return path
    return path if relative.startswith("..") else relative


class ConfigFinder:
    """The settings for each checked file, config files read once per run (see the module's docstring).

    ``config``: a config file to use for every file instead; ``isolated``: read none."""

    def __init__(self, config: str | None = None, isolated: bool = False) -> None:
        self._fixed: Settings | None = None
        self._isolated = isolated
        self._folders: dict[str, Settings | None] = {}
        self._default: Settings | None = None
        if config is not None:
            fixed = read_config(config)
            if fixed is None:
                raise ConfigFileError(_shown(config), "", f"has no {TABLE} table")
            self._fixed = fixed

    def for_file(self, path: str | None) -> Settings:
        """The settings for the file at ``path`` (None: stdin, which takes the working directory's)."""
        if self._fixed is not None:
            return self._fixed
        if self._isolated:
            return Settings()
        found = self._above(os.path.dirname(os.path.abspath(path))) if path is not None else None
        return found or self._cwd()

    def _cwd(self) -> Settings:
        if self._default is None:
            self._default = self._above(os.getcwd()) or Settings()
        return self._default

    def _above(self, folder: str) -> Settings | None:
        """The nearest config at or above ``folder``."""
        seen: list[str] = []
        found: Settings | None = None
        while True:
            if folder in self._folders:
                found = self._folders[folder]
                break
            seen.append(folder)
            found = self._here(folder)
            if found is not None:
                break
            parent = os.path.dirname(folder)
            if parent == folder:
                break
            folder = parent
        for visited in seen:
            self._folders[visited] = found
        return found

    @staticmethod
    def _here(folder: str) -> Settings | None:
        for name in (KINFK_TOML, PYPROJECT):
            path = os.path.join(folder, name)
            if os.path.isfile(path):
                settings = read_config(path)
                if settings is not None:
                    return settings
        return None


def parse_codes(items: Iterable[str], option: str, ignoring: bool = False) -> list[str]:
    """``["a,b", "c"]`` (a repeatable option of comma-separated codes) -> ``["a", "b", "c"]``;
    an unknown code (or, ``ignoring``, one no run can leave out) raises :class:`ArgumentError`
    naming ``option`` (and close matches)."""
    codes: list[str] = []
    for item in items:
        parts = [p.strip() for p in item.split(",")]
        if not any(parts):
            raise ArgumentError(f"{option} {item!r}: expected rule codes, e.g. {option} mass-not-positive,mesh-missing")
        for code in filter(None, parts):
            if code not in RULES:
                raise ArgumentError(f"{option} {code}: {unknown_rule(code)}")
            if ignoring and RULES[code].always:
                raise ArgumentError(f"{option} {not_ignorable(code)}")
            codes.append(code)
    return codes
