"""``.xacro`` robot descriptions -> URDF text, expanded with the ``xacro`` package from PyPI.

``$(find pkg)`` is resolved by kinfk's package resolver (:mod:`kinfk.urdf.packages`, the one
``package://`` meshes use, ``package_dirs`` crawled) instead of ROS's ament index, so no ROS
installation is needed.
xacro is imported only when a ``.xacro`` file is loaded.

By default a xacro file cannot run code (issue 11): while kinfk expands it, xacro's ``eval`` (of
``${...}``, yaml units and ``$(eval ...)``) is replaced by :mod:`kinfk.urdf.xacro.eval`, files are read
only below the file's folder (or its package) and the package folders, ``$(env NAME)`` reads only
the variables named in ``env``, and the expansion is bounded in time, calls, memory and output
(:mod:`kinfk.urdf.xacro.budget`, charged before it is spent). ``trust=True`` gives xacro's own
behaviour, except that a ``<!DOCTYPE>`` is refused in every file either way, before it is parsed,
as in URDF (:mod:`kinfk.urdf.xacro.document`). xacro keeps its state in module globals, so
expansions take turns.
"""

from __future__ import annotations

import contextlib
import io
import os
import re
import threading
from collections.abc import Callable, Collection, Iterator, Mapping
from pathlib import Path
from typing import Any, cast

from ...catalogue import finding
from ...errors import ArgumentError, Location, URDFSyntaxError
from ..packages import PACKAGE_NAME, PackageSearch, broad_folder
from ..robot_text import RobotText
from ..safexml import MAX_FILE_BYTES
from .budget import MAX_BYTES, MAX_ITEMS, Budget, Refused, text_size
from .calls import REFUSED_PYTHON, bounded, math_functions, python_functions
from .document import bounded_extension, document, evaluator_text, read, replacer, serialise
from .eval import Evaluator, Namespace
from .reads import confined, noting
from .sources import Sources

_TURNS = threading.Lock()
TRUST_HINT = "--trust-xacro (trust_xacro=True) expands a file you trust with xacro's full behaviour"


def expand_located(
    path: str | os.PathLike[str],
    args: Mapping[str, str] | None = None,
    search: PackageSearch | None = None,
    *,
    trust: bool = False,
    env: Collection[str] = (),
    data: bytes | None = None,
    deadline: float | None = None,
) -> RobotText:
    """The URDF that xacro makes of ``path`` with ``args`` (``<xacro:arg>`` values), ``$(find)``
    resolved by the package search ``search`` (None: no ``--package`` nor ``--package-dir``); ``env`` names the
    environment variables ``$(env)`` may read, ``trust`` lifts the sandbox. ``data`` is the file's
    content read elsewhere (stdin: ``path`` then need not exist; its includes and the sandbox's
    folder are relative to ``path``'s folder). ``deadline``, an absolute :func:`time.monotonic` time,
    replaces the sandbox's per-file time limit (``DEADLINE_S``): a whole run's budget. Raises :class:`URDFSyntaxError` (code
    ``xacro-error``) naming the file when expansion fails or is refused. The text, named
    ``PATH#expanded``, comes with where each of its lines came from (its ``sources``)."""
    import xacro  # only for .xacro files

    name = os.fspath(path)
    given = _Arguments({k: str(v) for k, v in (args or {}).items()})
    budget = Budget(MAX_BYTES, deadline=deadline, output_bytes=MAX_FILE_BYTES)
    home = _home(Path(name))
    search = PackageSearch() if search is None else search
    with (
        _TURNS,
        _find_through(Path(name), search) as found,
        contextlib.redirect_stderr(_Tail()) as noise,
    ):
        sandbox = contextlib.nullcontext() if trust else _sandbox(xacro, budget, _Confinement(home, search.named, found), env)
        counted = None if trust else budget
        sources = Sources(name, xacro.root_dir)
        try:  # noting: the files read, for view --watch; read: every file parsed, DOCTYPE refused
            with (
                sandbox,
                _patched(xacro, **noting(xacro)),
                _patched(xacro, parse=read(xacro, counted, sources), handle_macro_call=sources.calling(xacro.handle_macro_call)),
            ):
                if data is None:
                    doc = xacro.process_file(name, mappings=given)
                else:
                    doc = _process_data(xacro, name, data, given, counted, sources)
                text = serialise(doc, counted, MAX_FILE_BYTES, sources)
        except Refused as refusal:
            where = Location(refusal.file or _where(xacro, name), refusal.line, "")
            if refusal.code != "xacro-error":  # a DOCTYPE: refused as in a URDF file
                raise URDFSyntaxError(finding(refusal.code, where, str(refusal), "remove it")) from None
            hint = "" if trust else TRUST_HINT
            raise URDFSyntaxError(finding("xacro-error", where, f"kinfk refused to expand it: {refusal}", hint)) from None
        except Exception as err:  # xacro raises XacroException, ExpatError, OSError, NameError, ...
            where = Location(_where(xacro, name), _line(err), "")
            message = _sentence(err)
            raise URDFSyntaxError(
                finding("xacro-error", where, f"xacro cannot expand it: {message}", _hint(noise.text))
            ) from None
    unknown = sorted(set(given.provided) - given.seen)
    if unknown:
        import difflib

        close = difflib.get_close_matches(unknown[0], sorted(given.seen), n=1)
        hint = (
            f"did you mean '{close[0]}'?" if close else f"the file declares: {', '.join(sorted(given.seen)) or 'no <xacro:arg>'}"
        )
        raise ArgumentError(f'{name}: --xacro-arg {unknown[0]}: the file declares no <xacro:arg name="{unknown[0]}">; {hint}')
    return RobotText(text, f"{name}#expanded", sources.map(f"{name}#expanded"))


