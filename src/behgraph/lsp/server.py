"""The language server: pygls over stdio (or TCP), one feature per LSP method, each answered by
the module of its concept. Diagnostics are re-checked as the text changes, debounced: an edit
schedules a check of the file and of every open file importing it a short moment later, and a
newer edit replaces the pending check."""

from __future__ import annotations

import asyncio
import logging
import os
import sys
from collections.abc import Iterable
from typing import TYPE_CHECKING

from lsprotocol import types
from pygls.exceptions import JsonRpcInvalidRequest
from pygls.lsp.server import LanguageServer

from behgraph.compiler.symbols import Occurrence, SymbolIndex
from behgraph.lsp.completion import complete
from behgraph.lsp.diagnostics import diagnostics_for
from behgraph.lsp.documents import Analysis, OpenFiles
from behgraph.lsp.formatting import format_document
from behgraph.lsp.hover import hover_text
from behgraph.lsp.navigation import (
    RenameRefused,
    check_rename,
    definition_of,
    references,
)
from behgraph.lsp.outline import LEGEND, document_symbols, semantic_tokens
from behgraph.lsp.positions import (
    ClientColumns,
    line_col,
    location,
    path_uri,
    span_range,
    start_of,
    uri_path,
)
from behgraph.lsp.protocol import AnsweredInvalidParams, BehProtocol
from behgraph.lsp.quickfix import quick_fixes

if TYPE_CHECKING:
    from pygls.server import ServerErrors

GLOBAL_KINDS = frozenset({"type", "group", "const", "port", "param", "export"})
DEBOUNCE_S = 0.015  # a burst of keystrokes is checked once, after its last edit


class BehServer(LanguageServer):
    def __init__(self, impl_names: Iterable[str] | None = None) -> None:
        super().__init__("beh", _version(), protocol_cls=BehProtocol)
        names = frozenset(impl_names) if impl_names is not None else _implementation_names()
        self.impl_names = names or frozenset()
        self.files = OpenFiles(names)
        self.pending: dict[str, asyncio.TimerHandle] = {}

    def report_server_error(self, error: Exception, source: ServerErrors) -> None:
        if isinstance(error, AnsweredInvalidParams):
            return  # the request's own answer carries the error
        super().report_server_error(error, source)

    # ---- checking ---------------------------------------------------------------------------
    def check_now(self, path: str) -> None:
        """Check `path` and every open file that imports it; publish their diagnostics."""
        for affected in self.files.affected_by(path):
            analysis = self.files.check(affected)
            uri = path_uri(affected)
            shown = self.columns().outward(diagnostics_for(analysis), uri)
            self.text_document_publish_diagnostics(
                types.PublishDiagnosticsParams(uri=uri, diagnostics=shown)
            )

    def check_soon(self, path: str) -> None:
        previous = self.pending.pop(path, None)
        if previous is not None:
            previous.cancel()
        loop = asyncio.get_running_loop()
        self.pending[path] = loop.call_later(DEBOUNCE_S, self._run_pending, path)

    def _run_pending(self, path: str) -> None:
        self.pending.pop(path, None)
        self.check_now(path)

    # ---- positions --------------------------------------------------------------------------
    def columns(self) -> ClientColumns:
        """Position conversion for one answer, in the encoding negotiated with the client."""
        return ClientColumns(self.workspace.position_codec, self.text_of)

    def text_of(self, path: str) -> str | None:
        """The text the compiler read as `path`: its open buffer, else the last check's copy."""
        text = self.files.texts.get(path)
        if text is not None:
            return text
        for analysis in self.files.analyses.values():
            if path in analysis.result.sources:
                return analysis.result.sources[path]
        return None

    # ---- queries ----------------------------------------------------------------------------
    def buffer(self, uri: str) -> str | None:
        """The open document's text; None for one never opened (not read from disk, which
        may hold nothing or bytes that are not text)."""
        return self.files.texts.get(uri_path(uri))

    def analysis(self, uri: str) -> Analysis | None:
        return self.files.for_queries(uri_path(uri))

    def occurrence(self, uri: str, position: types.Position) -> tuple[Analysis, Occurrence] | None:
        analysis = self.analysis(uri)
        if analysis is None:
            return None
        line, col = line_col(self.columns().inward(uri, position))
        found = analysis.index.at(analysis.path, line, col)
        return (analysis, found) if found is not None else None

    def indexes_for(self, analysis: Analysis, occurrence: Occurrence) -> list[SymbolIndex]:
        """Where `occurrence`'s symbol may be used: the analysed file and its imports, every
        open file, and for a name declared in a file others import, every .beh file of the
        workspace reading that file."""
        indexes = [analysis.index, *self.files.all_indexes()]
        definition = definition_of(analysis, occurrence)
        if definition is not None and occurrence.symbol.kind in GLOBAL_KINDS:
            indexes += self.files.readers_of(definition.span.file, self.roots(analysis.path))
        return indexes

    def roots(self, path: str) -> list[str]:
        folders = [uri_path(folder.uri) for folder in self.workspace.folders.values()]
        root = self.workspace.root_path
        return folders or ([root] if root else [os.path.dirname(path)])


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("behgraph")
    except PackageNotFoundError:
        return "0"


