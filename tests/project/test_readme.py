"""The README and the docs pages it links must not drift: its set-up commands, CI script, tour
and snippets, and the examples moved from it to docs/ (the Jacobian, datasets, interop), stay
true; the README stays a tour, and every page is one click from it."""

from __future__ import annotations

import re
import shlex
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import kinfk

from conftest import REPO

README = (REPO / "README.md").read_text()
DOCS = REPO / "docs"
TOUR_LINES = 250  # issue 24: a tour a person reads in five minutes; reference goes to docs/


def page(name: str) -> str:
    return (REPO / name).read_text()


def _setup_lines() -> list[str]:
    block = re.search(r"```sh\n(.*?)```", README, re.S)
    assert block is not None and README.index("```sh") < README.index("## "), "set-up commands come first"
    return [line for line in block.group(1).splitlines() if line.strip()]


def test_first_lines_are_the_two_setup_commands() -> None:
    install_and_run, install_and_test = _setup_lines()
    assert "pip install -e ." in install_and_run and "kinfk pose robots/" in install_and_run
    assert "pip install -e '.[test]'" in install_and_test and install_and_test.endswith("python -m pytest")


def test_ci_runs_exactly_the_test_command() -> None:
    ci = (REPO / ".ci" / "run").read_text().splitlines()
    assert _setup_lines()[1] in ci


def test_first_command_runs() -> None:
    command = _setup_lines()[0].split("&& kinfk ", 1)[1]
    result = subprocess.run(
        [sys.executable, "-m", "kinfk", *shlex.split(command)], capture_output=True, text=True, cwd=REPO, timeout=60
    )
    assert result.returncode == 0, result.stderr
    assert "tool0" in result.stdout


@pytest.mark.parametrize(
    ("name", "section", "least"),
    [
        ("README.md", "## Tour", 3),
        ("docs/jacobian.md", "# Velocity kinematics", 1),
        ("docs/datasets.md", "## CSV and .npy batches", 2),
    ],
)
def test_console_commands_run_and_show_what_they_print(name: str, section: str, least: int) -> None:
    """The first console block after SECTION: every command exits 0 and prints the lines shown
    under it (a command shown without output only has to succeed)."""
    tour = page(name).split(section, 1)[1].split("```console", 1)[1].split("```", 1)[0]
    commands = [(line[2:].split("  #")[0], i) for i, line in enumerate(tour.splitlines()) if line.startswith("$ ")]
    assert len(commands) >= least
    lines = tour.splitlines()
    for command, at in commands:
        args = [
            a
            for arg in shlex.split(command)
            for a in (sorted(str(p.relative_to(REPO)) for p in REPO.glob(arg)) if "*" in arg else [arg])
        ]
        assert args[0] == "kinfk"
        result = subprocess.run([sys.executable, "-m", "kinfk", *args[1:]], capture_output=True, text=True, cwd=REPO, timeout=60)
        assert result.returncode == 0, (command, result.stderr)
        shown = []
        for line in lines[at + 1 :]:
            if line.startswith("$ "):
                break
            shown.append(line)
        if shown:
            assert result.stdout.splitlines() == shown, command


@pytest.mark.parametrize("name", ["README.md", "docs/python.md", "docs/ik.md"])
def test_python_snippet_runs(name: str) -> None:
    snippet = page(name).split("```python\n", 1)[1].split("```", 1)[0]
    result = subprocess.run([sys.executable, "-c", snippet], capture_output=True, text=True, cwd=REPO, timeout=60)
    assert result.returncode == 0, result.stderr


def test_every_robot_named_in_readme_exists() -> None:
    for name in re.findall(r"(?<![\w/-])robots/([\w-]+\.urdf)", README + "".join(p.read_text() for p in DOCS.glob("*.md"))):
        assert (REPO / "robots" / name).is_file(), name


def test_the_readme_stays_a_tour() -> None:
    assert len(README.splitlines()) <= TOUR_LINES


def test_every_docs_page_is_one_click_from_the_readme() -> None:
    linked = set(re.findall(r"\]\(docs/([\w-]+\.md)[)#]", README))
    assert linked == {p.name for p in DOCS.glob("*.md")}


