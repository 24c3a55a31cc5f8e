"""lark tuned for speed (compiler/lark_tuning.py) lexes and parses exactly as lark does."""

from __future__ import annotations

import random
from functools import cache
from pathlib import Path
from typing import Any

import pytest
from lark import Lark, Token, Tree
from lark.exceptions import UnexpectedInput

from behgraph.compiler import ast
from behgraph.compiler.lark_tuning import TunedParser, tune
from behgraph.compiler.parse import AstBuilder, _attempt, _parser, ast_parser, grammar_text

ROOT = Path(__file__).resolve().parents[1]


def _is_text(path: Path) -> bool:
    """Files the lexer sees: the bad corpus also holds non-UTF-8 bytes, refused before lexing."""
    try:
        path.read_text(encoding="utf-8")
    except (UnicodeDecodeError, OSError):
        return False
    return True


SOURCES = sorted(
    p
    for g in ("graphs/**/*.beh", "examples/**/*.beh", "tests/**/*.beh")
    for p in ROOT.glob(g)
    if _is_text(p)
)
# what a mutation inserts: pieces of the language, and characters the grammar has no use for
PIECES = [
    *'abz09_.;:,()[]{}"/*-+>=$ \n\t\r\\@é',
    "//",
    "/*",
    "*/",
    "->",
    "sensor",
    "in",
    "at",
    "every",
    "Hz",
    "for",
    "s",
    "cycles",
    "plant",
    "1.5e3",
    "$i",
    "delayed",
    "group",
]


def _lark(tuned: bool) -> Lark:
    parser = Lark(grammar_text(), parser="lalr", lexer="contextual", keep_all_tokens=True)
    if tuned:
        tune(parser)
    return parser


STOCK, TUNED = _lark(False), _lark(True)


def _texts() -> list[str]:
    texts = []
    for path in SOURCES:
        try:
            texts.append(path.read_text(encoding="utf-8"))
        except (UnicodeDecodeError, OSError):
            continue
    return texts


def _mutants(count: int, seed: int) -> list[str]:
    """Shipped files (a 3,000-character window of the long ones) with a few characters
    deleted or inserted: mostly syntax errors of every kind, at every kind of place."""
    rng = random.Random(seed)
    texts = _texts()
    out = []
    for _ in range(count):
        text = rng.choice(texts)
        if len(text) > 3000:
            start = rng.randrange(len(text) - 3000)
            text = text[start : start + 3000]
        chars = list(text)
        for _ in range(rng.randint(1, 4)):
            at = rng.randrange(len(chars) + 1)
            if rng.random() < 0.4 and chars:
                del chars[min(at, len(chars) - 1)]
            else:
                chars.insert(at, rng.choice(PIECES))
        out.append("".join(chars))
    return out


def _outcome(parser: Lark, text: str) -> Any:
    """Every token of the tree with its type and position, or the error with its position, its
    token and what was expected."""
    try:
        return _shape(parser.parse(text))
    except RecursionError:
        return "too deep"
    except UnexpectedInput as exc:
        token = getattr(exc, "token", None)
        return (
            type(exc).__name__,
            exc.line,
            exc.column,
            getattr(exc, "pos_in_stream", None),
            _token(token) if isinstance(token, Token) else None,
            sorted(getattr(exc, "expected", None) or getattr(exc, "allowed", None) or []),
        )


def _shape(node: Tree | Token) -> Any:
    if isinstance(node, Token):
        return _token(node)
    return (str(node.data), [_shape(child) for child in node.children])


def _token(token: Token) -> tuple[Any, ...]:
    return (
        token.type,
        str(token),
        token.start_pos,
        token.line,
        token.column,
        token.end_line,
        token.end_column,
        token.end_pos,
    )


@pytest.mark.parametrize("path", SOURCES, ids=[p.name for p in SOURCES])
def test_shipped_files_give_the_same_tree(path: Path) -> None:
    text = path.read_text(encoding="utf-8")
    assert _outcome(TUNED, text) == _outcome(STOCK, text)


@pytest.mark.parametrize("seed", range(4))
def test_mutants_give_the_same_tree_or_the_same_error(seed: int) -> None:
    mutants = _mutants(300, seed)
    differing = [m for m in mutants if _outcome(TUNED, m) != _outcome(STOCK, m)]
    assert differing == []
    errors = [m for m in mutants if str(_outcome(STOCK, m)[0]).startswith("Unexpected")]
    assert len(errors) > 100  # the mutants do exercise the error paths


@pytest.mark.parametrize(
    "text",
    [
        "",
        "   \n",
        "// only a comment",
        "/* open",
        'const S = "open;',
        "rate 1 Hz;\r\n\r\n",
        "x = T() at l; @",
        "const A = 1;\n/* a\nb */ const B = 2.5e3 ;",
        "plant.r->f.x;",
        "behaviour B { sensor in in: float (m/s^2); }",
        "x.p -> y.q suppressed by z.r for 3 s;",
    ],
)
def test_edge_texts_give_the_same_tree_or_the_same_error(text: str) -> None:
    assert _outcome(TUNED, text) == _outcome(STOCK, text)


def test_the_compiler_parser_is_the_tuned_one() -> None:
    """Every parser state lexes in the tuned loop (none is left to lark's)."""
    parser, _ = _parser()
    tuned = parser.parser.parser.parser
    assert isinstance(tuned, TunedParser)
    assert tuned.scanners and all(s is not None for s in tuned.scanners.values())


def _builder_outcome(tuned: bool, text: str) -> Any:
    """What the compiler's own parse makes of `text` (its AST builder as the transformer):
    the module as JSON, or the syntax error's diagnostic and where parsing stopped."""
    parser, builder = _ast_parsers()[tuned]
    outcome = _attempt(parser, builder, text, text, "t.beh")
    if isinstance(outcome, ast.Module):
        return outcome.model_dump_json()
    return (outcome.diagnostic.model_dump_json(), outcome.offset, outcome.recoverable)


@cache
def _ast_parsers() -> dict[bool, tuple[Lark, AstBuilder]]:
    parsers = {}
    for tuned in (False, True):
        parser, builder = ast_parser(tuned=tuned)
        builder.file = "t.beh"
        parsers[tuned] = (parser, builder)
    return parsers


@pytest.mark.parametrize("seed", range(2))
def test_the_ast_and_the_syntax_errors_are_lark_s(seed: int) -> None:
    """With the compiler's AST builder, too: the same modules, the same E0xx diagnostics
    (nesting too deep included) at the same offsets."""
    texts = _mutants(200, seed) + _texts()[:20] + ["const A = " + "(" * 120 + "1" + ")" * 120 + ";"]
    differing = [t for t in texts if _builder_outcome(True, t) != _builder_outcome(False, t)]
    assert differing == []
