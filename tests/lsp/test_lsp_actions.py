"""Every code action ``kinfk lsp`` offers, applied to the buffer, removes its finding and leaves no
``suppression-unused`` (nor ``suppression-invalid``); no comment is offered for a finding that
blocks loading or means the file was not checked; the "did you mean" fixes write the close match."""

from __future__ import annotations

import pathlib
from collections import Counter
from typing import Any

import pytest
import pytest_lsp
import xacro_package
from lsp_session import REPO, Buffers, apply, config, initialise
from lsprotocol import types
from pytest_lsp import LanguageClient

from kinfk.catalogue import RULES

CASES = sorted((REPO / "tests" / "check_cases").glob("*.urdf"))
XACRO = sorted(p for p in (REPO / "tests" / "xacro").rglob("*") if p.name.endswith((".xacro", ".urdf")))
HERE = pathlib.Path(__file__).resolve().parent / "cases"
SUPPRESSION = ("suppression-unused", "suppression-invalid")

pytestmark = pytest.mark.asyncio(loop_scope="module")


@pytest_lsp.fixture(config=config(), scope="module")
async def client(lsp_client: LanguageClient) -> Any:
    await initialise(lsp_client)
    yield
    await lsp_client.shutdown_session()


async def actions_for(client: LanguageClient, uri: str, d: types.Diagnostic) -> list[types.CodeAction]:
    params = types.CodeActionParams(
        text_document=types.TextDocumentIdentifier(uri=uri), range=d.range, context=types.CodeActionContext(diagnostics=[d])
    )
    found = await client.text_document_code_action_async(params)
    return [a for a in found or [] if isinstance(a, types.CodeAction)]


def edits(action: types.CodeAction, uri: str) -> list[types.TextEdit]:
    assert action.edit is not None and action.edit.changes is not None and list(action.edit.changes) == [uri]
    return list(action.edit.changes[uri])


@pytest.mark.parametrize("path", [*CASES, *sorted(HERE.glob("*.urdf")), *XACRO], ids=lambda p: p.name)
async def test_each_action_removes_its_finding(client: LanguageClient, path: pathlib.Path) -> None:
    await each_action_removes_its_finding(client, path)


@pytest.mark.parametrize("name", [xacro_package.TOP_FILE, xacro_package.PARTS_FILE])
async def test_each_action_in_a_xacro_package_removes_its_finding(
    client: LanguageClient, tmp_path: pathlib.Path, name: str
) -> None:
    """A macro's findings are fixed in its own file (parts.xacro); at its call (robot.urdf.xacro)
    nothing is offered: the fix belongs to the macro."""
    xacro_package.write(tmp_path)
    offered = await each_action_removes_its_finding(client, tmp_path / name)
    assert offered > 0 if name == xacro_package.PARTS_FILE else offered == 0


async def each_action_removes_its_finding(client: LanguageClient, path: pathlib.Path) -> int:
    """Apply each action of each diagnostic of ``path`` in turn; how many there were."""
    buffers = Buffers(client)
    count = 0
    original = path.read_text()
    uri, diagnostics = await buffers.open(path)
    before = Counter(d.code for d in diagnostics)
    for d in diagnostics:
        assert isinstance(d.code, str) and isinstance(d.data, dict)
        offered = await actions_for(client, uri, d)
        count += len(offered)
        silenced = [a for a in offered if a.title.startswith("Silence")]
        if d.data["blocking"] or RULES[d.code].unchecked or RULES[d.code].inline or RULES[d.code].always:
            assert silenced == [], (d.code, "no comment may silence it")
        for action in offered:
            after = await buffers.change(uri, apply(original, edits(action, uri)))
            now = Counter(a.code for a in after)
            assert now[d.code] < before[d.code], (action.title, d.code, [a.message for a in after])
            for code in SUPPRESSION:
                assert now[code] <= before[code], (action.title, [a.message for a in after if a.code == code])
            await buffers.change(uri, original)
    await buffers.close(uri)
    return count


async def test_the_comment_and_the_fixes_read_as_written(client: LanguageClient) -> None:
    buffers = Buffers(client)
    path = REPO / "tests" / "check_cases" / "attribute-unknown.urdf"
    uri, [d] = await buffers.open(path)
    offered = {a.title: edits(a, uri) for a in await actions_for(client, uri, d)}
    assert set(offered) == {"Replace with 'rpy'", "Silence attribute-unknown here (<!-- kinfk: ignore -->)"}
    fixed = apply(path.read_text(), offered["Replace with 'rpy'"])
    assert fixed == path.read_text().replace('rpY="0 0 1.57"', 'rpy="0 0 1.57"')
    silenced = apply(path.read_text(), offered["Silence attribute-unknown here (<!-- kinfk: ignore -->)"]).split("\n")
    assert silenced[6:8] == [
        "      <!-- kinfk: ignore[attribute-unknown] -->",
        '      <origin xyz="0 0 0.1" rpY="0 0 1.57"/> <!-- HERE -->',
    ]
    await buffers.close(uri)


@pytest.mark.parametrize(
    ("name", "wrong", "right"),
    [
        ("element-unknown.urdf", "<visaul><geometry>", "<visual><geometry>"),  # an element: in its start tag
        ("element-unknown.urdf", "</geometry></visaul>", "</geometry></visual>"),  # and its end tag
        ("mimic-undefined.urdf", '<mimic joint="elbw"/>', '<mimic joint="elbow"/>'),  # a joint named in a value
    ],
)
async def test_did_you_mean_writes_the_close_match(client: LanguageClient, name: str, wrong: str, right: str) -> None:
    buffers = Buffers(client)
    path = REPO / "tests" / "check_cases" / name
    uri, diagnostics = await buffers.open(path)
    [fix] = [a for d in diagnostics for a in await actions_for(client, uri, d) if a.title.startswith("Replace")]
    fixed = apply(path.read_text(), edits(fix, uri))
    assert wrong in path.read_text() and wrong not in fixed and right in fixed
    assert len(fixed) == len(path.read_text()) + (len(right) - len(wrong)) * (2 if name == "element-unknown.urdf" else 1)
    await buffers.close(uri)


async def test_a_misspelt_link_name_is_fixed(client: LanguageClient) -> None:
    buffers = Buffers(client)
    path = HERE / "link-misspelt.urdf"
    uri, diagnostics = await buffers.open(path)
    assert [d.code for d in diagnostics] == ["link-undefined"]
    [fix] = await actions_for(client, uri, diagnostics[0])  # blocking: a fix, no comment
    assert fix.title == "Replace with 'upper_arm'"
    assert apply(path.read_text(), edits(fix, uri)) == path.read_text().replace(
        '<child link="uper_arm"/>', '<child link="upper_arm"/>'
    )
    await buffers.close(uri)