def _implementation_names() -> frozenset[str] | None:
    try:
        from behgraph.catalogs import implementation_names

        return implementation_names()
    except Exception:  # a broken third-party catalog: implementation names are not checked
        return None


def make_server(impl_names: Iterable[str] | None = None) -> BehServer:
    server = BehServer(impl_names)
    _register(server)
    return server


def _register(server: BehServer) -> None:
    @server.feature(types.TEXT_DOCUMENT_DID_OPEN)
    def did_open(ls: BehServer, params: types.DidOpenTextDocumentParams) -> None:
        path = uri_path(params.text_document.uri)
        ls.files.open(path, params.text_document.text)
        ls.check_now(path)

    @server.feature(types.TEXT_DOCUMENT_DID_CHANGE)
    def did_change(ls: BehServer, params: types.DidChangeTextDocumentParams) -> None:
        document = ls.workspace.get_text_document(params.text_document.uri)
        path = uri_path(params.text_document.uri)
        ls.files.open(path, document.source)
        ls.check_soon(path)

    @server.feature(types.TEXT_DOCUMENT_DID_SAVE)
    def did_save(ls: BehServer, params: types.DidSaveTextDocumentParams) -> None:
        ls.check_soon(uri_path(params.text_document.uri))

    @server.feature(types.TEXT_DOCUMENT_DID_CLOSE)
    def did_close(ls: BehServer, params: types.DidCloseTextDocumentParams) -> None:
        path = uri_path(params.text_document.uri)
        importers = [p for p in ls.files.affected_by(path) if p != path]
        ls.files.close(path)
        for other in importers:  # they now read the file from disk again
            ls.check_now(other)
        ls.text_document_publish_diagnostics(
            types.PublishDiagnosticsParams(uri=params.text_document.uri, diagnostics=[])
        )

    @server.feature(types.TEXT_DOCUMENT_HOVER)
    def hover(ls: BehServer, params: types.HoverParams) -> types.Hover | None:
        analysis = ls.analysis(params.text_document.uri)
        if analysis is None:
            return None
        position = ls.columns().inward(params.text_document.uri, params.position)
        text = hover_text(analysis, *line_col(position))
        if text is None:
            return None
        content = types.MarkupContent(kind=types.MarkupKind.Markdown, value=text)
        return types.Hover(contents=content)

    @server.feature(types.TEXT_DOCUMENT_DEFINITION)
    def definition(ls: BehServer, params: types.DefinitionParams) -> types.Location | None:
        found = ls.occurrence(params.text_document.uri, params.position)
        if found is None:
            return None
        analysis, occurrence = found
        if occurrence.symbol.kind == "import":
            return start_of(occurrence.owner)  # line 0, column 0 in every encoding
        target = definition_of(analysis, occurrence)
        if target is None:
            for index in ls.files.all_indexes():
                target = index.definition(occurrence.symbol)
                if target is not None:
                    break
        if target is None:
            return None
        return ls.columns().outward(location(target.span), params.text_document.uri)

    @server.feature(types.TEXT_DOCUMENT_REFERENCES)
    def find_references(ls: BehServer, params: types.ReferenceParams) -> list[types.Location]:
        found = ls.occurrence(params.text_document.uri, params.position)
        if found is None:
            return []
        analysis, occurrence = found
        indexes = ls.indexes_for(analysis, occurrence)
        include = params.context.include_declaration
        places = [location(o.span) for o in references(occurrence.symbol, indexes, include)]
        return ls.columns().outward(places, params.text_document.uri)

    @server.feature(types.TEXT_DOCUMENT_PREPARE_RENAME)
    def prepare_rename(
        ls: BehServer, params: types.PrepareRenameParams
    ) -> types.PrepareRenamePlaceholder | None:
        found = ls.occurrence(params.text_document.uri, params.position)
        if found is None:
            return None
        analysis, occurrence = found
        try:
            check_rename(analysis, occurrence, None)
        except RenameRefused as refused:
            raise JsonRpcInvalidRequest(str(refused)) from None
        placeholder = types.PrepareRenamePlaceholder(
            range=span_range(occurrence.span), placeholder=occurrence.symbol.name
        )
        return ls.columns().outward(placeholder, params.text_document.uri)

    @server.feature(types.TEXT_DOCUMENT_RENAME, types.RenameOptions(prepare_provider=True))
    def rename(ls: BehServer, params: types.RenameParams) -> types.WorkspaceEdit | None:
        found = ls.occurrence(params.text_document.uri, params.position)
        if found is None:
            return None
        analysis, occurrence = found
        try:
            check_rename(analysis, occurrence, params.new_name)
        except RenameRefused as refused:
            raise JsonRpcInvalidRequest(str(refused)) from None
        changes: dict[str, list[types.TextEdit]] = {}
        indexes = ls.indexes_for(analysis, occurrence)
        for place in references(occurrence.symbol, indexes):
            edit = types.TextEdit(range=span_range(place.span), new_text=params.new_name)
            changes.setdefault(path_uri(place.span.file), []).append(edit)
        return ls.columns().outward(types.WorkspaceEdit(changes=changes), params.text_document.uri)

    @server.feature(
        types.TEXT_DOCUMENT_COMPLETION,
        types.CompletionOptions(trigger_characters=[".", '"', "(", " "]),
    )
    def completion(ls: BehServer, params: types.CompletionParams) -> types.CompletionList:
        analysis = ls.analysis(params.text_document.uri)
        text = ls.buffer(params.text_document.uri)
        items = []
        uri = params.text_document.uri
        if analysis is not None and text is not None:
            line, col = line_col(ls.columns().inward(uri, params.position))
            items = complete(analysis, text, line, col, ls.impl_names)
        return ls.columns().outward(types.CompletionList(is_incomplete=False, items=items), uri)

    @server.feature(types.TEXT_DOCUMENT_DOCUMENT_SYMBOL)
    def symbols(ls: BehServer, params: types.DocumentSymbolParams) -> list[types.DocumentSymbol]:
        analysis = ls.analysis(params.text_document.uri)
        if analysis is None:
            return []
        return ls.columns().outward(document_symbols(analysis), params.text_document.uri)

    @server.feature(types.TEXT_DOCUMENT_SEMANTIC_TOKENS_FULL, LEGEND)
    def tokens(ls: BehServer, params: types.SemanticTokensParams) -> types.SemanticTokens:
        text = ls.buffer(params.text_document.uri)
        units = ls.columns().units
        return types.SemanticTokens(data=semantic_tokens(text, units) if text is not None else [])

    @server.feature(types.TEXT_DOCUMENT_FORMATTING)
    def formatting(
        ls: BehServer, params: types.DocumentFormattingParams
    ) -> list[types.TextEdit] | None:
        text = ls.buffer(params.text_document.uri)
        if text is None:
            return None
        edits = format_document(text, uri_path(params.text_document.uri))
        return ls.columns().outward(edits, params.text_document.uri) if edits else edits

    @server.feature(
        types.TEXT_DOCUMENT_CODE_ACTION,
        types.CodeActionOptions(code_action_kinds=[types.CodeActionKind.QuickFix]),
    )
    def code_actions(ls: BehServer, params: types.CodeActionParams) -> list[types.CodeAction]:
        analysis = ls.analysis(params.text_document.uri)
        uri = params.text_document.uri
        text = ls.buffer(uri)
        if analysis is None or text is None:
            return []
        columns = ls.columns()
        shown = columns.inward_all(list(params.context.diagnostics), uri)
        return columns.outward(quick_fixes(analysis, text, shown), uri)


class OneLineLog(logging.Formatter):
    """pygls's log records as one line each: a malformed message from the client is logged
    with its exception's text, never a traceback (the server answers it and goes on); pygls
    writes some tracebacks into the message itself, after its first line."""

    def format(self, record: logging.LogRecord) -> str:
        first, *_ = record.getMessage().splitlines() or [""]
        text = f"beh lsp: {first}"
        error = record.exc_info[1] if record.exc_info else None
        return text if error is None else f"{text}: {type(error).__name__}: {error}"


def log_in_one_line_each() -> None:
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(OneLineLog())
    handler.setLevel(logging.WARNING)
    for name in ("pygls", "asyncio"):
        logger = logging.getLogger(name)
        logger.handlers = [handler]
        logger.propagate = False


def serve(tcp_port: int | None = None, host: str = "127.0.0.1") -> None:
    log_in_one_line_each()
    server = make_server()
    if tcp_port is not None:
        server.start_tcp(host, tcp_port)
    else:
        server.start_io()


__all__ = ["BehServer", "make_server", "serve"]
