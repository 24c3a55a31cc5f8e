"""Text -> AST: the lark LALR parser with an inline transformer, and syntax diagnostics.

The transformer runs inside the parser (no intermediate parse tree), which keeps parsing cheap.
Bad input of any kind (binary, invalid UTF-8, truncated, deeply nested) becomes a Diagnostic.
"""

from __future__ import annotations

import re
import threading
from bisect import bisect_left
from functools import cache
from importlib.resources import files
from itertools import islice
from typing import Any, Literal, NamedTuple, cast

from lark import Lark, Token, Transformer
from lark.exceptions import UnexpectedCharacters, UnexpectedInput, UnexpectedToken
from lark.lexer import PatternStr

from behgraph.compiler import ast
from behgraph.compiler.diagnostics import Diagnostic, error
from behgraph.compiler.lark_tuning import tune
from behgraph.compiler.schedule import PortClass
from behgraph.compiler.span import Span
from behgraph.compiler.trusted import trusted

MAX_FILE_BYTES = 8 * 1024 * 1024
# lark's LALR parser takes some microseconds a token: a file of more tokens is refused before
# parsing (E006), in one regex pass. The largest legit graph measured (benchmarks/
# compile_scale.py: 10,000 instances, 50,000 edges, 1.8 MB) has 550,000.
MAX_FILE_TOKENS = 600_000
_PARSER_LOCK = threading.Lock()
MAX_EXPRESSION_DEPTH = 100

_TERMINAL_NAMES = {
    "NAME": "a name",
    "INT": "an integer",
    "FLOAT": "a number",
    "STRING": "a string",
    "UNIT": "a unit",
    "PORT_KIND": "`sensor` or `control`",
    "PORT_DIR": "`in` or `out`",
    "ARBITRATION": "`suppressed` or `inhibited`",
    "TIME_UNIT": "`cycles` or `s`",
    "ADD_OP": "`+` or `-`",
    "MUL_OP": "`*` or `/`",
    "INDEX_VAR": "`$i`",
    "$END": "end of file",
}


class _Unit(NamedTuple):
    value: str
    close: Token


class NestingTooDeep(Exception):
    def __init__(self, span: Span) -> None:
        super().__init__("nesting too deep")
        self.span = span


MAX_INT_DIGITS = 19  # int64 has 19 digits; a longer literal is refused where it is evaluated


def _integer(tok: Token) -> int:
    """An INT token's value; beyond MAX_INT_DIGITS digits, the first integer past int64 (the
    evaluator refuses it, E220, at the token): converting 10^10000 digits is slow or fails."""
    digits = str(tok).lstrip("0")
    return int(digits or "0") if len(digits) <= MAX_INT_DIGITS else 2**63


def grammar_text() -> str:
    return files("behgraph.grammar").joinpath("beh.lark").read_text(encoding="utf-8")


Children = list[Any]  # a rule's matched children (the builder's `list` rule hides the builtin)


