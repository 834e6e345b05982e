"""What one sandboxed xacro expansion may spend (:class:`Budget`), and the sizes it is charged by.

Memory is counted in bytes and charged before it is allocated, wherever kinfk can know the size
first: the text a join or a format would make, the nodes a file's text or a macro body's copy
would become, a yaml file's objects. A string costs one byte a character if it is ASCII and four
otherwise (:func:`text_bytes`): four is the most a character takes both in CPython's memory (its
widest strings hold four bytes a character) and in UTF-8, so the count bounds the memory the
values hold and the bytes they write. The expanded document is counted twice over: the memory of
its nodes, and the URDF text it will write (which a value shared by many nodes makes far larger
than its memory).
"""

from __future__ import annotations

import math
import time

MAX_INT_BITS = 10_000  # 3,000 decimal digits: far above any robot's arithmetic
MAX_ITEMS = 1_000_000  # characters of a value's text, items of a list (counted through nesting), length of a range
MAX_WIDTH = 1_000  # field width or precision in a format ('%8.3f', f'{x:>8}')
DEADLINE_S = 10.0  # one whole expansion
MAX_MACRO_CALLS = 10_000  # the largest of 134 real descriptions makes 145; xacro slows down quadratically
MAX_ELEMENTS = 1_000_000
MAX_BYTES = 256 * 1024 * 1024  # the memory one expansion may build: values, text, document nodes
ITEM_BYTES = 8  # what one item of a list costs against the budget, in bytes (one pointer)
# What xml.dom.minidom holds for a node and for an attribute, with room to spare (CPython 3.11,
# tracemalloc: 230-360 bytes for an element, 120 for a text or comment node, 540 for an attribute).
NODE_BYTES = 400
ATTRIBUTE_BYTES = 600
# PyYAML builds a node graph and then the objects: a flow list of one-character items ('[0,0,...]',
# the densest) holds 313-353 bytes for each byte of the file at its peak.
YAML_BYTES_PER_BYTE = 400
_FLOAT_CHARS = 24  # the longest repr of a float: '-2.2250738585072014e-308'
_OTHER_CHARS = 200  # the repr of a function, namespace or other object ('<built-in function len>')


class Refused(BaseException):
    """A construct or a bound that the sandbox refuses (``file``, ``line``: where, when known better
    than xacro's file stack; ``code``: the finding's rule). A BaseException, not an Exception, so
    that none of xacro's ``except Exception`` handlers (which re-word and sometimes skip errors: an
    ``optional`` include that fails) can swallow it; :func:`kinfk.urdf.xacro.files.expand` catches it."""

    def __init__(self, message: str, file: str | None = None, line: int = 0, code: str = "xacro-error") -> None:
        super().__init__(message)
        self.file, self.line, self.code = file, line, code


class Budget:
    """What one expansion may still spend: time, bytes of memory, bytes of output, macro calls, elements."""

    def __init__(
        self,
        total_bytes: int,
        seconds: float = DEADLINE_S,
        deadline: float | None = None,
        output_bytes: int | None = None,
    ) -> None:
        """A budget that starts now.

        Args:
            total_bytes: bytes of memory (text, values, document nodes) the expansion may build.
            seconds: how long the expansion may run, from now.
            deadline: an absolute :func:`time.monotonic` time to stop at instead of ``seconds``
                (a whole run's budget shared by its files: ``kinfk check DIR``).
            output_bytes: bytes of URDF text the expanded document may write (None: no bound).
        """
        self.total_bytes, self.output_bytes = total_bytes, output_bytes
        self.shared = deadline is not None
        self.deadline = time.monotonic() + seconds if deadline is None else deadline
        self.seconds = seconds if deadline is None else max(0.0, deadline - time.monotonic())
        self.left = total_bytes
        self.written = 0
        self.macro_calls = self.elements = 0

    def tick(self) -> None:
        if time.monotonic() > self.deadline:
            if self.shared:
                raise Refused(f"the run's time budget ran out while expanding (it had {self.seconds:.3g} s left)")
            raise Refused(f"expansion took longer than {self.seconds:g} s")

    def spend(self, nbytes: int) -> None:
        """Charge ``nbytes`` of memory, before it is allocated; :class:`Refused` once over the budget."""
        self.left -= nbytes
        if self.left < 0:
            raise Refused(f"expansion would hold more than {self.total_bytes} bytes of text, values and elements")

    def output(self, nbytes: int) -> None:
        """Charge ``nbytes`` of the expanded document's text; :class:`Refused` once over the file limit."""
        self.written += nbytes
        if self.output_bytes is not None and self.written > self.output_bytes:
            raise Refused(f"the expanded URDF would be more than {self.output_bytes} bytes of text (kinfk's file limit)")

    def macro_call(self) -> None:
        self.macro_calls += 1
        if self.macro_calls > MAX_MACRO_CALLS:
            raise Refused(f"more than {MAX_MACRO_CALLS} macro calls")
        self.tick()

    def element(self) -> None:
        self.elements += 1
        if self.elements > MAX_ELEMENTS:
            raise Refused(f"more than {MAX_ELEMENTS} elements expanded")
        self.tick()


