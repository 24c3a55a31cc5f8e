"""`beh lsp`: the language server for editors (diagnostics, hover, navigation, completion,
formatting, quick fixes), over stdio; `--tcp PORT` for debugging."""

from __future__ import annotations

import click

from behgraph.cli.common import EXIT_ERRORS, EXIT_USAGE, Integer, fail

SERVER_LIBRARIES = ("pygls", "lsprotocol")

INSTALL_HINT = (
    "`beh lsp` needs pygls and lsprotocol: install them with "
    "`pip install 'behgraph[lsp]'` (or `pip install pygls lsprotocol`)"
)


@click.command("lsp")
@click.option("--tcp", "tcp_port", type=Integer(1, 65535), default=None,
              help="Listen on 127.0.0.1:PORT instead of stdio (to debug the server).")  # fmt: skip
@click.option("--stdio", is_flag=True, help="Talk over stdin/stdout (the default).")
def lsp(tcp_port: int | None, stdio: bool) -> None:
    """Run the language server for .beh files; editors start it over stdio.

    Example (VS Code, Neovim, Helix and Emacs settings are in docs/authoring.md):

        beh lsp            # an editor talks to it over stdin/stdout
        beh lsp --tcp 2087 # or connect a client to 127.0.0.1:2087
    """
    try:
        from behgraph.lsp.server import serve
    except ImportError as missing:
        if (missing.name or "").split(".")[0] not in SERVER_LIBRARIES:
            raise
        fail(f"error: {INSTALL_HINT}", EXIT_USAGE)
    port = None if stdio else tcp_port
    try:
        serve(tcp_port=port)
    except MemoryError:
        fail(
            "error: a message's Content-Length is larger than the memory available; an LSP "
            "client sends `Content-Length: N` and N bytes of JSON",
            EXIT_ERRORS,
        )
    except OSError as error:
        if port is None:
            raise
        fail(
            f"error: --tcp {port}: cannot listen on 127.0.0.1:{port}: {error.strerror}", EXIT_USAGE
        )
