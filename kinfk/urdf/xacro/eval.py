"""xacro's ``${...}`` and ``$(eval ...)`` expressions without Python's ``eval``: parsed with
:func:`ast.parse` and evaluated node by node over a whitelist, with bounds on what one expression
and one expansion may cost.

xacro evaluates expressions with ``eval`` behind a filter on names that start with ``__``; strings,
``python.type`` and ``python.vars`` still reach every object of the process (issue 11). Here only
data and a fixed table of functions are reachable: constants, names of the symbol table, operators,
literals, subscripts, attributes of namespaces (``math.``, ``python.``, ``xacro.``, include
namespaces) and of yaml dictionaries, and calls to the functions of :mod:`kinfk.urdf.xacro.calls`. Anything else, and any value
over a bound, is :class:`Refused`.
"""

from __future__ import annotations

import ast
import functools
import operator
import re
from collections.abc import Callable, Iterable, Iterator, Mapping
from typing import Any

from .budget import (
    ITEM_BYTES,
    MAX_INT_BITS,
    MAX_ITEMS,
    MAX_WIDTH,
    Budget,
    Refused,
    joined_text,
    size_of,
    text_bytes,
    text_size,
)

MAX_DEPTH = 100  # nesting of one expression
MAX_EXPRESSION_CHARS = 100_000


class Namespace:
    """A sandboxed namespace (``math``, ``python``, ``xacro``): dotted access to a fixed table.
    Deliberately not a Mapping, so that ``'%(name)s' % math`` cannot read through it."""

    __slots__ = ("_members", "_refused", "label")

    def __init__(self, label: str, members: Mapping[str, object], refused: Mapping[str, str] | None = None) -> None:
        self.label, self._members, self._refused = label, dict(members), dict(refused or {})

    def member(self, name: str) -> object:
        if name in self._refused:
            raise Refused(f"{self.label}.{name} is not available: {self._refused[name]}")
        try:
            return self._members[name]
        except KeyError:
            raise NameError(f"name '{self.label}.{name}' is not defined") from None

    def __repr__(self) -> str:
        return f"<namespace {self.label}>"


class Evaluator:
    """Evaluates expressions against a symbol lookup. Only the functions given to :meth:`allow` may
    be called (or passed to a call); :meth:`replace` says what xacro's own namespaces and functions
    become; ``namespaces`` (xacro's) and ``records`` (yaml dictionaries) are the types whose
    attributes are keys (``ns.name``, ``robot.arm.length``)."""

    def __init__(self, budget: Budget, namespaces: tuple[type, ...] = (), records: tuple[type, ...] = ()) -> None:
        self.budget, self.namespaces, self.records = budget, namespaces, records
        self.callables: dict[int, Callable[..., Any]] = {}
        self.adoptions: dict[int, object] = {}

    def allow(self, functions: Iterable[object]) -> None:
        """Let expressions call ``functions`` (and pass them to calls)."""
        self.callables.update((id(f), f) for f in functions if callable(f))

    def adopt(self, value: object) -> object:
        """What a name or attribute yielding ``value`` means in the sandbox (see :meth:`replace`)."""
        return self.adoptions.get(id(value), value)

    def replace(self, original: object, sandboxed: object) -> None:
        """Names that yield ``original`` (one of xacro's namespaces or functions) yield ``sandboxed``.
        Keyed by identity: ``original`` stays alive in xacro's symbol table, so no other object
        shares its id."""
        self.adoptions[id(original)] = sandboxed

    def evaluate(self, text: str, lookup: Callable[[str], object]) -> object:
        """The value of expression ``text``; names are read with ``lookup`` (raising NameError)."""
        self.budget.tick()
        if len(text) > MAX_EXPRESSION_CHARS:
            raise Refused(f"expression of {len(text)} characters (at most {MAX_EXPRESSION_CHARS})")
        return _Run(self, lookup).value(_parse(text.strip()), 0)

    def check(self, value: object) -> object:
        """``value`` if within the bounds (its size spent from the budget), else :class:`Refused`.
        A container's text counts too (at most ``MAX_ITEMS`` characters), so that ``str()`` of a
        value that passed, wherever xacro makes it, stays within the bound."""
        if isinstance(value, int) and not isinstance(value, bool):
            if value.bit_length() > MAX_INT_BITS:
                raise Refused(f"integer of more than {MAX_INT_BITS} bits")
        elif isinstance(value, str):
            if len(value) > MAX_ITEMS:
                raise Refused(f"value of more than {MAX_ITEMS} items or characters")
            self.budget.spend(text_bytes(value))
        elif isinstance(value, bytes | list | tuple | dict | set | frozenset):
            size = size_of(value)
            if size > MAX_ITEMS or text_size(value) > MAX_ITEMS:
                raise Refused(f"value of more than {MAX_ITEMS} items or characters (as text)")
            self.budget.spend(size if isinstance(value, bytes) else size * ITEM_BYTES)
        return value

    def callable(self, value: object) -> Callable[..., Any]:
        if id(value) not in self.callables:
            raise Refused(f"calling {_describe(value)} is not allowed (only math, python and xacro functions)")
        return self.callables[id(value)]


