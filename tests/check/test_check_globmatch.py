"""The one glob matcher behind ``per-file-ignores`` and ``.gitignore`` (:mod:`kinfk.check.globmatch`).

Its answers are compared with Python's regular expressions on random short rows of tokens and
paths (where backtracking costs nothing), through the core and through each syntax layer, and its
time is measured in a real process under a CPU cap on the patterns that make a backtracking matcher
run for minutes.
"""

from __future__ import annotations

import random
import re
import subprocess
import sys
import textwrap
from collections.abc import Callable

import pytest

from kinfk.check.gitpattern import parse
from kinfk.check.globmatch import Matcher, Token, Wild
from kinfk.check.pathglob import Glob

from conftest import REPO, SEED

CLASSES = [frozenset("a"), frozenset("ab/"), frozenset("b."), frozenset()]
ATOMS: list[Token] = ["a", "b", "/", ".", Wild.ONE, Wild.STAR, Wild.DOUBLE_STAR, Wild.FOLDERS, *CLASSES]
RUN_REGEX = {Wild.ONE: "[^/]", Wild.STAR: "[^/]*", Wild.DOUBLE_STAR: ".*", Wild.FOLDERS: "(?:.*/)?"}


def regex(tokens: list[Token], below: bool) -> re.Pattern[str]:
    """What the row means, written as a (backtracking) regular expression."""
    parts = []
    for token in tokens:
        if isinstance(token, str):
            parts.append(re.escape(token))
        elif isinstance(token, Wild):
            parts.append(RUN_REGEX[token])
        else:
            parts.append("[" + "".join(map(re.escape, sorted(token))) + "]" if token else "(?!)")
    return re.compile("".join(parts) + ("(?:/.*)?" if below else ""), re.DOTALL)


def paths(r: random.Random, count: int, alphabet: str = "ab/.") -> list[str]:
    return ["".join(r.choices(alphabet, k=r.randint(0, 9))) for _ in range(count)]


def any_row(r: random.Random) -> list[Token]:
    return r.choices(ATOMS, k=r.randint(0, 7))


def stars_and_pieces(r: random.Random) -> list[Token]:
    """``*a*ab*`` and the like, which the matcher tells by searching for the pieces."""
    row: list[Token] = [Wild.STAR]
    for piece in r.choices(["a", "b", "ab", "ba", "aab"], k=r.randint(1, 4)):
        row += [*piece, Wild.STAR]
    return row


@pytest.mark.parametrize("below", [False, True])
@pytest.mark.parametrize("rows", [any_row, stars_and_pieces])
def test_the_core_agrees_with_a_regular_expression(below: bool, rows: Callable[[random.Random], list[Token]]) -> None:
    r = random.Random(SEED)
    differ, matched = [], 0
    for _ in range(3000):
        tokens = rows(r)
        expected, matcher = regex(tokens, below), Matcher(tokens, below)
        for path in paths(r, 20, "ab/." if rows is any_row else "aab"):
            found = matcher.match(path)
            matched += found
            if found != bool(expected.fullmatch(path)):
                differ.append((tokens, path, found))
    assert not differ, differ[:5]
    assert 2_000 < matched < 50_000  # both answers are common: the comparison can tell


def glob_regex(glob: str) -> re.Pattern[str]:
    """per-file-ignores' documented meaning, as a regular expression (no ranges, no stripping)."""
    out, i = "", 0
    while i < len(glob):
        if glob.startswith("**/", i):
            out, i = out + "(?:.*/)?", i + 3
        elif glob.startswith("**", i):
            out, i = out + ".*", i + 2
        elif glob[i] in "*?":
            out, i = out + ("[^/]*" if glob[i] == "*" else "[^/]"), i + 1
        elif glob[i] == "[" and (end := glob.find("]", i + 2)) > 0 and glob[i + 1 : end] != "!":
            inner = glob[i + 1 : end]
            negated = inner.startswith("!")
            members = "".join(map(re.escape, inner[negated:]))
            out, i = out + f"[{'^' if negated else ''}{members}]", end + 1
        else:
            out, i = out + re.escape(glob[i]), i + 1
    return re.compile(out + "(?:/.*)?", re.DOTALL)