class AstBuilder(Transformer):
    """Callbacks named after grammar rules; each returns an AST node (or a building block)."""

    def __init__(self) -> None:
        super().__init__(visit_tokens=False)
        self.file = "<string>"
        self._depth: dict[int, int] = {}

    # -- spans --------------------------------------------------------------------------
    def _span(self, first: Any, last: Any) -> Span:
        if isinstance(first, Token):
            line, col = first.line, first.column
        else:
            line, col = first.span.line, first.span.col
        if isinstance(last, Token):
            end_line, end_col = last.end_line, last.end_column
        else:
            end_line, end_col = last.span.end_line, last.span.end_col
        return trusted(
            Span,
            {"file": self.file, "line": line, "col": col, "end_line": end_line, "end_col": end_col},
        )

    def _token_span(self, token: Token) -> Span:
        return trusted(
            Span,
            {
                "file": self.file,
                "line": token.line,
                "col": token.column,
                "end_line": token.end_line,
                "end_col": token.end_column,
            },
        )

    # -- expressions --------------------------------------------------------------------
    def _nest(self, node: Any, *children: Any) -> Any:
        depth = 1 + max((self._depth.get(id(c), 0) for c in children), default=0)
        if depth > MAX_EXPRESSION_DEPTH:
            raise NestingTooDeep(node.span)
        self._depth[id(node)] = depth
        return node

    def number(self, c: Children) -> ast.Number:
        tok = c[0]
        value: int | float
        if tok.type != "INT":
            value = float(tok)
        else:
            value = int(tok) if len(tok) <= MAX_INT_DIGITS else _integer(tok)
        return trusted(
            ast.Number, {"kind": "number", "value": value, "span": self._token_span(tok)}
        )

    def string(self, c: Children) -> ast.String:
        tok = c[0]
        return ast.String(value=_unquote(tok), span=self._token_span(tok))

    def true(self, c: Children) -> ast.Bool:
        return ast.Bool(value=True, span=self._token_span(c[0]))

    def false(self, c: Children) -> ast.Bool:
        return ast.Bool(value=False, span=self._token_span(c[0]))

    def ref(self, c: Children) -> ast.Ref:
        return trusted(ast.Ref, {"kind": "ref", "name": str(c[0]), "span": self._token_span(c[0])})

    def index_var(self, c: Children) -> ast.IndexVar:
        return trusted(ast.IndexVar, {"kind": "index_var", "span": self._token_span(c[0])})

    def list(self, c: Children) -> ast.ListExpr:
        items = [x for x in c if not isinstance(x, Token)]
        return self._nest(ast.ListExpr(items=items, span=self._span(c[0], c[-1])), *items)

    def binop(self, c: Children) -> ast.BinOp:
        left, op, right = c
        # ADD_OP and MUL_OP match exactly BinOp's literals: `+ - * /`
        node = trusted(
            ast.BinOp,
            {
                "kind": "binop",
                "op": str(op),
                "left": left,
                "right": right,
                "span": self._span(left, right),
            },
        )
        depths = self._depth
        depth = 1 + max(depths.get(id(left), 0), depths.get(id(right), 0))
        if depth > MAX_EXPRESSION_DEPTH:
            raise NestingTooDeep(node.span)
        depths[id(node)] = depth
        return node

    def neg(self, c: Children) -> ast.Neg:
        node = ast.Neg(operand=c[1], span=self._span(c[0], c[1]))
        return self._nest(node, c[1])

    def subscript(self, c: Children) -> ast.Subscript:
        base, index = c[0], c[2]
        node = ast.Subscript(base=base, index=index, span=self._span(base, c[3]))
        return self._nest(node, base, index)

    def atom(self, c: Children) -> Any:  # "(" expr ")"
        return self._nest(c[1], c[1])

    # -- small pieces -------------------------------------------------------------------
    def bracket(self, c: Children) -> ast.Bracket:
        tok = c[1]
        value: int | str = _integer(tok) if tok.type == "INT" else str(tok)
        return trusted(ast.Bracket, {"value": value, "span": self._span(c[0], c[2])})

    def unit(self, c: Children) -> _Unit:
        return _Unit(str(c[1]), c[2])

    def type_ref(self, c: Children) -> ast.TypeRef:
        name = c[0]
        dims = [x for x in c[1:] if isinstance(x, ast.Bracket)]
        unit = c[-1] if isinstance(c[-1], _Unit) else None
        last = unit.close if unit else (dims[-1] if dims else name)
        return ast.TypeRef(
            name=str(name),
            dims=dims,
            unit=unit.value if unit else None,
            span=self._span(name, last),
        )

    def slot(self, c: Children) -> ast.Slot:
        return ast.Slot(name=str(c[0]), span=self._token_span(c[0]))

    # -- file-level statements ----------------------------------------------------------
    def import_stmt(self, c: Children) -> ast.Import:
        return ast.Import(path=_unquote(c[1]), span=self._span(c[0], c[-1]))

    def rate_stmt(self, c: Children) -> ast.RateStmt:
        return ast.RateStmt(hz=c[1].value, span=self._span(c[0], c[-1]))

    def every(self, c: Children) -> ast.RateSpec:
        return ast.RateSpec(kind="every", value=c[1].value, span=self._span(c[0], c[1]))

    def at_hz(self, c: Children) -> ast.RateSpec:
        return ast.RateSpec(kind="hz", value=c[1].value, span=self._span(c[0], c[2]))

    def level_item(self, c: Children) -> ast.LevelDecl:
        rate = c[1] if len(c) > 1 else None
        return ast.LevelDecl(name=str(c[0]), rate=rate, span=self._span(c[0], c[-1]))

    def levels_stmt(self, c: Children) -> ast.LevelsStmt:
        levels = [x for x in c if isinstance(x, ast.LevelDecl)]
        return ast.LevelsStmt(levels=levels, span=self._span(c[0], c[-1]))

    def const_decl(self, c: Children) -> ast.ConstDecl:
        return ast.ConstDecl(name=str(c[1]), value=c[3], span=self._span(c[0], c[-1]))

    # -- types ----------------------------------------------------------------------------
    def impl_decl(self, c: Children) -> ast.ImplDecl:
        return ast.ImplDecl(name=_unquote(c[1]), span=self._span(c[0], c[-1]))

    def param_decl(self, c: Children) -> ast.ParamDecl:
        default = c[5] if len(c) > 5 else None
        return ast.ParamDecl(
            name=str(c[1]), type=c[3], default=default, span=self._span(c[0], c[-1])
        )

    def port_decl(self, c: Children) -> ast.PortDecl:
        optional = c[0].type == "OPTIONAL"
        kind, direction, name = c[1:4] if optional else c[0:3]
        rest = c[4:] if optional else c[3:]
        size = rest[0] if isinstance(rest[0], ast.Bracket) else None
        type_ref = next(x for x in rest if isinstance(x, ast.TypeRef))
        return ast.PortDecl(
            name=str(name),
            port_class=PortClass(f"{kind}_{direction}"),
            size=size,
            type=type_ref,
            optional=optional,
            span=self._span(c[0], c[-1]),
        )

    def _type_decl(self, c: Children, is_plant: bool) -> ast.BehaviourDecl:
        members = c[3:-1]
        return ast.BehaviourDecl(
            name=str(c[1]),
            is_plant=is_plant,
            impls=[m for m in members if isinstance(m, ast.ImplDecl)],
            params=[m for m in members if isinstance(m, ast.ParamDecl)],
            ports=[m for m in members if isinstance(m, ast.PortDecl)],
            span=self._span(c[0], c[-1]),
            name_span=self._token_span(c[1]),
        )

    def behaviour_decl(self, c: Children) -> ast.BehaviourDecl:
        return self._type_decl(c, is_plant=False)

    def plant_decl(self, c: Children) -> ast.BehaviourDecl:
        return self._type_decl(c, is_plant=True)

    # -- groups ---------------------------------------------------------------------------
    def export_stmt(self, c: Children) -> ast.ExportStmt:
        targets = [x for x in c if isinstance(x, ast.Endpoint)]
        return ast.ExportStmt(name=str(c[1]), targets=targets, span=self._span(c[0], c[-1]))

    def group_decl(self, c: Children) -> ast.GroupDecl:
        group = ast.GroupDecl(
            name=str(c[1]), span=self._span(c[0], c[-1]), name_span=self._token_span(c[1])
        )
        for member in c[3:-1]:
            _add_body_member(group, member)
        return group

    # -- instances, edges, arbiters -------------------------------------------------------
    def arg(self, c: Children) -> ast.Arg:
        return trusted(ast.Arg, {"name": str(c[0]), "value": c[2], "span": self._span(c[0], c[2])})

    def instance_stmt(self, c: Children) -> ast.InstanceStmt:
        name = c[0]
        size = c[1] if isinstance(c[1], ast.Bracket) else None
        type_tok = c[3] if size is not None else c[2]
        args = []
        level_tok: Token | None = None
        rate = None
        for x in c[4:-1]:  # `(`, the arguments and commas, `)`, then `at` LEVEL and its rate
            kind = type(x)
            if kind is ast.Arg:
                args.append(x)
            elif kind is ast.RateSpec:
                rate = x
            elif x.type == "NAME":  # the only name token after the `(`: the level's
                level_tok = x
        return trusted(
            ast.InstanceStmt,
            {
                "name": str(name),
                "size": size,
                "type_name": str(type_tok),
                "type_span": self._token_span(type_tok),
                "args": args,
                "level": str(level_tok) if level_tok is not None else None,
                "level_span": self._token_span(level_tok) if level_tok is not None else None,
                "rate": rate,
                "span": self._span(name, c[-1]),
            },
        )

    def endpoint(self, c: Children) -> ast.Endpoint:
        instance = c[0]
        if len(c) == 3:  # the common `name.port`: three tokens
            port = c[2]
            span = {
                "file": self.file,
                "line": instance.line,
                "col": instance.column,
                "end_line": port.end_line,
                "end_col": port.end_column,
            }
            return trusted(
                ast.Endpoint,
                {
                    "instance": str(instance),
                    "instance_index": None,
                    "port": str(port),
                    "port_index": None,
                    "span": trusted(Span, span),
                },
            )
        i = 1
        instance_index = None
        if isinstance(c[i], ast.Bracket):
            instance_index = c[i]
            i += 1
        port = c[i + 1]
        port_index = c[i + 2] if len(c) > i + 2 else None
        return trusted(
            ast.Endpoint,
            {
                "instance": str(instance),
                "instance_index": instance_index,
                "port": str(port),
                "port_index": port_index,
                "span": self._span(instance, c[-1]),
            },
        )

    def delayed(self, c: Children) -> Token:
        return c[0]

    def timeout(self, c: Children) -> ast.TimeoutSpec:
        return ast.TimeoutSpec.model_validate(
            {"value": c[1].value, "unit": str(c[2]), "span": self._span(c[0], c[2])}
        )

    def arbitration(self, c: Children) -> ast.Arbitration:
        kind: Literal["suppress", "inhibit"] = (
            "suppress" if str(c[0]) == "suppressed" else "inhibit"
        )
        timeout = c[3] if len(c) > 3 else None
        return ast.Arbitration(kind=kind, by=c[2], timeout=timeout, span=self._span(c[0], c[-1]))

    def edge_stmt(self, c: Children) -> ast.EdgeStmt:
        delayed = None
        arbitrations = []
        for x in c[3:-1]:
            if isinstance(x, Token):
                delayed = x
            else:
                arbitrations.append(x)
        return trusted(
            ast.EdgeStmt,
            {
                "src": c[0],
                "dst": c[2],
                "delayed": delayed is not None,
                "delayed_span": self._token_span(delayed) if delayed is not None else None,
                "arbitrations": arbitrations,
                "span": self._span(c[0], c[-1]),
            },
        )

    def table_edge(self, c: Children) -> ast.TableEdge:
        names = [t for t in c[2:] if isinstance(t, Token) and t.type == "NAME"]
        *variables, table = names
        return ast.TableEdge(
            bound=[ast.BoundName(name=str(t), span=self._token_span(t)) for t in variables],
            table=str(table),
            table_span=self._token_span(table),
            edge=c[-1],
            span=self._span(c[0], c[-1]),
        )

    def priority_decl(self, c: Children) -> ast.PriorityDecl:
        size = c[2] if isinstance(c[2], ast.Bracket) else None
        rest = c[4:] if size is not None else c[3:]
        return ast.PriorityDecl.model_validate(
            {
                "name": str(c[1]),
                "size": size,
                "port_class": str(rest[0]),
                "type": rest[1],
                "slots": [x for x in rest if isinstance(x, ast.Slot)],
                "span": self._span(c[0], c[-1]),
            }
        )

    # -- the file -------------------------------------------------------------------------
    def start(self, c: Children) -> ast.Module:
        module = ast.Module(file=self.file)
        for stmt in c:
            _add_body_member(module, stmt)
        return module


