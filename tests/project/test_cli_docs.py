"""docs/cli.md stays true: every ``$`` line of its console blocks runs (in a shell, from the
repository's root) and prints what is shown under it, and every option it names exists (as every
option the README and the pages moved out of it name does)."""

from __future__ import annotations

import functools
import re
import shlex
import subprocess
import sys

import pytest

from conftest import REPO, run_cli

DOC = (REPO / "docs" / "cli.md").read_text()


def commands() -> list[tuple[str, list[str]]]:
    """(command line, the lines shown under it) of every console block."""
    found = []
    for block in re.findall(r"```console\n(.*?)```", DOC, re.S):
        for chunk in re.split(r"^\$ ", block, flags=re.M)[1:]:
            command, *shown = chunk.rstrip("\n").split("\n")
            found.append((command, shown))
    return found


def test_the_doc_has_examples() -> None:
    assert len(commands()) >= 5


@pytest.mark.parametrize(("command", "shown"), commands(), ids=[c for c, _ in commands()])
def test_every_example_runs_and_prints_what_is_shown(command: str, shown: list[str]) -> None:
    kinfk = f"{shlex.quote(sys.executable)} -m kinfk"
    line = re.sub(r"(^|\| )kinfk ", lambda m: f"{m.group(1)}{kinfk} ", command)
    result = subprocess.run(["bash", "-c", f"set -o pipefail; {line}"], capture_output=True, text=True, cwd=REPO, timeout=60)
    assert result.returncode == 0, (command, result.stderr)
    assert result.stdout.splitlines() == shown, command


# The README and the pages moved out of it name only kinfk's options (check.md also names git's
# and pre-commit's, performance.md and validators.md the scripts'; python.md none).
PAGES = [
    "docs/cli.md",
    "README.md",
    *(f"docs/{name}.md" for name in ("viewer", "datasets", "interop", "loading", "safety", "jacobian")),
]
COMMANDS = ("pose", "jacobian", "view", "tree", "chain", "check", "export", "expand", "info", "robots", "ik")


@functools.cache
def helps() -> str:
    """Every subcommand's --help, and kinfk's own."""
    return " ".join(run_cli(*command, "--help").stdout for command in [[], *([c] for c in COMMANDS)])


@pytest.mark.parametrize("page", PAGES)
def test_every_option_named_exists(page: str) -> None:
    named = set(re.findall(r"(?<![\w-])--[a-z][a-z-]+", (REPO / page).read_text()))
    assert named and not sorted(n for n in named if n not in helps())