def expand(
    path: str | os.PathLike[str],
    args: Mapping[str, str] | None = None,
    search: PackageSearch | None = None,
    *,
    trust: bool = False,
    env: Collection[str] = (),
    data: bytes | None = None,
    deadline: float | None = None,
) -> bytes:
    """The URDF bytes :func:`expand_located` makes of ``path`` (the same arguments), without the
    map of where they came from: ``kinfk expand``'s text."""
    return expand_located(path, args, search, trust=trust, env=env, data=data, deadline=deadline).data


def _process_data(xacro: Any, name: str, data: bytes, given: dict[str, str], budget: Budget | None, sources: Sources) -> Any:
    """``xacro.process_file`` of a file whose content ``data`` was read elsewhere, as if it were ``name``."""
    xacro.init_stacks(name)  # relative includes resolve from name's folder, as for a file there
    doc = document(data, name, budget, sources)  # as xacro.parse reads a file's text
    xacro.process_doc(doc, mappings=given)
    return doc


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
def _find_through(base: Path, where: PackageSearch) -> Iterator[list[Path]]:
    """Make xacro's ``$(find pkg)`` use kinfk's package resolver while expanding; yields the list
    of package folders found so far (files below them may be read)."""
    from xacro import substitution_args

    found: list[Path] = []

    def find(package: str) -> str:
        root = next(where.roots(package, base.resolve().parent), None)  # the first: no further search
        if root is None:
            raise OSError(
                f"$(find {package}): package '{package}' not found ({where.looked(package, base.resolve().parent)}); "
                f"pass --package {package}=PATH or --package-dir FOLDER (a folder holding it)"
            )
        if PACKAGE_NAME.fullmatch(package):  # not '.ssh' nor 'a/../../etc': those open nothing
            found.append(root.resolve())
        return str(root)

    with _patched(substitution_args, _eval_find=find):
        yield found


@contextlib.contextmanager
def _patched(module: object, **replacements: object) -> Iterator[None]:
    """Set attributes of ``module`` for the duration, then restore them (deleting the ones it lacked),
    also when the body raises."""
    missing = object()
    saved = {name: vars(module).get(name, missing) for name in replacements}
    for name, value in replacements.items():
        setattr(module, name, value)
    try:
        yield
    finally:
        for name, value in saved.items():
            if value is missing:
                delattr(module, name)
            else:
                setattr(module, name, value)


