"""``kinfk lsp``'s hover and go to definition, its time budget (a buffer past it is a
``check-budget`` diagnostic, and the server answers meanwhile) and its one-line error without pygls.

Hover values are hand-derived in tests/lsp/cases/chain.urdf's comment."""

from __future__ import annotations

import asyncio
import pathlib
import subprocess
import sys
from typing import Any
from xml.etree import ElementTree

import pytest
import pytest_lsp
from lsp_session import HANG_S, REPO, Buffers, check_json, config, initialise
from lsprotocol import types
from pytest_lsp import LanguageClient

from kinfk.urdf.safexml import MAX_FILE_BYTES

HERE = pathlib.Path(__file__).resolve().parent / "cases"
CHAIN = HERE / "chain.urdf"
ARM = REPO / "tests" / "xacro" / "kinfk_arm_description" / "urdf" / "arm.urdf.xacro"
BUDGET_S = 1.0  # the server's --time-budget: far below the big buffer's check, far above a small file's

pytestmark = pytest.mark.asyncio(loop_scope="module")


@pytest_lsp.fixture(config=config("--time-budget", str(BUDGET_S)), scope="module")
async def client(lsp_client: LanguageClient) -> Any:
    await initialise(lsp_client)
    yield
    await lsp_client.shutdown_session()


def position(path: pathlib.Path, needle: str, into: int = 1) -> types.Position:
    """The position ``into`` characters inside the first ``needle`` of the file."""
    for number, line in enumerate(path.read_text().split("\n")):
        if needle in line:
            return types.Position(line=number, character=line.index(needle) + into)
    raise AssertionError(f"{needle} not in {path}")


def line_of(path: pathlib.Path, needle: str) -> int:
    return position(path, needle).line


async def hover(client: LanguageClient, path: pathlib.Path, needle: str) -> str:
    params = types.HoverParams(text_document=types.TextDocumentIdentifier(uri=path.as_uri()), position=position(path, needle))
    found = await client.text_document_hover_async(params)
    assert found is not None and isinstance(found.contents, types.MarkupContent), needle
    return found.contents.value


async def test_hover_on_a_joint_gives_its_kinematics(client: LanguageClient) -> None:
    buffers = Buffers(client)
    uri, _ = await buffers.open(CHAIN)
    j1 = await hover(client, CHAIN, '<joint name="j1"')
    assert j1.split("\n") == [
        "**joint** `j1` (revolute): `base` → `l1`",
        "- origin C_i: xyz = [0 0 1] m, rpy = [0 0 1.5708] rad",
        "- axis: [0 0 1]",
        "- limits: [-1, 1], effort 5, velocity 2",
        "- term: T_`base`_`l1` = C_i · R_z(φ_i), φ_i = q[`j1`]",
    ]
    j2 = await hover(client, CHAIN, '<joint name="j2"')
    assert "(prismatic)" in j2 and "C_i · T_x(φ_i)" in j2 and "- limits: [0, 0.5]" in j2
    j3 = await hover(client, CHAIN, '<joint name="j3"')
    assert "- mimic: 2 · q[`j1`] + 0.5" in j3 and "R_z(φ_i), φ_i = 2 · q[`j1`] + 0.5" in j3
    await buffers.close(uri)


async def test_hover_on_a_link_gives_its_pose_at_zero(client: LanguageClient) -> None:
    buffers = Buffers(client)
    uri, _ = await buffers.open(CHAIN)
    assert await hover(client, CHAIN, '<link name="base"') == "**link** `base`: the root (T_root_root = I)"
    l2 = await hover(client, CHAIN, '<link name="l2"')
    assert l2.split("\n")[1] == "- xyz = [0 1 1] m, rpy = [0 0 1.5708] rad"
    l3 = await hover(client, CHAIN, '<child link="l3"')  # a joint's <child link> shows the link
    assert l3.split("\n") == ["**link** `l3` at q = 0, relative to the root `base`:", "- xyz = [0 1 1] m, rpy = [0 0 2.0708] rad"]
    await buffers.close(uri)


async def definition(client: LanguageClient, path: pathlib.Path, needle: str) -> types.Location:
    params = types.DefinitionParams(
        text_document=types.TextDocumentIdentifier(uri=path.as_uri()), position=position(path, needle)
    )
    found = await client.text_document_definition_async(params)
    assert isinstance(found, types.Location), (needle, found)
    return found


@pytest.mark.parametrize(
    ("needle", "target"),
    [
        ('<parent link="l1"', '<link name="l1"'),
        ('<child link="l3"', '<link name="l3"'),
        ('<mimic joint="j1"', '<joint name="j1"'),
        ('<material name="red"/>', '<material name="red">'),
    ],
)
async def test_go_to_definition(client: LanguageClient, needle: str, target: str) -> None:
    buffers = Buffers(client)
    uri, _ = await buffers.open(CHAIN)
    found = await definition(client, CHAIN, needle)
    assert found.uri == uri and found.range.start == position(CHAIN, target, into=0)
    await buffers.close(uri)


