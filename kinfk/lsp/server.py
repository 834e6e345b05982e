"""The pygls language server: diagnostics on open, on every change (debounced) and on save; code
actions, hover and go to definition (see :mod:`kinfk.lsp`).

Checks run in the worker process (:mod:`.worker`), awaited from a thread, so the server answers
hovers and the like while a buffer is checked; an edit that arrives meanwhile stops the check of
the text it replaces. A check is published only if its text is still the buffer's.
"""

from __future__ import annotations

import asyncio
import os
from dataclasses import dataclass

from lsprotocol import types
from pygls.lsp.server import LanguageServer
from pygls.uris import from_fs_path, to_fs_path

from ..check.engine import BUDGET_BASE_S, BUDGET_S_PER_MB
from .actions import actions
from .buffer_check import Outcome, too_large
from .definition import Target, definition
from .diagnostics import diagnostics, finding_of, lsp_range
from .hover import at
from .ranges import Text
from .worker import Worker

DEBOUNCE_S = 0.05  # after a change, before its check: a burst of keystrokes is checked once


@dataclass(frozen=True)
class Checked:
    """The last check published for a buffer: its version, text and outcome."""

    version: int | None
    text: Text
    outcome: Outcome


class KinfkServer(LanguageServer):
    """``kinfk lsp``: ``budget`` seconds per check (None: ``kinfk check``'s for one file, 10 s plus
    100 s per MB)."""

    def __init__(self, version: str, budget: float | None = None) -> None:
        super().__init__("kinfk", version)
        self.budget = budget
        self.worker = Worker()
        self.checked: dict[str, Checked] = {}
        self._pending: dict[str, asyncio.Task[None]] = {}
        self._running: str | None = None
        self._told: set[str] = set()

    def path(self, uri: str) -> str:
        return to_fs_path(uri) or uri

    def schedule(self, uri: str, delay: float) -> None:
        """Check the buffer ``uri`` after ``delay`` seconds, dropping a check of it not yet published."""
        earlier = self._pending.pop(uri, None)
        if earlier is not None and not earlier.done():
            earlier.cancel()
            if self._running == uri:
                self.worker.cancel()
        self._pending[uri] = asyncio.get_running_loop().create_task(self._check(uri, delay))

    def forget(self, uri: str) -> None:
        task = self._pending.pop(uri, None)
        if task is not None:
            task.cancel()
        self.checked.pop(uri, None)
        self.text_document_publish_diagnostics(types.PublishDiagnosticsParams(uri=uri, diagnostics=[]))

    async def _check(self, uri: str, delay: float) -> None:
        await asyncio.sleep(delay)
        document = self.workspace.get_text_document(uri)
        version, source = document.version, document.source
        data = source.encode("utf-8")
        seconds = self.budget if self.budget is not None else BUDGET_BASE_S + BUDGET_S_PER_MB * len(data) / 1e6
        huge = too_large(self.path(uri), len(data))
        outcome = Outcome((huge,)) if huge is not None else await asyncio.to_thread(self._run, uri, data, seconds)
        if outcome is None or self.workspace.get_text_document(uri).version != version:
            return  # a newer edit has its own check
        text = await asyncio.to_thread(self.text, source)  # linear, but seconds for a huge buffer
        if self.workspace.get_text_document(uri).version != version:
            return
        self.checked[uri] = Checked(version, text, outcome)
        if outcome.config_error and outcome.config_error not in self._told:
            self._told.add(outcome.config_error)
            message = f"kinfk: {outcome.config_error}; checking with every rule"
            self.window_show_message(types.ShowMessageParams(types.MessageType.Warning, message))
        shown = diagnostics(text, outcome.findings, self.path(uri))
        self.text_document_publish_diagnostics(types.PublishDiagnosticsParams(uri=uri, diagnostics=shown, version=version))

    def _run(self, uri: str, data: bytes, seconds: float) -> Outcome | None:
        self._running = uri
        try:
            return self.worker.check(self.path(uri), data, seconds)
        finally:
            self._running = None

    def text(self, source: str) -> Text:
        """``source`` read with the position encoding agreed with the client (UTF-16 by default)."""
        return Text(source, self.workspace.position_codec.client_num_units)

    def current(self, uri: str) -> Checked | None:
        """The last check of ``uri`` if it is of the buffer's text as it is now."""
        checked = self.checked.get(uri)
        if checked is None or checked.version != self.workspace.get_text_document(uri).version:
            return None
        return checked