# the list of a Module or GroupDecl that holds each kind of statement (the grammar only
# produces the kinds each may hold)
_STATEMENT_LISTS: dict[type, str] = {
    ast.InstanceStmt: "instances",
    ast.EdgeStmt: "edges",
    ast.TableEdge: "table_edges",
    ast.PriorityDecl: "priorities",
    ast.ParamDecl: "params",
    ast.ExportStmt: "exports",
    ast.Import: "imports",
    ast.RateStmt: "rates",
    ast.LevelsStmt: "levels",
    ast.ConstDecl: "consts",
    ast.BehaviourDecl: "behaviours",
    ast.GroupDecl: "groups",
}


def _add_body_member(body: ast.Body, member: Any) -> None:
    getattr(body, _STATEMENT_LISTS[type(member)]).append(member)


def _unquote(token: Token) -> str:
    body = str(token)[1:-1]
    if "\\" not in body:
        return body
    out: list[str] = []
    chars = iter(body)
    for ch in chars:
        if ch == "\\":
            nxt = next(chars, "")
            out.append({"n": "\n", "t": "\t"}.get(nxt, nxt))
        else:
            out.append(ch)
    return "".join(out)


@cache
def _parser() -> tuple[Lark, AstBuilder]:
    return ast_parser("start")


@cache
def _expression_parser() -> tuple[Lark, AstBuilder]:
    """The grammar started at `expr`: built only when an override's value is parsed."""
    return ast_parser("expr")