@functools.lru_cache(maxsize=4096)
def _parse(text: str) -> ast.expr:
    try:
        return ast.parse(text, mode="eval").body
    except (RecursionError, MemoryError):
        raise Refused(f"expression nested deeper than {MAX_DEPTH} levels") from None


def _short(value: object) -> str:
    """``repr(value)`` cut to a length a one-line message can carry."""
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _describe(value: object) -> str:
    name = getattr(value, "__name__", None)
    return f"'{name}'" if isinstance(name, str) else f"a {type(value).__name__}"


_BINARY: dict[type, Callable[[Any, Any], Any]] = {
    ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul, ast.Div: operator.truediv,
    ast.FloorDiv: operator.floordiv, ast.Mod: operator.mod, ast.Pow: operator.pow, ast.LShift: operator.lshift,
    ast.RShift: operator.rshift, ast.BitOr: operator.or_, ast.BitXor: operator.xor, ast.BitAnd: operator.and_,
}  # fmt: skip
_UNARY: dict[type, Callable[[Any], Any]] = {
    ast.UAdd: operator.pos, ast.USub: operator.neg, ast.Not: operator.not_, ast.Invert: operator.invert,
}  # fmt: skip
_COMPARE: dict[type, Callable[[Any, Any], Any]] = {
    ast.Eq: operator.eq, ast.NotEq: operator.ne, ast.Lt: operator.lt, ast.LtE: operator.le, ast.Gt: operator.gt,
    ast.GtE: operator.ge, ast.Is: operator.is_, ast.IsNot: operator.is_not,
    ast.In: lambda a, b: a in b, ast.NotIn: lambda a, b: a not in b,
}  # fmt: skip
_CONVERSIONS: dict[int, Callable[[object], str]] = {ord("s"): str, ord("r"): repr, ord("a"): ascii}
_SEQUENCES = (str, bytes, list, tuple)
_PERCENT = re.compile(r"%(?:\([^)]*\))?[-#0 +]*(\*|\d*)(?:\.(\*|\d*))?")
_NUMBERS = re.compile(r"\d+")


