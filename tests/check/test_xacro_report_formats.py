"""``kinfk check``'s four formats on a xacro package (issue 26 item 1): a defect inside a macro of an
included file, called twice, is reported at the included file's own line with both calls, in text,
JSON (with its expanded line), GitHub annotations and SARIF (calls as related locations); the
macro file's suppression comment applies in each. Lines are found in the text written here."""

from __future__ import annotations

import json
import pathlib

import pytest
from xacro_package import PARTS, PARTS_FILE, TOP, TOP_FILE, line_of, write

from kinfk.cli import main

TYPO = line_of(PARTS, "TYPO")
CALLS = (line_of(TOP, "CALL1"), line_of(TOP, "CALL2"))


@pytest.fixture
def package(tmp_path: pathlib.Path, monkeypatch: pytest.MonkeyPatch) -> str:
    write(tmp_path)
    monkeypatch.chdir(tmp_path)
    return TOP_FILE


def run(capsys: pytest.CaptureFixture[str], *args: str) -> str:
    main(["check", *args])
    return capsys.readouterr().out


def test_text(package: str, capsys: pytest.CaptureFixture[str]) -> None:
    out = run(capsys, package).splitlines()
    (typo,) = [row for row in out if "joint-attribute-unknown" in row]
    assert typo.startswith(f"{PARTS_FILE}:{TYPO}: error joint-attribute-unknown joint 'j")
    assert typo.endswith(
        f"did you mean 'rpy'? (xacro:seg at {TOP_FILE}:{CALLS[0]}, n=1, parent=l0; xacro:seg at {TOP_FILE}:{CALLS[1]}, n=2, parent=l1)"
    )
    assert "#expanded" not in "\n".join(out) and "mass-not-positive" not in "\n".join(out)
    assert "mass-not-positive" in run(capsys, "--no-inline", package)


def test_json(package: str, capsys: pytest.CaptureFixture[str]) -> None:
    found = json.loads(run(capsys, "--format", "json", package))
    (typo,) = [f for f in found if f["code"] == "joint-attribute-unknown"]
    assert (typo["file"], typo["line"], typo["more_calls"]) == (PARTS_FILE, TYPO, 0)
    assert typo["calls"] == [
        [{"macro": "seg", "file": TOP_FILE, "line": CALLS[0], "args": "n=1, parent=l0"}],
        [{"macro": "seg", "file": TOP_FILE, "line": CALLS[1], "args": "n=2, parent=l1"}],
    ]
    main(["expand", package])
    expanded = capsys.readouterr().out.splitlines()
    assert 'rpY="0 0 0"' in expanded[typo["expanded_line"] - 1]
    assert "mass-not-positive" not in [f["code"] for f in found]


def test_github(package: str, capsys: pytest.CaptureFixture[str]) -> None:
    out = run(capsys, "--format", "github", package).splitlines()
    (typo,) = [row for row in out if "joint-attribute-unknown" in row]
    assert typo.startswith(f"::error file={PARTS_FILE},line={TYPO},title=joint-attribute-unknown::joint 'j")
    assert typo.endswith(
        f"(xacro:seg at {TOP_FILE}:{CALLS[0]}, n=1, parent=l0; xacro:seg at {TOP_FILE}:{CALLS[1]}, n=2, parent=l1)"
    )
    assert all("mass-not-positive" not in row for row in out)


def test_sarif(package: str, capsys: pytest.CaptureFixture[str]) -> None:
    log = json.loads(run(capsys, "--format", "sarif", package))
    results = log["runs"][0]["results"]
    (typo,) = [r for r in results if r["ruleId"] == "joint-attribute-unknown"]
    physical = typo["locations"][0]["physicalLocation"]
    assert physical == {"artifactLocation": {"uri": PARTS_FILE}, "region": {"startLine": TYPO}}
    related = [
        (r["physicalLocation"]["artifactLocation"]["uri"], r["physicalLocation"]["region"]["startLine"])
        for r in typo["relatedLocations"]
    ]
    assert related == [(TOP_FILE, CALLS[0]), (TOP_FILE, CALLS[1])]
    assert typo["properties"]["expandedLine"] > 0
    assert "mass-not-positive" not in [r["ruleId"] for r in results]


def test_docs_show_what_check_prints(package: str, capsys: pytest.CaptureFixture[str]) -> None:
    """docs/check.md's and the README's xacro example is this package's first finding, as printed."""
    printed = run(capsys, package).splitlines()[0]
    for name in ("docs/check.md", "README.md"):
        page = (pathlib.Path(__file__).parents[2] / name).read_text()
        shown = page.split(f"$ kinfk check {package}\n", 1)[1].split("\n", 1)[0]
        assert shown == printed, name