def ast_parser(start: str = "start", tuned: bool = True) -> tuple[Lark, AstBuilder]:
    """The LALR parser of the grammar from rule `start`, building the AST as it parses; driven
    by compiler/lark_tuning.py unless `tuned` is False (lark's own loop, which
    tests/test_lark_tuning.py compares it with)."""
    builder = AstBuilder()
    parser = Lark(
        grammar_text(),
        parser="lalr",
        lexer="contextual",
        keep_all_tokens=True,
        transformer=builder,
        maybe_placeholders=False,
        start=start,
    )
    if tuned:
        tune(parser)
    return parser, builder


def parse_expression(
    text: str, path: str, line: int, col: int
) -> tuple[ast.Expr | None, Diagnostic | None]:
    """One expression written at `path:line:col` (an override's value on the command line):
    its spans and its syntax error, if any, point into that line."""
    source = "\n" * (line - 1) + " " * (col - 1) + text
    parser, builder = _expression_parser()
    with _PARSER_LOCK:
        builder.file = path
        outcome = _attempt(parser, builder, source, source, path)
    if isinstance(outcome, _Failure):
        return None, outcome.diagnostic
    return cast(ast.Expr, outcome), None


@cache
def tree_parser() -> Lark:
    """The same grammar building a plain lark tree (the benchmark's bare-parse baseline)."""
    return Lark(grammar_text(), parser="lalr", lexer="contextual")


