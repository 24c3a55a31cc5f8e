"""Edit -> diagnostics latency of `beh lsp` on graphs/lauron.beh, beside a cold `beh lint`.

    .venv/bin/python benchmarks/lsp_latency.py               # 40 edits, 5 cold lints
    .venv/bin/python benchmarks/lsp_latency.py --edits 100 --lints 9

Starts the real server (`python -m behgraph lsp`) over stdio with pygls's client, opens a copy
of the shipped graphs' lauron.beh (in a temporary folder: the repository is never edited), then
edits it again and again: each edit changes one line of the root file (alternately a misspelt
port on an edge, giving E103, and the correct one, giving a clean file), and the time from
sending `didChange` to receiving that file's `publishDiagnostics` is measured. It includes the
server's debounce (lsp/server.py DEBOUNCE_S), the JSON-RPC round trip, re-parsing the root file
(its unchanged imports come from the parse cache), elaboration and all checks. The cold figure
is `beh lint graphs/lauron.beh` as a subprocess: interpreter start, imports, every file parsed.

Goal (issue 13): median edit -> diagnostics within 50 ms.
"""

from __future__ import annotations

import argparse
import asyncio
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from lsprotocol import types
from pygls.lsp.client import LanguageClient

ROOT = Path(__file__).resolve().parents[1]
EDGE = "plant.foot_force[*] -> contact[*].foot_force;"
TYPO = "plant.foot_force[*] -> contact[*].foot_forse;"


async def edit_latencies(graph: Path, edits: int) -> tuple[list[float], list[int]]:
    client = LanguageClient("lsp-latency", "1")
    arrived: dict[str, asyncio.Future[list[types.Diagnostic]]] = {}

    @client.feature(types.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
    def published(params: types.PublishDiagnosticsParams) -> None:
        waiting = arrived.pop(params.uri, None)
        if waiting is not None and not waiting.done():
            waiting.set_result(list(params.diagnostics))

    await client.start_io(sys.executable, "-m", "behgraph", "lsp")
    await client.initialize_async(types.InitializeParams(capabilities=types.ClientCapabilities()))
    client.initialized(types.InitializedParams())
    uri = graph.as_uri()
    text = graph.read_text()
    if EDGE not in text:
        raise SystemExit(f"{graph} no longer has the edge `{EDGE}` this benchmark edits")

    async def send(change: str, version: int) -> list[types.Diagnostic]:
        future: asyncio.Future[list[types.Diagnostic]] = asyncio.get_running_loop().create_future()
        arrived[uri] = future
        if version == 1:
            item = types.TextDocumentItem(uri=uri, language_id="beh", version=1, text=change)
            client.text_document_did_open(types.DidOpenTextDocumentParams(text_document=item))
        else:
            client.text_document_did_change(
                types.DidChangeTextDocumentParams(
                    text_document=types.VersionedTextDocumentIdentifier(uri=uri, version=version),
                    content_changes=[types.TextDocumentContentChangeWholeDocument(text=change)],
                )
            )
        return await asyncio.wait_for(future, timeout=30)

    await send(text, 1)
    latencies: list[float] = []
    counts: list[int] = []
    for k in range(edits):
        changed = text.replace(EDGE, TYPO) if k % 2 == 0 else text
        start = time.perf_counter()
        diagnostics = await send(changed, k + 2)
        latencies.append(time.perf_counter() - start)
        counts.append(len(diagnostics))
    await client.shutdown_async(None)
    client.exit(None)
    await client.stop()
    return latencies, counts


def cold_lints(graph: Path, repeat: int) -> list[float]:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        subprocess.run(
            [sys.executable, "-m", "behgraph", "lint", str(graph)],
            capture_output=True,
            check=False,
        )
        times.append(time.perf_counter() - start)
    return times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--edits", type=int, default=40)
    parser.add_argument("--lints", type=int, default=5)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        shutil.copytree(ROOT / "graphs", Path(folder) / "graphs")
        graph = Path(folder) / "graphs" / "lauron.beh"
        latencies, counts = asyncio.run(edit_latencies(graph, args.edits))
        lints = cold_lints(graph, args.lints)
    assert set(counts[0::2]) == {1} and set(counts[1::2]) <= {0}, counts  # E103, then clean
    edit_ms = statistics.median(latencies) * 1000
    lint_ms = statistics.median(lints) * 1000
    p90 = sorted(latencies)[int(0.9 * (len(latencies) - 1))] * 1000
    print(f"graphs/lauron.beh and its imports ({args.edits} edits, {args.lints} cold lints)")
    print(f"  beh lsp   edit -> diagnostics  median {edit_ms:7.1f} ms   (p90 {p90:.1f} ms)")
    print(f"  beh lint  cold subprocess      median {lint_ms:7.1f} ms")
    print(f"  ratio     cold lint / edit     {lint_ms / edit_ms:7.1f} x")
    print(f"  goal      median edit within 50 ms: {'met' if edit_ms <= 50 else 'NOT met'}")


if __name__ == "__main__":
    main()
