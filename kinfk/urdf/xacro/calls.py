"""The functions a sandboxed xacro expression may call (see :mod:`kinfk.urdf.xacro.eval`): math and a
few builtins, the ones whose plain versions could run for hours or allocate without bound
replaced by bounded versions that charge the expansion's :class:`~kinfk.urdf.xacro.budget.Budget`."""

from __future__ import annotations

import ast
import math
import operator
from collections.abc import Callable, Iterable, Iterator, Mapping
from typing import Any, cast

from .budget import MAX_INT_BITS, MAX_ITEMS, MAX_WIDTH, Budget, Refused
from .eval import precheck


# --- the functions an expression may call ---------------------------------------------------------
def bounded(evaluator_check: Callable[[object], object], budget: Budget) -> dict[str, object]:
    """The functions whose plain versions could run for hours (``round(5, -10**9)``, ``sum`` of lists,
    ``math.factorial(10**7)``, ``range(10**12)``) or call back without a deadline (``map``)."""

    def range_(*args: int) -> range:
        result = range(*args)
        try:
            length = len(result)
        except OverflowError:
            length = MAX_ITEMS + 1
        if length > MAX_ITEMS:
            raise Refused(f"range of more than {MAX_ITEMS} items")
        return result

    def round_(number: Any, ndigits: int | None = None) -> Any:
        if ndigits is not None and abs(ndigits) > MAX_WIDTH:
            raise Refused(f"round() to more than {MAX_WIDTH} digits")
        return round(number, ndigits)

    def fold(values: Iterable[Any], start: Any, op: Callable[[Any, Any], Any], ast_op: type) -> Any:
        total = start
        for value in values:
            budget.tick()
            precheck(ast_op, total, value)
            total = evaluator_check(op(total, value))
        return total

    def sum_(values: Iterable[Any], start: Any = 0) -> Any:
        return fold(values, start, operator.add, ast.Add)

    def prod(values: Iterable[Any], *, start: Any = 1) -> Any:
        return fold(values, start, operator.mul, ast.Mult)

    def map_(function: Callable[..., Any], *iterables: Iterable[Any]) -> Iterator[Any]:
        for args in zip(*iterables, strict=False):
            budget.tick()
            yield evaluator_check(function(*args))

    def filter_(function: Callable[[Any], Any] | None, iterable: Iterable[Any]) -> Iterator[Any]:
        for item in iterable:
            budget.tick()
            if (function or bool)(item):
                yield item

    def factorial(n: int) -> int:
        if n > 1 and n * n.bit_length() > MAX_INT_BITS:
            raise Refused(f"factorial over {MAX_INT_BITS} bits")
        return math.factorial(n)

    def comb(n: int, k: int) -> int:
        if n > MAX_INT_BITS:
            raise Refused(f"comb() over {MAX_INT_BITS} bits")
        return math.comb(n, k)

    def perm(n: int, k: int | None = None) -> int:
        if n > 1 and (n if k is None else k) * n.bit_length() > MAX_INT_BITS:
            raise Refused(f"perm() over {MAX_INT_BITS} bits")
        return math.perm(n, k)

    def lcm(*integers: int) -> int:
        return cast(int, fold(integers, 1, math.lcm, ast.Mult))

    return {"range": range_, "round": round_, "sum": sum_, "map": map_, "filter": filter_, "prod": prod,
            "factorial": factorial, "comb": comb, "perm": perm, "lcm": lcm}  # fmt: skip


PYTHON_NAMES = ("list", "dict", "map", "len", "str", "float", "int", "bool", "True", "False", "min", "max", "round", "abs",
                "all", "any", "complex", "divmod", "enumerate", "filter", "frozenset", "hash", "isinstance", "issubclass",
                "ord", "repr", "reversed", "slice", "set", "sum", "tuple", "zip", "sorted", "range")  # fmt: skip
REFUSED_PYTHON = {name: "it reaches every object of the process" for name in ("type", "vars")}


def python_functions(safe: Mapping[str, object]) -> dict[str, object]:
    """``python.NAME``: the builtins xacro exposes, each replaced by its bounded version in ``safe``."""
    import builtins

    return {name: safe.get(name, getattr(builtins, name)) for name in PYTHON_NAMES}


def math_functions(safe: Mapping[str, object]) -> dict[str, object]:
    """``math.NAME``: the math module, with the bounded versions in ``safe``."""
    return {name: safe.get(name, value) for name, value in vars(math).items() if not name.startswith("_")}