def decode_source(data: bytes, path: str) -> tuple[str | None, Diagnostic | None]:
    """Bytes -> text, or the diagnostic saying why the bytes are not a .beh file."""
    if len(data) > MAX_FILE_BYTES:
        return None, error(
            "E006",
            f"file is too large (more than {MAX_FILE_BYTES} bytes)",
            Span(file=path, line=1, col=1, end_line=1, end_col=1),
            hint=f"a .beh file may hold at most {MAX_FILE_BYTES} bytes",
        )
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        return None, _not_text(data, exc.start, path, "is not valid UTF-8")
    nul = text.find("\0")
    if nul >= 0:
        return None, _not_text(data, len(text[:nul].encode()), path, "contains a NUL byte")
    return text.removeprefix("\ufeff"), None


def _not_text(data: bytes, offset: int, path: str, why: str) -> Diagnostic:
    line = data.count(b"\n", 0, offset) + 1
    col = offset - (data.rfind(b"\n", 0, offset) + 1) + 1
    span = Span(file=path, line=line, col=col, end_line=line, end_col=col + 1)
    return error(
        "E004",
        f"file {why} (byte {offset})",
        span,
        hint="a .beh file is UTF-8 text; is this a binary file?",
    )


def parse_text(text: str, path: str) -> tuple[ast.Module | None, list[Diagnostic]]:
    """Parse one file's text. On syntax errors returns (None, [one diagnostic per broken
    statement, at most MAX_SYNTAX_ERRORS])."""
    if len(text) > MAX_FILE_BYTES:
        return None, [
            error(
                "E006",
                f"file is too large ({len(text)} characters)",
                Span(file=path, line=1, col=1, end_line=1, end_col=1),
            )
        ]
    module, problems, _ = parse_recovering(text, path)
    return module, problems


def parse_recovering(
    text: str, path: str
) -> tuple[ast.Module | None, list[Diagnostic], str | None]:
    """`parse_text`, and for a file with syntax errors the text with its broken statements
    blanked out (every position kept) if the rest parses: what can still be checked while a
    line is half typed (an editor's diagnostics); else None."""
    if len(text) > MAX_FILE_BYTES:
        module, problems = parse_text(text, path)
        return module, problems, None
    too_many = _too_many_tokens(text, path)
    if too_many is not None:
        return None, [too_many], None
    with _PARSER_LOCK:  # one parser, one transformer holding the file being parsed
        return _parse_locked(text, path)


# About one match per token of the grammar (comments and strings one each, `->` one).
_ROUGH_TOKEN = re.compile(
    r'"(?:[^"\\\n\r]|\\.)*"?'  # a string (or an unterminated one, to its line's end)
    r"|//[^\n]*|/\*[\s\S]*?(?:\*/|\Z)"  # comments
    r"|->|\d[\w.]*|\$?\w+|\S"
)


def _too_many_tokens(text: str, path: str) -> Diagnostic | None:
    """E006 at the first token past MAX_FILE_TOKENS, if the file has that many."""
    if len(text) <= MAX_FILE_TOKENS or _ROUGH_TOKEN.subn("", text)[1] <= MAX_FILE_TOKENS:
        return None
    past = next(islice(_ROUGH_TOKEN.finditer(text), MAX_FILE_TOKENS, None))
    line = text.count("\n", 0, past.start()) + 1
    col = past.start() - (text.rfind("\n", 0, past.start()) + 1) + 1
    return error(
        "E006",
        f"file has too many tokens (more than {MAX_FILE_TOKENS})",
        _point(path, line, col),
        label=f"token {MAX_FILE_TOKENS + 1}",
        hint="split the graph into files joined by `import`, "
        "or name repeated values with constants",
    )


class _Failure(NamedTuple):
    """A parse that stopped: its diagnostic, the text offset it stopped at, and whether the
    statements after it can still be checked."""

    diagnostic: Diagnostic
    offset: int
    recoverable: bool


_LONE_CR = re.compile(r"\r(?!\n)")


def _parse_locked(text: str, path: str) -> tuple[ast.Module | None, list[Diagnostic], str | None]:
    # A lone `\r` ends a line as `\n` and `\r\n` do; replaced one for one, offsets are kept.
    text = _LONE_CR.sub("\n", text)
    parser, builder = _parser()
    builder.file = path
    outcome = _attempt(parser, builder, text, text, path)
    if not isinstance(outcome, _Failure):
        return outcome, [], None
    found, rest = _recover(parser, builder, text, path, outcome)
    return None, found, rest