def text_bytes(text: str | bytes) -> int:
    """What ``text`` costs: a byte a character if ASCII (``str.isascii`` is O(1) in CPython), else
    four, the most a character takes in memory or in UTF-8."""
    return len(text) if text.isascii() else 4 * len(text)


def joined_text(parts: list[str], budget: Budget) -> int:
    """Refuse, before they are joined, ``parts`` whose text would be over ``MAX_ITEMS`` characters;
    else charge the joined text to ``budget``'s memory. Returns the bytes charged."""
    chars = sum(len(part) for part in parts)
    if chars > MAX_ITEMS:
        raise Refused(f"text of more than {MAX_ITEMS} characters")
    size = chars if all(part.isascii() for part in parts) else 4 * chars
    budget.spend(size)
    return size


def escaped_bytes(text: str) -> int:
    """An upper bound on the bytes ``text`` takes in XML output (``&`` becomes ``&amp;``, ...)."""
    return text_bytes(text) + 5 * sum(text.count(c) for c in '&<>"')


def size_of(value: object, limit: int = MAX_ITEMS) -> int:
    """Items in ``value`` counted through nested containers (so ``[[0]*1000]*1000`` is a million,
    though it holds two lists), characters of strings; stops counting past ``limit``."""
    total, stack = 0, [value]
    while stack and total <= limit:
        item = stack.pop()
        if isinstance(item, str | bytes | range):
            total += len(item)
        elif isinstance(item, dict):
            total += 1 + len(item)
            stack.extend(dict.keys(item))
            stack.extend(dict.values(item))
        elif isinstance(item, list | tuple | set | frozenset):
            total += 1 + len(item)
            stack.extend(list.__iter__(item) if isinstance(item, list) else item)
        else:
            total += 1
    return total


def text_size(value: object, limit: int = MAX_ITEMS, quoted: bool = False) -> int:
    """An upper bound on ``len(str(value))`` (``len(repr(value))`` with ``quoted``), found without
    making the text: ``str([2**4999] * 400_000)`` would be 600 million characters of twelve bytes
    of list. Items count through nesting, a string inside a container (or quoted) as its repr;
    xacro's symbol tables (dicts with a ``parent``) count their parents too, as their ``str`` does.
    Stops counting past ``limit``."""
    total, stack = 0, [(value, quoted)]
    while stack and total <= limit:
        item, inner = stack.pop()
        if isinstance(item, str):
            total += _repr_chars(item) if inner else len(item)
        elif isinstance(item, bytes | bytearray):
            total += 4 * len(item) + 3  # b'\x00...'
        elif isinstance(item, bool) or item is None:
            total += 5
        elif isinstance(item, int):
            total += int(item.bit_length() * math.log10(2)) + 2  # digits and a sign
        elif isinstance(item, float):
            total += _FLOAT_CHARS
        elif isinstance(item, complex):
            total += 2 * _FLOAT_CHARS + 4
        elif isinstance(item, dict):
            total += 2 + 4 * len(item)  # {k: v, ...}
            stack.extend((k, True) for k in dict.keys(item))
            stack.extend((v, True) for v in dict.values(item))
            parent = getattr(item, "__dict__", {}).get("parent")  # xacro.Table.__str__ prints its parents too
            if isinstance(parent, dict):
                total += 12
                stack.append((parent, True))
        elif isinstance(item, list | tuple | set | frozenset):
            total += 12 + 2 * len(item)  # brackets, separators; 'frozenset({...})'
            stack.extend((v, True) for v in (list.__iter__(item) if isinstance(item, list) else item))
        elif isinstance(item, range):
            total += 3 * 24 + 11  # range(start, stop, step) of 64-bit ints
        else:
            total += _OTHER_CHARS
    return total


def _repr_chars(text: str) -> int:
    """An upper bound on ``len(repr(text))``: printable characters stay (quotes and backslashes
    get a backslash); a character that is not printable becomes an escape of up to ten."""
    if text.isprintable():
        return len(text) + 2 + text.count("\\") + text.count("'")
    return 10 * len(text) + 2