def _home(top: Path) -> Path:
    """The folder tree a xacro file may read: its folder, or the ROS package (a folder with a
    package.xml, up to three levels up) it is part of, so that ``../meshes/x.xacro`` in
    ``pkg/urdf/`` works."""
    folder = top.resolve().parent
    for candidate in (folder, *folder.parents)[:4]:
        if candidate.parent != candidate and (candidate / "package.xml").is_file():
            return candidate
    return folder


class _Confinement:
    """Which files a sandboxed expansion may open: below the file's home, a --package folder or a
    folder ``$(find)`` resolved, never a hidden one (``.ssh``, ``.aws``: kinfk's resolver also finds
    a folder of the package's name above the file, so ``$(find .ssh)`` would be ``~/.ssh``). A
    ``$(find)`` folder that is the home directory, holds it or sits at the top of the file system
    (``$(find alice)`` from ``/home/alice/robot.xacro``) opens nothing. Paths are resolved (``..``
    and symlinks) before the check."""

    def __init__(self, home: Path, packages: Mapping[str, str], found: list[Path]) -> None:
        self.home, self.found = home, found
        self.packages = [Path(p).expanduser().resolve() for p in packages.values()]

    def check(self, filename: str, by: str | None = None) -> None:
        real = Path(filename).resolve()
        roots = (self.home, *self.packages, *(root for root in self.found if not broad_folder(root)))
        inside = [real.relative_to(root).parts for root in roots if real.is_relative_to(root)]
        if inside and all(any(part.startswith(".") for part in parts) for parts in inside):
            raise Refused(f"reading '{filename}': kinfk does not read hidden files or folders for a xacro file", by)
        if not inside:
            raise Refused(
                f"reading '{filename}': it is outside {self.home} and the package folders (--package NAME=PATH adds one)", by
            )


@contextlib.contextmanager
def _sandbox(xacro: Any, budget: Budget, confinement: _Confinement, env: Collection[str]) -> Iterator[None]:
    """Patch xacro for one sandboxed expansion (see the module docstring), restored after."""
    from xacro import substitution_args as subst

    evaluator = Evaluator(budget, namespaces=(xacro.Table,), records=(xacro.YamlDictWrapper,))
    safe = bounded(evaluator.check, budget)

    reads = confined(xacro, budget, confinement, evaluator.check)
    load_yaml = reads.pop("load_yaml")

    def tokenize(text: str, sep: str = ",; ", skip_empty: bool = True) -> list[str]:
        """xacro.tokenize, with ``sep`` taken as characters (xacro puts it into a regex unescaped:
        a ReDoS no deadline can stop)."""
        return cast(list[str], xacro.tokenize(text, re.escape(sep), skip_empty))  # xacro is untyped

    def env_(name: str) -> str:
        if name not in env:
            raise Refused(
                f"$(env {name}): kinfk passes no environment variable to a xacro file unless named (--xacro-env {name})"
            )
        return cast(str, original_env(name))

    def optenv(name: str, default: str = "") -> str:
        return os.environ.get(name, default) if name in env else default

    python = python_functions(safe)
    maths = math_functions(safe)
    members = dict.items(xacro._global_symbols["xacro"])
    xacro_members = {name: value for name, value in members}
    xacro_members |= {"load_yaml": load_yaml, "tokenize": tokenize, "fatal": _bounded_fatal(xacro_members["fatal"])}
    spaces = {
        "python": Namespace("python", python, REFUSED_PYTHON),
        "math": Namespace("math", maths),
        "xacro": Namespace("xacro", xacro_members),
    }
    top = maths | python | {name: xacro_members[name] for name in ("load_yaml", "abs_filename", "dotify")}
    for name, original in xacro._global_symbols.items():
        evaluator.replace(original, spaces.get(name, top.get(name, original)))
    evaluator.allow([*python.values(), *maths.values(), *xacro_members.values()])

    def safe_eval(expr: str, symbols: Mapping[str, object], locals: object = None) -> object:
        return evaluator.evaluate(str(expr), _reader(symbols))

    state: dict[str, Any] = {"context": {}}
    functions: dict[str, object] = {
        "arg": lambda name: subst.convert_value(subst._eval_arg(name, args=state["context"]["arg"]), "auto"),
        "dirname": lambda: subst._eval_dirname(state["context"]["filename"]),
        "env": env_, "optenv": optenv, "find": subst._eval_find,
        "true": True, "false": False, "True": True, "False": False,
        **maths, "list": list, "dict": dict, "map": safe["map"], "str": str, "float": float, "int": int,
    }  # fmt: skip
    evaluator.allow(functions.values())

    def eval_(text: str, context: dict[str, Any]) -> str:
        """``$(eval ...)``: xacro's names (functions first, then arguments, typed), no ``eval``."""
        state["context"] = context
        args = context.setdefault("arg", {})

        def lookup(name: str) -> object:
            if name in functions:
                return functions[name]
            if name not in args:
                raise NameError(f"name '{name}' is not defined")
            return subst.convert_value(args[name], "auto")

        return str(evaluator.evaluate(text, lookup))

    original_env = subst._eval_env
    eval_all, macro_call = xacro.eval_all, xacro.handle_macro_call

    def counted_eval_all(node: Any, *rest: Any) -> None:
        budget.element()
        eval_all(node, *rest)

    def counted_macro_call(node: Any, *rest: Any) -> bool:
        if node.tagName.startswith("xacro:"):
            budget.macro_call()
        return bool(macro_call(node, *rest))

    with (
        _patched(
            xacro, **reads, safe_eval=safe_eval, eval_all=counted_eval_all, handle_macro_call=counted_macro_call,
            eval_text=evaluator_text(xacro, budget), eval_extension=bounded_extension(xacro), replace_node=replacer(budget),
        ),
        _patched(subst, _eval=eval_, _eval_env=env_, _eval_optenv=optenv),
    ):  # fmt: skip
        yield


