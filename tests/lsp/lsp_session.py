"""A real LSP client (pytest-lsp) talking to ``python -m kinfk lsp`` over stdio, and the helpers the
LSP tests share: open or change a buffer and wait for the diagnostics of that text."""

from __future__ import annotations

import asyncio
import contextlib
import io
import json
import pathlib
import sys
from typing import Any

from lsprotocol import types
from pytest_lsp import ClientServerConfig, LanguageClient

from kinfk.cli.main import main

REPO = pathlib.Path(__file__).resolve().parents[2]
PUBLISH = types.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS
HANG_S = 60.0  # a generous bound against a hang, never a timing assertion


def config(*args: str) -> ClientServerConfig:
    """The server as an editor starts it: ``kinfk lsp`` on stdin and stdout, in the repository."""
    return ClientServerConfig(server_command=[sys.executable, "-m", "kinfk", "lsp", *args])


async def initialise(client: LanguageClient) -> None:
    await client.initialize_session(types.InitializeParams(capabilities=types.ClientCapabilities(), root_uri=REPO.as_uri()))


def language(path: pathlib.Path) -> str:
    return "xacro" if path.name.endswith(".xacro") else "urdf"


class Buffers:
    """The client's open buffers: their text and version, and the diagnostics last published."""

    def __init__(self, client: LanguageClient) -> None:
        self.client = client
        self.versions: dict[str, int] = {}
        self.texts: dict[str, str] = {}

    async def _published(self, uri: str, send: Any) -> list[types.Diagnostic]:
        self.client.diagnostics.pop(uri, None)
        send()
        return await self.wait(uri)

    async def wait(self, uri: str) -> list[types.Diagnostic]:
        """The diagnostics of ``uri`` next published (or already, since they were last taken)."""

        async def published() -> None:
            while uri not in self.client.diagnostics:
                await self.client.wait_for_notification(PUBLISH)

        await asyncio.wait_for(published(), HANG_S)
        return list(self.client.diagnostics[uri])

    async def open(self, path: pathlib.Path, text: str | None = None) -> tuple[str, list[types.Diagnostic]]:
        """Open ``path`` (with ``text``, unsaved, when given): its uri and its first diagnostics."""
        uri = path.resolve().as_uri()
        body = path.read_text() if text is None else text
        self.versions[uri], self.texts[uri] = 1, body
        item = types.TextDocumentItem(uri=uri, language_id=language(path), version=1, text=body)
        send = lambda: self.client.text_document_did_open(types.DidOpenTextDocumentParams(text_document=item))  # noqa: E731
        return uri, await self._published(uri, send)

    async def change(self, uri: str, text: str) -> list[types.Diagnostic]:
        """Replace the buffer's whole text (unsaved): the diagnostics of the new text."""
        self.versions[uri] += 1
        self.texts[uri] = text
        params = types.DidChangeTextDocumentParams(
            text_document=types.VersionedTextDocumentIdentifier(uri=uri, version=self.versions[uri]),
            content_changes=[types.TextDocumentContentChangeWholeDocument(text=text)],
        )
        return await self._published(uri, lambda: self.client.text_document_did_change(params))

    async def close(self, uri: str) -> None:
        """Close the buffer, and wait for the server to clear its diagnostics (so that a later open
        of the same file does not take them for its own)."""
        params = types.DidCloseTextDocumentParams(types.TextDocumentIdentifier(uri=uri))
        assert await self._published(uri, lambda: self.client.text_document_did_close(params)) == []
        self.versions.pop(uri, None)
        self.texts.pop(uri, None)


def check_json(path: pathlib.Path) -> list[dict[str, Any]]:
    """``kinfk check --json PATH``'s findings, run as the command line runs it."""
    out = io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(io.StringIO()):
        main(["check", "--json", str(path)])
    text = out.getvalue()
    return json.loads(text) if text.strip() else []


def apply(text: str, edits: list[types.TextEdit]) -> str:
    """``text`` with LSP ``edits`` applied (ranges of the original text, applied last first)."""
    lines = text.split("\n")
    starts = [0]
    for line in lines[:-1]:
        starts.append(starts[-1] + len(line) + 1)

    def offset(p: types.Position) -> int:
        return starts[p.line] + p.character if p.line < len(starts) else len(text)

    for edit in sorted(edits, key=lambda e: offset(e.range.start), reverse=True):
        text = text[: offset(edit.range.start)] + edit.new_text + text[offset(edit.range.end) :]
    return text