def _attempt(
    parser: Lark, builder: AstBuilder, source: str, text: str, path: str
) -> ast.Module | _Failure:
    """Parse `source` (`text` with broken statements blanked out); messages quote `text`."""
    builder._depth = {}
    try:
        # lark types parse() as returning a Tree; with the builder as its transformer it
        # returns what `AstBuilder.start` builds
        return cast(ast.Module, parser.parse(source))
    except NestingTooDeep as exc:
        diag = error(
            "E005",
            "expression nested too deeply",
            exc.span,
            hint=f"at most {MAX_EXPRESSION_DEPTH} levels of nesting; "
            "use constants to name the parts",
        )
        return _Failure(diag, len(text), recoverable=False)
    except UnexpectedInput as exc:
        offset = _error_offset(exc, text)
        diag = _syntax_error(exc, text, path, parser)
        recoverable = (
            diag.code in ("E001", "E002")
            and not text.startswith("/*", offset)
            and not _misplaced_brace(exc)
        )
        return _Failure(diag, offset, recoverable)
    except RecursionError:
        span = Span(file=path, line=1, col=1, end_line=1, end_col=1)
        return _Failure(error("E005", "input nested too deeply", span), len(text), False)
    finally:
        builder._depth = {}


def _misplaced_brace(exc: UnexpectedInput) -> bool:
    """A `{` where none fits, or something else where a `{` must come (a misplaced `}` shows
    as a member outside a body instead)."""
    if not isinstance(exc, UnexpectedToken):
        return False
    return exc.token.type == "LBRACE" or "LBRACE" in exc.expected


def _error_offset(exc: UnexpectedInput, text: str) -> int:
    if isinstance(exc, UnexpectedToken):
        if exc.token.type == "$END":
            return len(text)
        return exc.token.start_pos or 0
    return exc.pos_in_stream or 0


# -- recovery: blank out the broken statement and parse again ---------------------------------
MAX_SYNTAX_ERRORS = 20
_GAP = re.compile(r"(?:\s+|//[^\n]*|/\*[\s\S]*?\*/)*")
_DELIMITER = re.compile(r'//[^\n]*|/\*[\s\S]*?\*/|"(?:[^"\\\n\r]|\\.)*"|[{};]')


class _Region(NamedTuple):
    top_start: int  # where the top-level statement holding the broken one starts
    start: int
    end: int  # the broken statement is text[start:end]


def _recover(
    parser: Lark, builder: AstBuilder, text: str, path: str, first: _Failure
) -> tuple[list[Diagnostic], str | None]:
    """The first syntax error and those after it in independent statements.

    Each broken statement (from the previous `;`, `{` or `}` to its own `;`, or through its
    `{...}` block; through the next statement too when the unexpected token is a `;`, which may
    have cut it in two) is replaced by spaces, keeping every position, and the file is parsed
    again. An error that does not lie beyond the blanked statement, or lies at its very first
    token after it, is a follow-on and not reported. Statement boundaries cannot be trusted,
    and recovery stops, with unbalanced braces, a `{` where none fits (or none where one must
    be), or a member (`param`, `sensor`, …) outside any body (a `}` closed a body too early).
    Also returns the text with every broken statement blanked if that parses, else None.
    """
    found = [first.diagnostic]
    delimiters = _delimiters(text)
    if not first.recoverable or not _balanced(delimiters):
        return found, None
    source, failure = text, first
    kept = text  # only the broken statements blanked
    while failure.recoverable:
        region = _broken_statement(delimiters, failure.offset)
        if region is None or _member_outside_body(text, region):
            break
        if text.startswith(";", failure.offset):  # a stray `;` may have cut it in two
            rest = _broken_statement(delimiters, region.end)
            region = region._replace(end=rest.end) if rest else region
        source = _blank(source, 0, region.top_start)
        source = _blank(source, region.start, region.end)
        kept = _blank(kept, region.start, region.end)
        outcome = _attempt(parser, builder, source, text, path)
        if not isinstance(outcome, _Failure):
            return found, kept
        if outcome.offset < max(region.end, failure.offset + 1):
            break
        failure = outcome
        if outcome.offset == _first_token(text, region.end):
            continue  # the statement right after a broken one broken at once: a follow-on
        after = _broken_statement(delimiters, outcome.offset)
        if after is not None and _member_outside_body(text, after):
            break  # a `}` closed a body too early: what follows cannot be trusted
        if len(found) == MAX_SYNTAX_ERRORS:
            last = found[-1]
            note = f"further syntax errors not shown (at most {MAX_SYNTAX_ERRORS} per file)"
            found[-1] = last.model_copy(update={"notes": [*last.notes, note]})
            break
        found.append(outcome.diagnostic)
    return found, None


_MEMBER = re.compile(r"(?:impl|param|sensor|control|optional|export)\b")


def _member_outside_body(text: str, region: _Region) -> bool:
    """A type or group member at the top level: a `}` probably closed its body too early."""
    top_level = region.top_start == region.start
    return top_level and _MEMBER.match(text, _first_token(text, region.start)) is not None


def _first_token(text: str, offset: int) -> int:
    """Where the first token at or after `offset` starts (whitespace and comments skipped)."""
    gap = _GAP.match(text, offset)
    return gap.end() if gap else offset


