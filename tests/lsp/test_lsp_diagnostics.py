"""``kinfk lsp``'s diagnostics through a real client over stdio equal ``kinfk check --json``'s
findings for every case file and every xacro test file (code, severity, line), and an edit of the
unsaved buffer that fixes a defect clears its diagnostic."""

from __future__ import annotations

import pathlib
from typing import Any

import pytest
import pytest_lsp
import xacro_package
from lsp_session import REPO, Buffers, check_json, config, initialise
from lsprotocol import types
from pytest_lsp import LanguageClient

CASES = sorted((REPO / "tests" / "check_cases").glob("*.urdf"))
XACRO = sorted(p for p in (REPO / "tests" / "xacro").rglob("*") if p.name.endswith((".xacro", ".urdf")))
SEVERITY = {types.DiagnosticSeverity.Error: "error", types.DiagnosticSeverity.Warning: "warning"}
SEVERITY[types.DiagnosticSeverity.Information] = "info"

pytestmark = pytest.mark.asyncio(loop_scope="module")


@pytest_lsp.fixture(config=config(), scope="module")
async def client(lsp_client: LanguageClient) -> Any:
    await initialise(lsp_client)
    yield
    await lsp_client.shutdown_session()


def same(file: str, path: pathlib.Path) -> bool:
    return pathlib.Path(file.split("#", 1)[0]).resolve() == path.resolve()


def expected(path: pathlib.Path) -> list[tuple[str, str, int]]:
    """check --json's findings as (code, severity, line); a finding xacro wrote from another file
    (an included macro's) is shown at the first macro call in this file that made it, else at
    line 0."""
    found = []
    for f in check_json(path):
        if same(f["file"], path):
            line = f["line"]
        else:
            line = next((chain[0]["line"] for chain in f.get("calls", []) if chain and same(chain[0]["file"], path)), 0)
        found.append((f["code"], f["severity"], line))
    return sorted(found)


def shown(diagnostics: list[types.Diagnostic]) -> list[tuple[str, str, int]]:
    found = []
    for d in diagnostics:
        assert d.source == "kinfk" and isinstance(d.code, str) and isinstance(d.data, dict)
        line = d.data["line"]
        if line:  # the range covers the finding's line: the element's start tag ends there
            assert d.range.start.line + 1 <= line <= d.range.end.line + 1, (d.code, line, d.range)
        assert d.severity is not None
        found.append((d.code, SEVERITY[d.severity], line))
    return sorted(found)


@pytest.mark.filterwarnings("ignore::pytest.PytestWarning")  # the module's asyncio mark, on a plain test
def test_the_cases_are_found() -> None:
    assert len(CASES) > 60 and len(XACRO) >= 5


@pytest.mark.parametrize("name", [xacro_package.TOP_FILE, xacro_package.PARTS_FILE])
async def test_a_macro_of_an_included_file_is_shown_at_its_call(
    client: LanguageClient, tmp_path: pathlib.Path, name: str
) -> None:
    """tests/xacro_package.py: robot.urdf.xacro calls parts.xacro's macro seg twice; its findings
    are in parts.xacro, and shown in robot.urdf.xacro at the first call (line CALL1) with the
    macro's file and line named and linked."""
    xacro_package.write(tmp_path)
    path = tmp_path / name
    buffers = Buffers(client)
    uri, diagnostics = await buffers.open(path)
    await buffers.close(uri)
    assert shown(diagnostics) == expected(path) and diagnostics
    if name == xacro_package.TOP_FILE:
        call = xacro_package.line_of(xacro_package.TOP, "CALL1")
        typo = xacro_package.line_of(xacro_package.PARTS, "TYPO")
        [d] = [d for d in diagnostics if d.code == "joint-attribute-unknown"]
        assert d.range.start.line == call - 1 and d.message.startswith(f"{tmp_path / xacro_package.PARTS_FILE}:{typo}: ")
        assert d.related_information is not None
        [related] = d.related_information
        assert related.location.uri == (tmp_path / xacro_package.PARTS_FILE).as_uri()
        assert related.location.range.start.line == typo - 1