class _Run:
    """One evaluation: the tree walk, with the lookup of that expression's symbol table."""

    def __init__(self, evaluator: Evaluator, lookup: Callable[[str], object]) -> None:
        self.ev, self.lookup = evaluator, lookup

    def value(self, node: ast.AST, depth: int) -> Any:
        if depth > MAX_DEPTH:
            raise Refused(f"expression nested deeper than {MAX_DEPTH} levels")
        method = getattr(self, type(node).__name__, None)
        if method is None:
            raise Refused(f"{_construct(node)} is not allowed in an expression")
        return method(node, depth + 1)

    def many(self, nodes: Iterable[ast.expr], depth: int) -> list[Any]:
        items: list[Any] = []
        for node in nodes:
            if isinstance(node, ast.Starred):
                items.extend(self.value(node.value, depth))
            else:
                items.append(self.value(node, depth))
        return items

    def Constant(self, node: ast.Constant, depth: int) -> Any:
        return self.ev.check(node.value)

    def Name(self, node: ast.Name, depth: int) -> Any:
        if node.id.startswith("_"):
            raise Refused(f"name '{node.id}': names starting with '_' are not allowed")
        return self.ev.adopt(self.lookup(node.id))

    def Attribute(self, node: ast.Attribute, depth: int) -> Any:
        return self.member(self.value(node.value, depth), node.attr)

    def member(self, obj: object, name: object) -> Any:
        if not isinstance(name, str) or not name.isidentifier() or name.startswith("_"):
            raise Refused(f"attribute {_short(name)}: only names not starting with '_' are allowed")
        if isinstance(obj, Namespace):
            return obj.member(name)
        if isinstance(obj, self.ev.namespaces + self.ev.records):
            try:
                return self.ev.adopt(obj[name])  # type: ignore[index]
            except KeyError:
                raise NameError(f"name '{name}' is not defined") from None
        raise Refused(f"attribute '.{name}' of {_describe(obj)} is not allowed (only of namespaces and yaml dictionaries)")

    def Subscript(self, node: ast.Subscript, depth: int) -> Any:
        obj, key = self.value(node.value, depth), self.value(node.slice, depth)
        if isinstance(obj, (Namespace, *self.ev.namespaces)):
            return self.member(obj, key)  # xacro's namespaces are dicts: python['type'] is python.type
        if not isinstance(obj, (*_SEQUENCES, dict, range)):
            raise Refused(f"subscript of {_describe(obj)} is not allowed")
        return self.ev.check(obj[key])

    def Slice(self, node: ast.Slice, depth: int) -> slice:
        parts = (None if part is None else self.value(part, depth) for part in (node.lower, node.upper, node.step))
        return slice(*parts)

    def BinOp(self, node: ast.BinOp, depth: int) -> Any:
        left, right = self.value(node.left, depth), self.value(node.right, depth)
        op = type(node.op)
        if op not in _BINARY:
            raise Refused(f"operator {_construct(node.op)} is not allowed")
        precheck(op, left, right)
        return self.ev.check(_BINARY[op](left, right))

    def UnaryOp(self, node: ast.UnaryOp, depth: int) -> Any:
        return self.ev.check(_UNARY[type(node.op)](self.value(node.operand, depth)))

    def BoolOp(self, node: ast.BoolOp, depth: int) -> Any:
        result: Any = None
        for operand in node.values:
            result = self.value(operand, depth)
            if bool(result) == isinstance(node.op, ast.Or):
                return result
        return result

    def Compare(self, node: ast.Compare, depth: int) -> bool:
        left = self.value(node.left, depth)
        for op, comparator in zip(node.ops, node.comparators, strict=True):
            right = self.value(comparator, depth)
            if not _COMPARE[type(op)](left, right):
                return False
            left = right
        return True

    def IfExp(self, node: ast.IfExp, depth: int) -> Any:
        return self.value(node.body if self.value(node.test, depth) else node.orelse, depth)

    def List(self, node: ast.List, depth: int) -> Any:
        return self.ev.check(self.many(node.elts, depth))

    def Tuple(self, node: ast.Tuple, depth: int) -> Any:
        return self.ev.check(tuple(self.many(node.elts, depth)))

    def Set(self, node: ast.Set, depth: int) -> Any:
        return self.ev.check(set(self.many(node.elts, depth)))

    def Dict(self, node: ast.Dict, depth: int) -> Any:
        result: dict[Any, Any] = {}
        for key, value in zip(node.keys, node.values, strict=True):
            if key is None:  # {**other}
                result.update(self.value(value, depth))
            else:
                result[self.value(key, depth)] = self.value(value, depth)
        return self.ev.check(result)

    def JoinedStr(self, node: ast.JoinedStr, depth: int) -> str:
        parts = [str(self.value(part, depth)) for part in node.values]  # each a constant or a bounded format
        joined_text(parts, self.ev.budget)
        return "".join(parts)

    def FormattedValue(self, node: ast.FormattedValue, depth: int) -> str:
        value = self.value(node.value, depth)
        spec = "" if node.format_spec is None else self.value(node.format_spec, depth)
        if any(int(n) > MAX_WIDTH for n in _NUMBERS.findall(spec)):
            raise Refused(f"format width or precision over {MAX_WIDTH} in {_short(spec)}")
        if text_size(value, quoted=node.conversion in (ord("r"), ord("a"))) + MAX_WIDTH > MAX_ITEMS:
            raise Refused(f"format of more than {MAX_ITEMS} characters")
        if node.conversion != -1:
            value = _CONVERSIONS[node.conversion](value)
        return format(value, spec)

    def Call(self, node: ast.Call, depth: int) -> Any:
        function = self.ev.callable(self.value(node.func, depth))
        args = self.many(node.args, depth)
        kwargs: dict[str, Any] = {}
        for keyword in node.keywords:
            value = self.value(keyword.value, depth)
            kwargs.update(value if keyword.arg is None else {keyword.arg: value})
        for arg in (*args, *kwargs.values()):
            if callable(arg):
                self.ev.callable(arg)  # passing a function (map, sorted's key) is calling it
        self.ev.budget.tick()
        if args and function in _TEXT_MAKERS and text_size(args[0], quoted=_TEXT_MAKERS[function]) > MAX_ITEMS:
            raise Refused(f"{function.__name__}() of more than {MAX_ITEMS} characters")
        if args and function in _COLLECTIONS:
            args[0] = _collected(args[0])
        return self.ev.check(function(*args, **kwargs))