def _bounded_fatal(fatal: Callable[..., object]) -> Callable[..., object]:
    """``xacro.fatal(*args)``, which joins its arguments' text into its message: refused first if
    that would be over ``MAX_ITEMS`` characters."""

    def bounded_fatal(*args: object) -> object:
        if sum(text_size(arg) + 1 for arg in args) > MAX_ITEMS:
            raise Refused(f"xacro.fatal() of more than {MAX_ITEMS} characters")
        return fatal(*args)

    return bounded_fatal


def _reader(symbols: Mapping[str, object]) -> Callable[[str], object]:
    def lookup(name: str) -> object:
        try:
            return symbols[name]
        except KeyError:
            raise NameError(f"name '{name}' is not defined") from None

    return lookup


class _Tail(io.TextIOBase):
    """xacro's stderr, of which only the end is kept (the last line is the finding's hint)."""

    def __init__(self) -> None:
        self.text = ""

    def write(self, text: str) -> int:
        self.text = (self.text + text)[-4096:]
        return len(text)


def _sentence(err: BaseException) -> str:
    """One clean sentence for an error xacro raises: a XacroException prints its message, the
    exception it wraps and a suffix, which often repeat one another ("No such file or directory: F
    [Errno 2] No such file or directory: 'F'") or show a class ("<class 'OSError'>: ...")."""
    if isinstance(err, UnicodeDecodeError):  # its args[0] is only the codec's name ("utf-8")
        return f"the text is not {err.encoding.upper()}: byte 0x{err.object[err.start]:02x} at offset {err.start} ({err.reason})"
    parts = [str(err.args[0])] if err.args and err.args[0] is not None else []
    wrapped, suffix = getattr(err, "exc", None), getattr(err, "suffix", None)
    if isinstance(wrapped, BaseException):
        inner = wrapped.strerror if isinstance(wrapped, OSError) and wrapped.strerror else _sentence(wrapped)
        if inner not in " ".join(parts):
            parts.append(inner)
    if suffix:
        parts.append(str(suffix))
    text = _CLASS.sub("", " ".join(p[:_MESSAGE_CHARS] for p in parts if p and p != "None"))
    text = " ".join(text.split()) or type(err).__name__
    return text if len(text) <= _MESSAGE_CHARS else text[: _MESSAGE_CHARS - 3] + "..."


_CLASS = re.compile(r"<class '[\w.]+'>:?\s*")
_MESSAGE_CHARS = 1000  # a finding is one line: a value xacro.fatal() prints is cut there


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