def _delimiters(text: str) -> list[tuple[int, str]]:
    """Offsets of `;`, `{` and `}` outside comments and strings."""
    return [(m.start(), m.group()) for m in _DELIMITER.finditer(text) if len(m.group()) == 1]


def _balanced(delimiters: list[tuple[int, str]]) -> bool:
    depth = 0
    for _, char in delimiters:
        depth += {"{": 1, "}": -1}.get(char, 0)
        if depth < 0:
            return False
    return depth == 0


def _broken_statement(delimiters: list[tuple[int, str]], offset: int) -> _Region | None:
    """The statement around `offset`, or None if it runs to the end of the file."""
    after = bisect_left(delimiters, (offset, ""))  # the first delimiter at or after the error
    if after == len(delimiters):
        return None
    opened: list[int] = []  # offsets of the `{` enclosing the error
    start = top_start = 0
    for pos, char in delimiters[:after]:
        if char == "{":
            opened.append(pos)
        elif char == "}":
            opened.pop()
        start = pos + 1
        if not opened:
            top_start = start
    end = _statement_end(delimiters[after:], depth=len(opened))
    if end is None or end <= start:
        return None
    return _Region(top_start, start, end)


def _statement_end(following: list[tuple[int, str]], depth: int) -> int | None:
    """Just past the `;` or `{...}` block ending a statement, or at the `}` closing its body."""
    nested = 0
    for pos, char in following:
        if char == "{":
            nested += 1
        elif char == "}":
            if nested == 0:
                return pos if depth > 0 else None
            nested -= 1
            if nested == 0:
                return pos + 1
        elif nested == 0:
            return pos + 1
    return None


def _blank(text: str, start: int, end: int) -> str:
    """`text` with `text[start:end]` made spaces, its newlines kept (positions stay put)."""
    if end <= start:
        return text
    gap = re.sub(r"[^\n]", " ", text[start:end])
    return text[:start] + gap + text[end:]


def _syntax_error(exc: UnexpectedInput, text: str, path: str, parser: Lark) -> Diagnostic:
    if isinstance(exc, UnexpectedToken) and exc.token.type == "$END":
        line, col = _end_position(text)
        expected = _expected(_acceptable(exc), parser)
        return error(
            "E003",
            "unexpected end of file",
            _point(path, line, col),
            label="the file ends here",
            hint=f"expected {expected}",
        )
    if isinstance(exc, UnexpectedToken) and exc.token.type == "UNIT" and "UNIT" not in exc.expected:
        # the lexer's fallback matched the permissive unit pattern: a token of the language
        # where none fits, or really a bad character
        tok = exc.token
        word = _LANGUAGE_TOKEN.match(text, tok.start_pos or 0)
        if word is None or text.startswith("/*", tok.start_pos or 0):
            return _bad_character(text, tok.start_pos or 0, path, tok.line, tok.column)
        kind = "NAME" if word.group()[0].isalpha() or word.group()[0] == "_" else "OTHER"
        start, line, column = tok.start_pos or 0, tok.line or 1, tok.column or 1
        end = column + len(word.group())
        tok = Token(kind, word.group(), start, line, column, line, end, start + len(word.group()))
        meant = _character_hint(word.group()[0], text[max(0, start - 40) : start])
        return _unexpected_token(
            tok, exc.expected, path, parser, None if meant == _GENERIC_HINT else meant
        )
    if isinstance(exc, UnexpectedToken):
        return _unexpected_token(exc.token, exc.expected, path, parser)
    assert isinstance(exc, UnexpectedCharacters) and exc.pos_in_stream is not None
    return _bad_character(text, exc.pos_in_stream, path, exc.line, exc.column)


# What can start a token of the language (the rest is E002, "not part of the language").
_LANGUAGE_TOKEN = re.compile(r"[A-Za-z_]\w*|\d[\w.]*|->|[-+*/=>.,:\[\]{}$]")


def _acceptable(exc: UnexpectedToken) -> set[str]:
    """The terminals the parser really accepts here: the LALR tables merge the lookaheads of
    states shared by several bodies (a `param` ends a behaviour's or a group's member), so
    `exc.expected` may name terminals that fail one reduction later."""
    try:
        accepted = set(exc.interactive_parser.accepts())
    except Exception:  # the interactive parser is a refinement; the plain set is correct too
        return set(exc.expected)
    return accepted - {"$END"} or set(exc.expected)


def _unexpected_token(
    tok: Token, expected: set[str], path: str, parser: Lark, hint: str | None = None
) -> Diagnostic:
    line, col = tok.line or 1, tok.column or 1  # lark leaves them unset only on $END
    end_line, end_col = tok.end_line or line, tok.end_column or col + 1
    span = Span(file=path, line=line, col=col, end_line=end_line, end_col=end_col)
    shown = _shorten(str(tok))
    return error(
        "E001",
        f"unexpected `{shown}`",
        span,
        label=f"expected {_expected(expected, parser)}",
        hint=hint or _token_hint(tok, expected),
    )


