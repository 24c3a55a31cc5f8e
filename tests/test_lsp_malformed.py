"""`beh lsp` fed well-framed requests a careful client would not send, in a raw JSON-RPC
exchange over stdio: params of the wrong shape get an InvalidParams answer naming the field, a
change to a document never opened is ignored, a buffer named by a URI that is no file is
answered under that URI; and after each the server goes on serving."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

FRAME = re.compile(rb"Content-Length: (\d+)\r\n(?:Content-Type: [^\r\n]*\r\n)?\r\n")
SOURCE = "const GAIN = 2;\n"


def _frame(body: dict[str, Any]) -> bytes:
    data = json.dumps(body).encode()
    return b"Content-Length: %d\r\n\r\n" % len(data) + data


def _request(msg_id: int, method: str, params: object) -> dict[str, Any]:
    return {"jsonrpc": "2.0", "id": msg_id, "method": method, "params": params}


def _notify(method: str, params: object) -> dict[str, Any]:
    return {"jsonrpc": "2.0", "method": method, "params": params}


def _open(uri: str, text: str = SOURCE) -> dict[str, Any]:
    item = {"uri": uri, "languageId": "beh", "version": 1, "text": text}
    return _notify("textDocument/didOpen", {"textDocument": item})


def _hover(msg_id: int, uri: str, position: object) -> dict[str, Any]:
    return _request(
        msg_id, "textDocument/hover", {"textDocument": {"uri": uri}, "position": position}
    )


def _exchange(messages: list[dict[str, Any]]) -> tuple[list[dict[str, Any]], str]:
    """`beh lsp` over stdio: initialize, `messages`, shutdown, exit; what it sent and logged."""
    session = [
        _request(0, "initialize", {"capabilities": {}}),
        _notify("initialized", {}),
        *messages,
        _request(9999, "shutdown", None),
        {"jsonrpc": "2.0", "method": "exit"},
    ]
    serve = "from behgraph.cli import main; main(['lsp'], prog_name='beh')"
    done = subprocess.run(
        [sys.executable, "-c", serve],
        input=b"".join(_frame(m) for m in session),
        capture_output=True,
        timeout=60,
    )
    assert done.returncode == 0, done.stderr.decode()
    sent, at = [], 0
    while (header := FRAME.search(done.stdout, at)) is not None:
        end = header.end() + int(header.group(1))
        sent.append(json.loads(done.stdout[header.end() : end]))
        at = end
    return sent, done.stderr.decode()


def _answer(sent: list[dict[str, Any]], msg_id: int) -> dict[str, Any]:
    answers = [m for m in sent if m.get("id") == msg_id and "method" not in m]
    assert len(answers) == 1, f"request {msg_id} answered {len(answers)} times: {sent}"
    return answers[0]


def test_a_hover_with_a_missing_or_wrong_typed_position_gets_invalid_params(tmp_path: Path) -> None:
    uri = (tmp_path / "a.beh").as_uri()
    sent, errors = _exchange(
        [
            _open(uri),
            _request(1, "textDocument/hover", {"textDocument": {"uri": uri}}),
            _hover(2, uri, "line 1"),
            _hover(3, uri, {"line": "zero", "character": 6}),
            _request(4, "textDocument/completion", {"position": {"line": 0, "character": 0}}),
            _hover(5, uri, {"line": 0, "character": 7}),
        ]
    )
    missing, wrong, wrong_line, no_document = (_answer(sent, i)["error"] for i in (1, 2, 3, 4))
    for error in (missing, wrong, wrong_line, no_document):
        assert error["code"] == -32602, error
    assert "required field missing @ $.params.position" in missing["message"]
    assert "expected int @ $.params.position.line" in wrong_line["message"]
    assert "$.params.text_document" in no_document["message"]
    assert "GAIN" in _answer(sent, 5)["result"]["contents"]["value"]  # still serving
    assert "Traceback" not in errors


def test_a_request_with_an_unreadable_id_is_answered_with_a_null_id(tmp_path: Path) -> None:
    uri = (tmp_path / "a.beh").as_uri()
    sent, _ = _exchange([_open(uri), {**_hover(0, uri, "bad"), "id": {"not": "an id"}}])
    assert any(m.get("id") is None and m.get("error", {}).get("code") == -32602 for m in sent)


def test_a_change_to_a_document_never_opened_is_ignored_and_the_server_goes_on(
    tmp_path: Path,
) -> None:
    never = (tmp_path / "never.beh").as_uri()
    uri = (tmp_path / "a.beh").as_uri()
    whole = {"text": "const X = 1;\n"}
    part = {"range": {"start": {"line": 0, "character": 0}, "end": {"line": 0, "character": 1}}}
    sent, errors = _exchange(
        [
            _notify(
                "textDocument/didChange",
                {"textDocument": {"uri": never, "version": 2}, "contentChanges": [whole]},
            ),
            _notify(
                "textDocument/didChange",
                {
                    "textDocument": {"uri": never, "version": 3},
                    "contentChanges": [{**part, "text": "c"}],
                },
            ),
            _open(uri),
            _hover(1, uri, {"line": 0, "character": 7}),
        ]
    )
    assert "KeyError" not in json.dumps(sent) + errors
    assert f"didChange for {never}, which was never opened: ignored" in errors
    assert not any(m.get("params", {}).get("uri") == never for m in sent)
    assert "GAIN" in _answer(sent, 1)["result"]["contents"]["value"]


def test_a_buffer_named_by_a_uri_that_is_no_file_is_answered_under_that_uri() -> None:
    """VS Code names a new unsaved buffer `untitled:Untitled-1`: its diagnostics were published
    for `file:///<cwd>/untitled%3AUntitled-1`, which no editor shows."""
    uri = "untitled:Untitled-1"
    sent, _ = _exchange(
        [
            _open(uri, "const GAIN = 2;\nconst BAD = GAIN +;\n"),
            _hover(1, uri, {"line": 0, "character": 7}),
            _request(
                2,
                "textDocument/completion",
                {
                    "textDocument": {"uri": "https://example.com/x.beh"},
                    "position": {"line": 0, "character": 0},
                },
            ),
        ]
    )
    published = [m["params"] for m in sent if m.get("method") == "textDocument/publishDiagnostics"]
    assert [p["uri"] for p in published] == [uri]
    assert published[0]["diagnostics"][0]["range"]["start"]["line"] == 1
    assert "GAIN" in _answer(sent, 1)["result"]["contents"]["value"]
    assert _answer(sent, 2)["result"] == {"isIncomplete": False, "items": []}


def test_an_answered_malformed_request_shows_no_error_pop_up(tmp_path: Path) -> None:
    """The InvalidParams answer is the client's error: pygls also sent a window/showMessage
    "Error in server", which an editor shows as a pop-up for a request it already has an
    answer to."""
    uri = (tmp_path / "a.beh").as_uri()
    sent, _ = _exchange([_open(uri), _hover(1, uri, "line 1")])
    assert _answer(sent, 1)["error"]["code"] == -32602
    pop_ups = [m for m in sent if m.get("method") == "window/showMessage"]
    assert pop_ups == []
