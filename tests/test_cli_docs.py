"""docs/cli.md stays true: every ``$`` line of its console blocks runs (in a shell, from the
repository's root) and prints what is shown under it, and every option it names exists."""

from __future__ import annotations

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


def test_every_option_named_exists() -> None:
    helps = " ".join(
        run_cli(command, "--help").stdout
        for command in ("pose", "jacobian", "view", "tree", "chain", "check", "export", "expand")
    )
    named = set(re.findall(r"(?<![\w-])--[a-z][a-z-]+", DOC))
    assert named and not sorted(n for n in named if n not in helps)