def _anchor(heading: str) -> str:
    """GitHub's id for a heading: lower case, punctuation but - and _ dropped, spaces to -."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


@pytest.mark.parametrize("name", ["README.md", *sorted(f"docs/{p.name}" for p in DOCS.glob("*.md"))])
def test_every_relative_link_leads_somewhere(name: str) -> None:
    """A link to a file names one that exists; a #fragment names a heading of that page."""
    here = REPO / name
    for target in re.findall(r"\]\(([^)\s]+)\)", page(name)):
        if re.match(r"[a-z]+:", target):
            continue
        path, _, fragment = target.partition("#")
        file = (here.parent / path).resolve() if path else here
        assert file.exists(), (name, target)
        if fragment:
            headings = re.findall(r"^#+ (.+)$", file.read_text(), re.M)
            assert fragment in {_anchor(h) for h in headings}, (name, target)


def test_the_datasets_page_runs_as_written(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Its Python writes a dataset, its commands pose it (one process, then --dask local), its
    Dask snippet reads it back: every block as printed, in order, in a fresh folder. The Dask
    snippet is saved as a script and run as one (``python script.py``, as a user would): Dask's
    workers are processes that import it again (issue 25 item 5: without its ``__main__`` guard,
    "Nanny failed to start")."""
    blocks = re.findall(r"```(python|sh)\n(.*?)```", page("docs/datasets.md"), re.S)
    assert [kind for kind, _ in blocks] == ["python", "sh", "python"]
    (tmp_path / "robots").symlink_to(REPO / "robots")
    monkeypatch.chdir(tmp_path)
    exec(compile(blocks[0][1], "docs/datasets.md", "exec"), {})
    for line in blocks[1][1].strip().splitlines():
        args = shlex.split(line)
        assert args[0] == "kinfk"
        done = subprocess.run([sys.executable, "-m", "kinfk", *args[1:]], capture_output=True, text=True, timeout=120)
        assert done.returncode == 0, (line, done.stderr)
    (tmp_path / "dask_poses.py").write_text(blocks[2][1])
    script = subprocess.run([sys.executable, "dask_poses.py"], capture_output=True, text=True, timeout=300)
    assert script.returncode == 0, script.stderr[-2000:]
    import pyarrow.parquet as pq

    written = sorted(p.name for p in (tmp_path / "poses").iterdir())
    assert written == [f"part-{k}.parquet" for k in range(4)]
    x = np.concatenate([pq.read_table(tmp_path / "poses" / name).column("tool0.x").to_numpy() for name in written])
    assert script.stdout == f"{len(x)} rows, tool0.x from {x.min():.3f} to {x.max():.3f} m\n"  # what the CLI wrote


def test_the_interop_page_runs_as_written(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Its Python (yourdfpy in, a GLB out) and its commands (export, a trajectory, expand), as
    printed, in a fresh folder; what they write is read back."""
    blocks = re.findall(r"```(python|sh)\n(.*?)```", page("docs/interop.md"), re.S)
    assert [kind for kind, _ in blocks] == ["python", "sh"]
    for folder in ("robots", "tests"):
        (tmp_path / folder).symlink_to(REPO / folder)
    monkeypatch.chdir(tmp_path)
    exec(compile(blocks[0][1], "docs/interop.md", "exec"), {})
    for line in blocks[1][1].strip().splitlines():
        args = shlex.split(line.split("  #")[0])
        assert args[0] == "kinfk"
        done = subprocess.run([sys.executable, "-m", "kinfk", *args[1:]], capture_output=True, text=True, timeout=120)
        assert done.returncode == 0 and "warning" not in done.stderr, (line, done.stderr)  # every mesh drawn
    import pinocchio as pin
    import trimesh

    assert len(trimesh.load(tmp_path / "posed.glb").geometry) > 0
    frames = sorted(p.name for p in (tmp_path / "frames").iterdir())
    rows = len((REPO / "robots" / "ur5_configs.csv").read_text().strip().splitlines()) - 1
    assert frames == [f"ur5_{k:04d}.glb" for k in range(rows)]
    model = pin.buildModelFromUrdf(str(tmp_path / "arm.urdf"))  # a plain file pinocchio reads
    assert model.nq == len(kinfk.load(tmp_path / "arm.urdf").joint_names)