async def test_go_to_a_xacro_macro_and_an_included_material(client: LanguageClient) -> None:
    buffers = Buffers(client)
    uri, _ = await buffers.open(ARM)
    macro = await definition(client, ARM, '<xacro:link_segment name="shoulder"')
    assert macro.uri == uri and macro.range.start.line == line_of(ARM, '<xacro:macro name="link_segment"')
    material = await definition(client, ARM, '<material name="kinfk_blue"/>')
    materials = ARM.parent / "materials.xacro"  # through <xacro:include filename="$(find kinfk_arm_description)/...">
    assert material.uri == materials.as_uri() and material.range.start.line == line_of(materials, '<material name="kinfk_blue">')
    await buffers.close(uri)


def big_chain(n: int) -> str:
    """A chain of ``n`` links: seconds to check, far past :data:`BUDGET_S`."""
    joint = '<joint name="j{i}" type="revolute"><parent link="l{p}"/><child link="l{i}"/><axis xyz="0 0 1"/>'
    joint += '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
    body = "\n".join(f'<link name="l{i}"/>' + joint.format(i=i, p=i - 1) for i in range(1, n))
    return f'<robot name="big">\n<link name="l0"/>\n{body}\n</robot>\n'


async def test_a_buffer_past_the_budget_is_a_finding_and_the_server_answers_meanwhile(client: LanguageClient) -> None:
    buffers = Buffers(client)
    uri, _ = await buffers.open(CHAIN)
    big = HERE / "big-unsaved.urdf"  # never written: the buffer is the only text
    big_uri = big.as_uri()
    client.diagnostics.pop(big_uri, None)
    item = types.TextDocumentItem(uri=big_uri, language_id="urdf", version=1, text=big_chain(40_000))
    client.text_document_did_open(types.DidOpenTextDocumentParams(text_document=item))
    shown = await asyncio.wait_for(hover(client, CHAIN, '<joint name="j1"'), HANG_S)  # while the big buffer is checked
    assert shown.startswith("**joint** `j1`")
    assert big_uri not in client.diagnostics  # answered before the big buffer's check ended

    async def published() -> None:
        while big_uri not in client.diagnostics:
            await client.wait_for_notification(types.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)

    await asyncio.wait_for(published(), HANG_S)
    [d] = client.diagnostics[big_uri]
    assert d.code == "check-budget" and d.severity == types.DiagnosticSeverity.Error
    buffers.versions[big_uri], buffers.texts[big_uri] = 1, ""
    await buffers.close(big_uri)
    # the worker was stopped and replaced: the next buffer is checked as before
    again, diagnostics = await buffers.open(REPO / "tests" / "check_cases" / "axis-zero.urdf")
    assert [d.code for d in diagnostics] == ["axis-zero"]
    await buffers.close(again)
    await buffers.close(uri)


@pytest.mark.filterwarnings("ignore::pytest.PytestWarning")  # the module's asyncio mark, on a plain test
def test_without_pygls_it_is_one_line_naming_the_extra() -> None:
    blocked = "import sys; sys.modules['pygls'] = None; from kinfk.cli.main import main; sys.exit(main(['lsp']))"
    result = subprocess.run([sys.executable, "-c", blocked], capture_output=True, text=True, timeout=HANG_S, cwd=REPO)
    assert result.returncode == 2 and result.stdout == ""
    assert result.stderr == "kinfk: lsp: the language server needs pygls: pip install 'kinfk[lsp]'\n"


async def test_a_buffer_past_the_size_limit_is_one_finding(client: LanguageClient, tmp_path: pathlib.Path) -> None:
    """As kinfk check says it of such a file (the file written here, the buffer unsaved and the same)."""
    text = '<robot name="r">' + " " * MAX_FILE_BYTES + "</robot>\n"
    path = tmp_path / "huge.urdf"
    path.write_text(text)
    [f] = check_json(path)
    buffers = Buffers(client)
    uri, [d] = await buffers.open(path, text)
    assert (d.code, d.data["line"] if isinstance(d.data, dict) else None) == (f["code"], f["line"]) == ("file-too-large", 0)
    assert d.message.startswith(f["message"] + "; " + f["hint"])
    await buffers.close(uri)


async def test_hover_on_a_macro_body_shows_each_instance(client: LanguageClient) -> None:
    """arm.urdf.xacro's link_segment writes <joint name="$(arg prefix)${name}_joint">, called three
    times: the hover there lists the three joints, parent -> child as the hand-expanded file has them."""
    by_hand = ElementTree.parse(REPO / "tests" / "xacro" / "arm_expanded_by_hand.urdf").getroot()
    expected = [
        f"**joint** `{j.get('name')}` (revolute): `{j.find('parent').get('link')}` → `{j.find('child').get('link')}`"
        for j in by_hand.iter("joint")
        if j.get("type") == "revolute"
    ]
    assert len(expected) == 3
    buffers = Buffers(client)
    uri, _ = await buffers.open(ARM)
    shown = await hover(client, ARM, '<joint name="$(arg prefix)${name}_joint"')
    assert [line for line in shown.split("\n") if line.startswith("**joint**")] == expected
    link = await hover(client, ARM, '<link name="$(arg prefix)${name}"')
    assert link.count("**link**") == 3
    await buffers.close(uri)