def _bad_character(text: str, pos: int, path: str, line: int, col: int) -> Diagnostic:
    rest = text[pos : pos + 2]
    span = _point(path, line, col)
    if rest == "/*":
        return error(
            "E002",
            "unterminated block comment",
            span,
            label="opened here",
            hint="close it with `*/`",
        )
    escape = _bad_escape(text, pos) if rest.startswith('"') else None
    if escape is not None:
        at = col + escape - pos  # the escape is on the quote's line
        return error(
            "E002",
            f"unknown escape `{_shorten(text[escape : escape + 2])}` in a string",
            Span(file=path, line=line, col=at, end_line=line, end_col=at + 2),
            label="not an escape",
            hint='a string knows `\\"`, `\\\\`, `\\n` and `\\t`; write `\\\\` for a backslash',
        )
    if rest.startswith('"'):
        return error(
            "E002",
            "unterminated string",
            span,
            label="opened here",
            hint='close it with `"` on the same line',
        )
    char = text[pos : pos + 1]
    shown = repr(char)[1:-1] if not char.isprintable() else char
    return error(
        "E002",
        f"unexpected character `{shown}`",
        span,
        label="not part of the language",
        hint=_character_hint(char, text[max(0, pos - 40) : pos]),
    )


def _bad_escape(text: str, quote: int) -> int | None:
    """Where the string opened at `quote` has its first backslash escape the language does not
    know, on the quote's line; None if it has none (it is unterminated)."""
    pos = quote + 1
    while pos < len(text) and text[pos] not in '"\n\r':
        if text[pos] == "\\":
            after = text[pos + 1 : pos + 2]
            if after in ("", "\n", "\r"):  # a backslash ending the line: unterminated
                return None
            if after not in ('"', "\\", "n", "t"):
                return pos
            pos += 1
        pos += 1
    return None


_POSITIVE_AFTER = {
    "rate": "a base rate is a positive number: `rate 100 Hz;`",
    "at": "a rate is a positive number: `at 50 Hz` or `at every 2`",
    "every": "a divisor is a positive integer: `every 2`",
    "for": "a timeout is a positive number: `for 3 cycles` or `for 0.05 s`",
}


def _character_hint(char: str, before: str) -> str:
    """What the writer most likely meant, judged from the character and what precedes it."""
    if char == "-":
        words = re.findall(r"[A-Za-z_]+", before)
        if words and words[-1] in _POSITIVE_AFTER and before.rstrip().endswith(words[-1]):
            return _POSITIVE_AFTER[words[-1]]
    inner = re.search(r"([A-Za-z_]\w*)(?:\[[^\]]*\])?\.([A-Za-z_]\w*)$", before)
    if char == "." and inner:
        group, member = inner.groups()
        return (
            f"an endpoint is `instance.port`; to reach a port of `{member}` inside the group "
            f"instance `{group}`, export it from the group (`export NAME = {member}.PORT;`) "
            f"and connect `{group}.NAME`"
        )
    if char.isalpha() and not char.isascii():
        return "names are ASCII letters (a-z, A-Z), digits and `_`"
    return _GENERIC_HINT


_GENERIC_HINT = "names are letters, digits and `_`; statements end with `;`"


def _token_hint(tok: Token, expected: set[str]) -> str:
    if "SEMICOLON" in expected:
        return "did you forget a `;` at the end of the previous statement?"
    if tok.type == "NAME" and "PORT_KIND" in expected:
        return "a port is declared as `sensor in NAME: TYPE;` (or sensor out, control in/out)"
    return "see docs/language.md for the syntax of each statement"


def _expected(names: set[str], parser: Lark) -> str:
    shown: list[str] = []
    for name in sorted(names):
        if name in _TERMINAL_NAMES:
            shown.append(_TERMINAL_NAMES[name])
            continue
        try:
            pattern = parser.get_terminal(name).pattern
        except KeyError:
            shown.append(name)
            continue
        shown.append(f"`{pattern.value}`" if isinstance(pattern, PatternStr) else name.lower())
    shown = sorted(set(shown))
    if len(shown) > 8:
        return "one of " + ", ".join(shown[:8]) + ", …"
    if len(shown) == 1:
        return shown[0]
    return "one of " + ", ".join(shown)


def _shorten(text: str, limit: int = 30) -> str:
    text = text.replace("\n", "\\n")
    return text if len(text) <= limit else text[: limit - 1] + "…"


def _end_position(text: str) -> tuple[int, int]:
    line = text.count("\n") + 1
    col = len(text) - (text.rfind("\n") + 1) + 1
    return line, col


def _point(path: str, line: int, col: int) -> Span:
    return Span(file=path, line=line, col=col, end_line=line, end_col=col + 1)