def make_server(version: str, budget: float | None = None) -> KinfkServer:
    """The server (telling clients kinfk's ``version``) with its features; ``server.start_io()``
    serves on stdin and stdout."""
    server = KinfkServer(version, budget)

    @server.feature(types.TEXT_DOCUMENT_DID_OPEN)
    def did_open(ls: KinfkServer, params: types.DidOpenTextDocumentParams) -> None:
        ls.schedule(params.text_document.uri, 0.0)

    @server.feature(types.TEXT_DOCUMENT_DID_CHANGE)
    def did_change(ls: KinfkServer, params: types.DidChangeTextDocumentParams) -> None:
        ls.schedule(params.text_document.uri, DEBOUNCE_S)

    @server.feature(types.TEXT_DOCUMENT_DID_SAVE)
    def did_save(ls: KinfkServer, params: types.DidSaveTextDocumentParams) -> None:
        # The saved file may be another open buffer's include (or mesh): every open buffer is checked again.
        for uri in sorted(ls.workspace.text_documents):
            ls.schedule(uri, 0.0)

    @server.feature(types.TEXT_DOCUMENT_DID_CLOSE)
    def did_close(ls: KinfkServer, params: types.DidCloseTextDocumentParams) -> None:
        ls.forget(params.text_document.uri)

    @server.feature(types.SHUTDOWN)
    def shutdown(ls: KinfkServer, params: None) -> None:
        ls.worker.stop()

    @server.feature(types.TEXT_DOCUMENT_CODE_ACTION, types.CodeActionOptions(code_action_kinds=[types.CodeActionKind.QuickFix]))
    def code_action(ls: KinfkServer, params: types.CodeActionParams) -> list[types.CodeAction]:
        uri = params.text_document.uri
        checked = ls.current(uri)
        if checked is None:
            return []
        path = ls.path(uri)
        found: list[types.CodeAction] = []
        for d in params.context.diagnostics:
            f = finding_of(d, path)
            if f is not None:
                found += actions(checked.text, uri, f, d)
        return found

    @server.feature(types.TEXT_DOCUMENT_HOVER)
    def hover(ls: KinfkServer, params: types.HoverParams) -> types.Hover | None:
        checked = ls.current(params.text_document.uri)
        if checked is None:
            return None
        offset = checked.text.offset(params.position.line, params.position.character)
        shown = at(checked.text, offset, checked.outcome.hovers, ls.path(params.text_document.uri))
        if shown is None:
            return None
        return types.Hover(contents=types.MarkupContent(kind=types.MarkupKind.Markdown, value=shown))

    @server.feature(types.TEXT_DOCUMENT_DEFINITION)
    async def go_to(ls: KinfkServer, params: types.DefinitionParams) -> types.Location | None:
        uri = params.text_document.uri
        source = ls.workspace.get_text_document(uri).source

        def find() -> Target | None:  # reads the buffer and included files: off the event loop
            text = ls.text(source)
            return definition(text, ls.path(uri), text.offset(params.position.line, params.position.character))

        target = await asyncio.to_thread(find)
        if target is None:
            return None
        same = os.path.abspath(target.path) == os.path.abspath(ls.path(uri))
        where = uri if same else (from_fs_path(target.path) or target.path)
        return types.Location(uri=where, range=lsp_range(target.text, target.span))

    return server
