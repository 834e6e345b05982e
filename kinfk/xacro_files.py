"""``.xacro`` robot descriptions -> URDF text, expanded with the ``xacro`` package from PyPI.

``$(find pkg)`` is resolved by kinfk's package resolver (:func:`kinfk.meshes.package_roots`, the
one ``package://`` meshes use) instead of ROS's ament index, so no ROS installation is needed.
xacro is imported only when a ``.xacro`` file is loaded.
"""

from __future__ import annotations

import contextlib
import io
import os
import re
from collections.abc import Iterator, Mapping
from pathlib import Path

from .catalogue import finding
from .errors import Location, URDFSyntaxError, UsageError
from .meshes import package_roots


def is_xacro(path: str | os.PathLike[str]) -> bool:
    return os.fspath(path).endswith(".xacro")


def expand(
    path: str | os.PathLike[str], args: Mapping[str, str] | None = None, packages: Mapping[str, str] | None = None
) -> bytes:
    """The URDF that xacro makes of ``path`` with ``args`` (``<xacro:arg>`` values); raises
    :class:`URDFSyntaxError` (code ``xacro-error``) naming the file when expansion fails."""
    import xacro  # only for .xacro files

    name = os.fspath(path)
    given = _Arguments({k: str(v) for k, v in (args or {}).items()})
    with _find_through(Path(name), packages or {}), contextlib.redirect_stderr(io.StringIO()) as noise:
        try:
            doc = xacro.process_file(name, mappings=given)
        except Exception as err:  # xacro raises XacroException, ExpatError, OSError, NameError, ...
            where = _where(xacro, name)
            message = _sentence(err)
            raise URDFSyntaxError(
                finding(
                    "xacro-error", Location(where, _line(err), ""), f"xacro cannot expand it: {message}", _hint(noise.getvalue())
                )
            ) from None
    unknown = sorted(set(given.provided) - given.seen)
    if unknown:
        import difflib

        close = difflib.get_close_matches(unknown[0], sorted(given.seen), n=1)
        hint = (
            f"did you mean '{close[0]}'?" if close else f"the file declares: {', '.join(sorted(given.seen)) or 'no <xacro:arg>'}"
        )
        raise UsageError(f'{name}: --xacro-arg {unknown[0]}: the file declares no <xacro:arg name="{unknown[0]}">; {hint}')
    return str(doc.toprettyxml(indent="  ")).encode("utf-8")


class _Arguments(dict[str, str]):
    """xacro's argument table, noting which names the file declares or reads (to catch typos)."""

    def __init__(self, provided: dict[str, str]) -> None:
        super().__init__(provided)
        self.provided = dict(provided)
        self.seen: set[str] = set()

    def __contains__(self, key: object) -> bool:
        self.seen.add(str(key))  # <xacro:arg name=...> asks whether a value was given
        return super().__contains__(key)

    def __getitem__(self, key: str) -> str:
        self.seen.add(key)
        return str(super().__getitem__(key))


@contextlib.contextmanager
def _find_through(base: Path, packages: Mapping[str, str]) -> Iterator[None]:
    """Make xacro's ``$(find pkg)`` use kinfk's package resolver while expanding."""
    from xacro import substitution_args

    def find(package: str) -> str:
        roots = package_roots(package, base.resolve().parent, packages)
        if not roots:
            raise OSError(
                f"$(find {package}): package '{package}' not found above the file, on ROS_PACKAGE_PATH, AMENT_PREFIX_PATH or in installed packages; pass --package {package}=PATH"
            )
        return str(roots[0])

    original = substitution_args._eval_find
    substitution_args._eval_find = find
    try:
        yield
    finally:
        substitution_args._eval_find = original


def _sentence(err: BaseException) -> str:
    """One clean sentence for an error xacro raises: a XacroException prints its message, the
    exception it wraps and a suffix, which often repeat one another ("No such file or directory: F
    [Errno 2] No such file or directory: 'F'") or show a class ("<class 'OSError'>: ...")."""
    parts = [str(err.args[0])] if err.args and err.args[0] is not None else []
    wrapped, suffix = getattr(err, "exc", None), getattr(err, "suffix", None)
    if isinstance(wrapped, BaseException):
        inner = wrapped.strerror if isinstance(wrapped, OSError) and wrapped.strerror else _sentence(wrapped)
        if inner not in " ".join(parts):
            parts.append(inner)
    if suffix:
        parts.append(str(suffix))
    text = _CLASS.sub("", " ".join(p for p in parts if p and p != "None"))
    return " ".join(text.split()) or type(err).__name__


_CLASS = re.compile(r"<class '[\w.]+'>:?\s*")


def _where(xacro: object, default: str) -> str:
    stack = getattr(xacro, "filestack", None) or []
    current = next((f for f in reversed(stack) if f), None)
    return str(current) if current else default


def _line(err: Exception) -> int:
    line = getattr(err, "lineno", None) or getattr(getattr(err, "exc", None), "lineno", None)
    return int(line) if isinstance(line, int) else 0


def _hint(noise: str) -> str:
    lines = [line.strip() for line in noise.splitlines() if line.strip()]
    return lines[-1][:200] if lines else "check the expression or include it names"
