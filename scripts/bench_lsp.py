"""kinfk lsp's latency on example-robot-data's Panda: from an edit of the unsaved buffer to the
published diagnostics of that text, through a real LSP client over stdio (pygls's).

Starts ``python -m kinfk lsp``, opens panda.urdf, then REPEATS times: breaks one joint's axis
(``<axis xyz="0 0 0"/>``, an ``axis-zero`` error) and fixes it again, each a whole-text
``didChange``; each latency is from sending the change to receiving the ``publishDiagnostics``
whose findings say the change was seen (the error there, then gone). The server's 0.05 s debounce
counts in it, as in an editor. Prints the best, the median and the worst; issue 26 asks for
under 0.5 s from the change to the published diagnostics.

    python scripts/bench_lsp.py
    python scripts/bench_lsp.py --repeats 50 --file other.urdf --joint NAME
"""

from __future__ import annotations

import argparse
import asyncio
import importlib.metadata
import pathlib
import statistics
import sys
import time

from lsprotocol import types
from pygls.lsp.client import LanguageClient

REPEATS = 20
GOAL_S = 0.5
HANG_S = 60.0


def panda() -> pathlib.Path:
    share = importlib.metadata.distribution("example-robot-data").locate_file("cmeel.prefix/share")
    return pathlib.Path(str(share)) / "example-robot-data" / "robots" / "panda_description" / "urdf" / "panda.urdf"


def broken(text: str, joint: str) -> str:
    """``text`` with the first ``<axis xyz=...>`` after joint ``joint``'s start tag made zero."""
    start = text.index(f'<joint name="{joint}"')
    axis = text.index("<axis", start)
    end = text.index("/>", axis)
    return text[:axis] + '<axis xyz="0 0 0"' + text[end:]


async def run(path: pathlib.Path, joint: str, repeats: int) -> list[float]:
    client = LanguageClient("kinfk-bench", "1")
    published: asyncio.Queue[types.PublishDiagnosticsParams] = asyncio.Queue()

    @client.feature(types.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
    def on_publish(params: types.PublishDiagnosticsParams) -> None:
        published.put_nowait(params)

    await client.start_io(sys.executable, "-m", "kinfk", "lsp")
    await client.initialize_async(types.InitializeParams(capabilities=types.ClientCapabilities()))
    client.initialized(types.InitializedParams())
    uri, good = path.resolve().as_uri(), path.read_text()
    bad = broken(good, joint)

    async def until(zero_axis: bool) -> None:
        while True:
            params = await asyncio.wait_for(published.get(), HANG_S)
            if params.uri == uri and any(d.code == "axis-zero" for d in params.diagnostics) == zero_axis:
                return

    item = types.TextDocumentItem(uri=uri, language_id="urdf", version=1, text=good)
    client.text_document_did_open(types.DidOpenTextDocumentParams(text_document=item))
    await until(False)
    times, version = [], 1
    for _ in range(repeats):
        for text, zero_axis in ((bad, True), (good, False)):
            version += 1
            params = types.DidChangeTextDocumentParams(
                text_document=types.VersionedTextDocumentIdentifier(uri=uri, version=version),
                content_changes=[types.TextDocumentContentChangeWholeDocument(text=text)],
            )
            start = time.perf_counter()
            client.text_document_did_change(params)
            await until(zero_axis)
            times.append(time.perf_counter() - start)
    await client.shutdown_async(None)
    client.exit(None)
    await client.stop()
    return times


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--file", type=pathlib.Path, help="the URDF to edit (default: example-robot-data's Panda)")
    parser.add_argument("--joint", default="panda_joint4", help="the joint whose axis is broken and fixed")
    parser.add_argument("--repeats", type=int, default=REPEATS, help=f"break-and-fix rounds (default {REPEATS})")
    args = parser.parse_args(argv)
    path = args.file or panda()
    times = asyncio.run(run(path, args.joint, args.repeats))
    best, median, worst = min(times), statistics.median(times), max(times)
    print(f"kinfk lsp, {path.name}: change -> published diagnostics over {len(times)} edits")
    print(
        f"  best {best * 1e3:.0f} ms, median {median * 1e3:.0f} ms, worst {worst * 1e3:.0f} ms (goal: under {GOAL_S * 1e3:.0f} ms)"
    )
    return 0 if median < GOAL_S else 1


if __name__ == "__main__":
    sys.exit(main())