_TEXT_MAKERS: dict[object, bool] = {str: False, repr: True, ascii: True}  # -> whether strings are quoted
_COLLECTIONS = frozenset({list, tuple, set, frozenset, sorted, dict})


def _collected(items: Any) -> Any:
    """``items`` for a collection to be built of (``list(...)``, ``sorted(...)``): a container as it
    is (its size and text were bounded when it was made), a range if its list's text is within
    ``MAX_ITEMS`` characters, an iterator (``map``, ``zip``) drawn item by item, refused as soon
    as the items drawn are over ``MAX_ITEMS`` characters as text."""
    if isinstance(items, str | bytes | list | tuple | dict | set | frozenset):
        return items
    if isinstance(items, range):
        digits = max(len(str(items.start)), len(str(items.stop)))
        if len(items) * (digits + 2) > MAX_ITEMS:
            raise Refused(f"a collection of more than {MAX_ITEMS} characters as text")
        return items

    def drawn() -> Iterator[Any]:
        chars = 0
        for item in items:
            chars += text_size(item, quoted=True) + 2
            if chars > MAX_ITEMS:
                raise Refused(f"a collection of more than {MAX_ITEMS} characters as text")
            yield item

    return drawn()


def _construct(node: ast.AST) -> str:
    names = {"Lambda": "lambda", "NamedExpr": "':='", "ListComp": "a comprehension", "SetComp": "a comprehension",
             "DictComp": "a comprehension", "GeneratorExp": "a generator", "Await": "await", "Yield": "yield",
             "MatMult": "'@'"}  # fmt: skip
    return names.get(type(node).__name__, type(node).__name__)


def precheck(op: type, left: Any, right: Any) -> None:
    """Refuse operations whose result would be over a bound before computing it (``2**10**10``
    and ``'a'*10**10`` would run out of memory or time first)."""
    if op is ast.Pow and _is_int(left) and _is_int(right) and right > 0 and abs(left) > 1:
        if right * abs(left).bit_length() > MAX_INT_BITS:
            raise Refused(f"power over {MAX_INT_BITS} bits")
    elif op is ast.LShift and _is_int(left) and _is_int(right) and left and right > MAX_INT_BITS:
        raise Refused(f"shift over {MAX_INT_BITS} bits")
    elif op is ast.Mult:
        for seq, times in ((left, right), (right, left)):
            if isinstance(seq, _SEQUENCES) and _is_int(times) and len(seq) * max(times, 0) > MAX_ITEMS:
                raise Refused(f"repetition of more than {MAX_ITEMS} items or characters")
    elif op is ast.Add and isinstance(left, _SEQUENCES) and isinstance(right, _SEQUENCES):
        if len(left) + len(right) > MAX_ITEMS:
            raise Refused(f"value of more than {MAX_ITEMS} items or characters")
    elif op is ast.Mod and isinstance(left, str | bytes):
        text = left if isinstance(left, str) else left.decode("latin-1")
        fields = _PERCENT.findall(text)
        for width, precision in fields:
            if "*" in (width, precision) or max(int(width or 0), int(precision or 0)) > MAX_WIDTH:
                raise Refused(f"'%' format width or precision over {MAX_WIDTH} (or '*')")
        if len(text) + len(fields) * (text_size(right, quoted=True) + MAX_WIDTH) > MAX_ITEMS:  # '%(k)s' * 10**5 % {'k': text}
            raise Refused(f"'%' format of more than {MAX_ITEMS} characters")


def _is_int(value: object) -> bool:
    return isinstance(value, int)