@pytest.mark.parametrize("path", CASES + XACRO, ids=lambda p: str(p.relative_to(REPO)))
async def test_diagnostics_equal_check_json(client: LanguageClient, path: pathlib.Path) -> None:
    buffers = Buffers(client)
    uri, diagnostics = await buffers.open(path.relative_to(REPO))
    await buffers.close(uri)
    assert shown(diagnostics) == expected(path.relative_to(REPO))


async def test_a_diagnostic_names_the_attribute_and_the_rule(client: LanguageClient) -> None:
    path = pathlib.Path("tests/check_cases/attribute-unknown.urdf")
    buffers = Buffers(client)
    uri, diagnostics = await buffers.open(path)
    await buffers.close(uri)
    [d] = diagnostics
    line = path.read_text().split("\n")[6]  # line 7: <origin xyz="0 0 0.1" rpY="0 0 1.57"/>
    start = line.index('rpY="0 0 1.57"')
    assert (d.range.start.line, d.range.start.character) == (6, start)
    assert (d.range.end.line, d.range.end.character) == (6, start + len('rpY="0 0 1.57"'))
    assert d.code == "attribute-unknown" and d.severity == types.DiagnosticSeverity.Warning
    assert "did you mean 'rpy'?" in d.message
    # the catalogue's title and rationale follow, as kinfk check --rules lists them
    assert (
        d.message.split("\n")[1]
        == "attribute URDF does not define: urdfdom and yourdfpy ignore it silently: a misspelt rpy loses a rotation"
    )


async def test_fixing_the_unsaved_buffer_clears_the_diagnostic(client: LanguageClient) -> None:
    path = pathlib.Path("tests/check_cases/attribute-unknown.urdf")
    buffers = Buffers(client)
    uri, before = await buffers.open(path)
    assert [d.code for d in before] == ["attribute-unknown"]
    after = await buffers.change(uri, path.read_text().replace("rpY=", "rpy="))
    assert after == []
    again = await buffers.change(uri, path.read_text().replace("rpY=", "rPy="))  # a new defect in the same buffer
    assert [d.code for d in again] == ["attribute-unknown"] and "'rPy'" in again[0].message
    await buffers.close(uri)


async def test_fixing_an_unsaved_xacro_buffer_clears_the_diagnostic(client: LanguageClient) -> None:
    path = pathlib.Path("tests/xacro/kinfk_arm_description/urdf/arm.urdf.xacro")
    good = path.read_text()
    bad = good.replace('<axis xyz="${axis}"/>', '<axis xyz="0 0 0"/>', 1)
    assert bad != good
    buffers = Buffers(client)
    uri, before = await buffers.open(path, bad)  # the include ($(find ...)/materials.xacro) is read from disk
    assert "axis-zero" in [d.code for d in before]
    after = await buffers.change(uri, good)
    assert "axis-zero" not in [d.code for d in after]
    assert sorted(d.code for d in after) == sorted(f["code"] for f in check_json(path))
    await buffers.close(uri)


async def test_an_incremental_change_is_applied_to_the_buffer(client: LanguageClient) -> None:
    """Editors send the changed range only: rpY -> rpy at line 7."""
    path = pathlib.Path("tests/check_cases/attribute-unknown.urdf")
    buffers = Buffers(client)
    uri, before = await buffers.open(path)
    assert [d.code for d in before] == ["attribute-unknown"]
    start = path.read_text().split("\n")[6].index("rpY")
    change = types.TextDocumentContentChangePartial(
        range=types.Range(types.Position(6, start), types.Position(6, start + 3)), text="rpy"
    )
    buffers.versions[uri] += 1
    params = types.DidChangeTextDocumentParams(
        text_document=types.VersionedTextDocumentIdentifier(uri=uri, version=buffers.versions[uri]), content_changes=[change]
    )
    client.diagnostics.pop(uri, None)
    client.text_document_did_change(params)
    assert await buffers.wait(uri) == []
    await buffers.close(uri)


