"""The position encoding negotiated at `initialize`: a client offering UTF-8 gets UTF-8 columns
(LSP 3.17 `general.positionEncodings`; a client offering none gets UTF-16, tests/test_lsp.py)."""

from __future__ import annotations

import asyncio
import sys
from pathlib import Path

import pytest
import pytest_lsp
from lsprotocol import types
from pytest_lsp import ClientServerConfig, LanguageClient

pytestmark = pytest.mark.asyncio(loop_scope="module")

TEXT = (
    "rate 100 Hz;\nlevels low;\n"
    'plant Robot { impl "sim.lauron"; sensor out angle: float (rad); }\n'
    "plant = Robot();\n"
    "/* \N{GRINNING FACE} \N{LATIN SMALL LETTER E WITH ACUTE} */ plant.angel -> plant.angle;\n"
)
NEGOTIATED: dict[str, object] = {}


@pytest_lsp.fixture(
    scope="module",
    config=ClientServerConfig(server_command=[sys.executable, "-m", "behgraph", "lsp"]),
)
async def client(lsp_client: LanguageClient) -> object:
    general = types.GeneralClientCapabilities(
        position_encodings=[types.PositionEncodingKind.Utf8, types.PositionEncodingKind.Utf16]
    )
    result = await lsp_client.initialize_session(
        types.InitializeParams(capabilities=types.ClientCapabilities(general=general))
    )
    NEGOTIATED["encoding"] = result.capabilities.position_encoding
    yield
    await lsp_client.shutdown_session()


async def test_a_client_offering_utf8_gets_utf8_columns(
    client: LanguageClient, tmp_path: Path
) -> None:
    assert NEGOTIATED["encoding"] == types.PositionEncodingKind.Utf8
    path = tmp_path / "utf8.beh"
    uri = path.as_uri()
    client.text_document_did_open(
        types.DidOpenTextDocumentParams(
            types.TextDocumentItem(uri=uri, language_id="beh", version=1, text=TEXT)
        )
    )
    for _ in range(1000):
        if uri in client.diagnostics:
            break
        await asyncio.sleep(0.01)
    (diag,) = [d for d in client.diagnostics[uri] if d.code == "E103"]
    line = TEXT.splitlines()[diag.range.start.line]
    prefix = line[: line.index("plant.angel")]
    assert diag.range.start.character == len(prefix.encode("utf-8"))
    assert diag.range.start.character == len(prefix) + 3 + 1  # the emoji 4 bytes, the é 2
