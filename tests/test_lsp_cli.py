"""`beh lsp` as a command: its help, and without pygls a message saying how to install it."""

from __future__ import annotations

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