SETTINGS = {
    "kinfk.toml": 'ignore = ["attribute-unknown"]\n',
    "pyproject.toml": '[tool.kinfk.check]\nper-file-ignores = { "robot.urdf" = ["attribute-unknown"] }\n',
}


@pytest.mark.parametrize("name", sorted(SETTINGS))
async def test_the_nearest_config_file_is_read_as_the_command_line_reads_it(
    client: LanguageClient, tmp_path: pathlib.Path, name: str
) -> None:
    (tmp_path / name).write_text(SETTINGS[name])
    (tmp_path / "sub").mkdir()
    robot = tmp_path / "sub" / "robot.urdf"
    robot.write_text((REPO / "tests" / "check_cases" / "attribute-unknown.urdf").read_text())
    assert check_json(robot) == []  # the command line reads the config above the file
    buffers = Buffers(client)
    uri, diagnostics = await buffers.open(robot)
    assert diagnostics == []
    (tmp_path / name).write_text(SETTINGS[name].replace("attribute-unknown", "mass-missing"))  # read again at each check
    assert [d.code for d in await buffers.change(uri, robot.read_text() + "\n")] == ["attribute-unknown"]
    await buffers.close(uri)


async def test_a_broken_config_file_is_said_and_every_rule_checked(client: LanguageClient, tmp_path: pathlib.Path) -> None:
    (tmp_path / "kinfk.toml").write_text('ignore = ["no-such-rule"]\n')
    robot = tmp_path / "robot.urdf"
    robot.write_text((REPO / "tests" / "check_cases" / "attribute-unknown.urdf").read_text())
    buffers = Buffers(client)
    client.messages.clear()
    uri, diagnostics = await buffers.open(robot)
    assert [d.code for d in diagnostics] == ["attribute-unknown"]
    [message] = [m for m in client.messages if "kinfk.toml" in m.message]
    assert message.type == types.MessageType.Warning and "unknown rule 'no-such-rule'" in message.message
    await buffers.close(uri)


async def test_ranges_count_utf16_code_units(client: LanguageClient, tmp_path: pathlib.Path) -> None:
    """LSP's default position encoding: U+1F600 before the attribute on its line is two units."""
    robot = tmp_path / "emoji.urdf"
    text = (REPO / "tests" / "check_cases" / "attribute-unknown.urdf").read_text()
    text = text.replace("    <visual>\n      <origin", '    <visual name="\U0001f600"><origin')
    robot.write_text(text)
    buffers = Buffers(client)
    uri, [d] = await buffers.open(robot)
    line = text.split("\n")[d.range.start.line]
    assert d.code == "attribute-unknown" and "\U0001f600" in line
    assert d.range.start.character == line.index('rpY="') + 1  # the emoji: one str character, two UTF-16 units
    assert d.range.end.character - d.range.start.character == len('rpY="0 0 1.57"')
    await buffers.close(uri)


async def test_saving_an_included_file_checks_the_buffers_that_include_it(client: LanguageClient, tmp_path: pathlib.Path) -> None:
    """robot.urdf.xacro shows parts.xacro's rpY at its call; parts.xacro fixed and saved (didSave
    of parts.xacro only), robot.urdf.xacro's diagnostics are published again without it."""
    xacro_package.write(tmp_path)
    top, parts = tmp_path / xacro_package.TOP_FILE, tmp_path / xacro_package.PARTS_FILE
    buffers = Buffers(client)
    top_uri, before = await buffers.open(top)
    assert "joint-attribute-unknown" in [d.code for d in before]
    parts_uri, _ = await buffers.open(parts)
    fixed = parts.read_text().replace("rpY=", "rpy=")
    await buffers.change(parts_uri, fixed)
    parts.write_text(fixed)
    client.diagnostics.pop(top_uri, None)
    client.text_document_did_save(types.DidSaveTextDocumentParams(text_document=types.TextDocumentIdentifier(uri=parts_uri)))
    after = await buffers.wait(top_uri)
    assert "joint-attribute-unknown" not in [d.code for d in after] and after  # the limit-negative finding stays
    await buffers.close(parts_uri)
    await buffers.close(top_uri)