def test_per_file_ignores_globs_agree_with_a_regular_expression() -> None:
    r = random.Random(SEED + 1)
    atoms = ["a", "b", "/", ".", "*", "**", "**/", "?", "[ab]", "[!a]", "[/]", "[!b]", "]", "[", "!"]  # ranges: test_glob
    differ, matched = [], 0
    for _ in range(3000):
        glob = "".join(r.choices(atoms, k=r.randint(1, 7)))
        if glob != glob.strip("/") or glob.startswith("./"):
            continue  # Glob strips those first; the regex above does not
        compiled, expected = Glob(glob), glob_regex(glob)
        for path in paths(r, 20):
            found = compiled.fullmatch(path)
            matched += found
            if found != bool(expected.fullmatch(path)):
                differ.append((glob, path, found))
    assert not differ, differ[:5]
    assert matched > 2_000


def test_gitignore_lines_agree_with_a_regular_expression() -> None:
    """Anchored lines of plain segments and whole-segment ``**`` against paths below ``base``."""
    r = random.Random(SEED + 2)
    segments = {"a": "a", "b?": "b[^/]", "*a": "[^/]*a", "[ab]*": "[ab][^/]*", "[!a]": "[^/a]", "*": "[^/]*"}
    differ, matched = [], 0
    for _ in range(2000):
        parts = r.choices([*segments, "**"], k=r.randint(2, 4))
        expected = "/".join(segments.get(p, "\0") for p in parts)
        # '**/' may take no folder, a trailing '/**' at least one name
        expected = re.sub("(?:^|(?<=/))\0/", "(?:.*/)?", expected).replace("/\0", "/.+").replace("\0", ".+")
        pattern = parse("/".join(parts).encode(), ("base",))
        assert pattern is not None
        for path in paths(r, 20):
            names = tuple(n for n in path.split("/") if n)
            if not names:
                continue  # the walk asks about an entry below base, never about base
            found = pattern.matches(("base", *names), False)
            matched += found
            if found != bool(re.fullmatch(expected, "/".join(names), re.DOTALL)):
                differ.append(("/".join(parts), names, found))
    assert not differ, differ[:5]
    assert matched > 1_000


def test_patterns_that_backtrack_finish_in_a_real_process() -> None:
    """Each of these, as a regular expression, backtracks for minutes to hours on its path (a
    255-character glob on a 10 kB path; git patterns on 255-byte names and a 32-folder path);
    all together run here in a process that may spend at most 30 s of CPU."""
    script = textwrap.dedent(
        """
        import resource
        resource.setrlimit(resource.RLIMIT_CPU, (30, 30))
        from kinfk.check.gitpattern import parse
        from kinfk.check.pathglob import Glob
        long = "a" * 10_000
        found = [
            Glob("*a" * 127 + "b").fullmatch(long),
            Glob("*a" * 127 + "*").fullmatch(long),
            Glob("**/" * 50 + "*[ab]" * 20 + "?c").fullmatch("ab/" * 3_333),
            Glob("**a" * 85).fullmatch(long + "/b"),
        ]
        name, deep = "a" * 255, ("a" * 255,) * 30 + ("a" * 254 + "c", "x")
        for line, path in [
            ("*a" * 30 + "*b", (name,)),
            ("*a" * 30 + "*", (name,)),
            ("*" + "?" * 60 + "c*", (name,)),
            ("**/" + "*[ab]" * 20 + "*c/**/x", deep),
            ("**/" + "*[ab]" * 20 + "*b/**/x", deep),
        ]:
            found.append(parse(line.encode(), ()).matches(path, False))
        print(found)
        """
    )
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120, cwd=REPO)
    assert (result.returncode, result.stderr) == (0, "")
    assert result.stdout.strip() == str([False, True, False, True, False, True, False, True, False])
