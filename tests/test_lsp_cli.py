"""`beh lsp` as a command: its help, and without pygls a message saying how to install it."""

from __future__ import annotations

import json
import subprocess
import sys

from click.testing import CliRunner

from behgraph.cli import main


def test_lsp_is_a_verb_with_help() -> None:
    result = CliRunner().invoke(main, ["lsp", "--help"])
    assert result.exit_code == 0 and "--tcp" in result.output


def test_without_pygls_it_says_how_to_install_it() -> None:
    blocked = (
        "import sys; sys.modules['pygls'] = None; "  # `import pygls` now fails as if missing
        "from behgraph.cli import main; main(['lsp'], prog_name='beh')"
    )
    done = subprocess.run([sys.executable, "-c", blocked], capture_output=True, text=True)
    assert done.returncode == 2
    assert "pip install 'behgraph[lsp]'" in done.stderr
    assert "Traceback" not in done.stderr


def test_a_tcp_port_in_use_is_a_usage_error_without_a_traceback() -> None:
    import socket

    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        result = CliRunner().invoke(main, ["lsp", "--tcp", str(port)])
    assert result.exit_code == 2, result.output
    assert f"--tcp {port}: cannot listen on 127.0.0.1:{port}" in result.output
    assert isinstance(result.exception, SystemExit)


def _lsp(stdin: bytes) -> subprocess.CompletedProcess[bytes]:
    """`beh lsp` over stdio, fed `stdin` and then end of input."""
    serve = "from behgraph.cli import main; main(['lsp'], prog_name='beh')"
    return subprocess.run(
        [sys.executable, "-c", serve], input=stdin, capture_output=True, timeout=60
    )


def _message(body: object) -> bytes:
    data = body if isinstance(body, bytes) else json.dumps(body).encode()
    return b"Content-Length: %d\r\n\r\n" % len(data) + data


def test_garbage_from_the_client_is_logged_in_one_line_and_the_server_goes_on() -> None:
    """Malformed JSON, a non-object, params of the wrong shape, a negative position: each is
    one log line on stderr (pygls printed tracebacks for them) and the server still answers."""
    garbage = [
        b"hello world\n\n",
        _message(b"{{{{{"),
        _message(b"\xff\xfe garbage"),
        _message([]),
        _message({"jsonrpc": "2.0", "id": 1, "method": "initialize", "params": 5}),
        _message(
            {"jsonrpc": "2.0", "id": 2, "method": "initialize", "params": {"capabilities": {}}}
        ),
        _message({"jsonrpc": "2.0", "id": 3, "method": "textDocument/hover", "params": {}}),
        _message(
            {
                "jsonrpc": "2.0",
                "id": 4,
                "method": "textDocument/hover",
                "params": {
                    "textDocument": {"uri": "file:///nope.beh"},
                    "position": {"line": -1, "character": 0},
                },
            }
        ),
        _message({"jsonrpc": "2.0", "id": 5, "method": "shutdown"}),
        _message({"jsonrpc": "2.0", "method": "exit"}),
    ]
    done = _lsp(b"".join(garbage))
    errors = done.stderr.decode()
    assert done.returncode == 0, errors
    assert "Traceback" not in errors
    assert all(line.startswith("beh lsp: ") for line in errors.splitlines()), errors
    assert "JSONDecodeError" in errors and "Invalid Params" in errors
    assert b'"id": 2' in done.stdout and b'"id": 5' in done.stdout  # answered after the garbage


def test_a_content_length_beyond_memory_is_an_error_without_a_traceback() -> None:
    done = _lsp(b"Content-Length: 99999999999999\r\n\r\n{}")
    errors = done.stderr.decode()
    assert done.returncode == 1, errors
    assert "Traceback" not in errors and "Content-Length is larger than the memory" in errors
