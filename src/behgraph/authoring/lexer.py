"""Syntax highlighting of .beh source: a Pygments lexer and a rich renderer for one line.

The lexer is registered in the `pygments.lexers` entry-point group, so `pygmentize -l beh` and
documentation tools (Sphinx, MkDocs) colour `.beh` code. `highlight_beh` is what `beh` uses when
it prints a source line, e.g. under a diagnostic.

Keywords follow docs/language.md; tests/test_lexer.py checks them against the grammar's literals.
"""

from __future__ import annotations

from typing import ClassVar

from pygments.lexer import RegexLexer, bygroups, default, words
from pygments.token import (
    Comment,
    Keyword,
    Name,
    Number,
    Operator,
    Punctuation,
    String,
    Text,
    Whitespace,
    _TokenType,
)
from rich.style import Style
from rich.text import Text as RichText

DECLARATIONS = ("behaviour", "plant", "group")
STATEMENTS = ("import", "rate", "levels", "const", "impl", "param", "export", "priority")
MODIFIERS = ("at", "every", "optional", "delayed", "suppressed", "inhibited", "by", "for")
PORT_CLASSES = ("sensor", "control")
PORT_DIRECTIONS = ("in", "out")
TYPES = ("bool", "int", "float", "vec3", "pose", "string", "path")
CONSTANTS = ("true", "false")
TIME_UNITS = ("Hz", "s", "cycles")

KEYWORDS = (
    DECLARATIONS
    + STATEMENTS
    + MODIFIERS
    + PORT_CLASSES
    + PORT_DIRECTIONS
    + TYPES
    + CONSTANTS
    + TIME_UNITS
)

_NAME = r"[A-Za-z_][A-Za-z0-9_]*"
_NUMBER_FLOAT = r"-?(?:\d+\.\d*|\.\d+|\d+)[eE][+-]?\d+"
_NUMBER_DECIMAL = r"-?(?:\d+\.\d*|\.\d+)"


class BehLexer(RegexLexer):
    """Pygments lexer for behgraph's .beh behaviour-graph language."""

    name = "behgraph"
    aliases: ClassVar[list[str]] = ["beh", "behgraph"]
    filenames: ClassVar[list[str]] = ["*.beh"]
    mimetypes: ClassVar[list[str]] = ["text/x-beh"]
    url = "https://github.com/behgraph/behgraph"

    tokens: ClassVar[dict[str, list]] = {
        "root": [
            (r"\s+", Whitespace),
            (r"//[^\r\n]*", Comment.Single),
            (r"/\*", Comment.Multiline, "block_comment"),
            (r'"', String.Double, "string"),
            # `behaviour Step {`, `plant Hexapod {`, `group Leg {`
            (
                rf"({'|'.join(DECLARATIONS)})(\s+)({_NAME})(?=\s*\{{)",
                bygroups(Keyword.Declaration, Whitespace, Name.Class),
            ),
            (r"(import)\b", Keyword.Namespace),
            # `sensor in`, `control out`: the port classes
            (
                r"(sensor|control)(\s+)(in|out)\b",
                bygroups(Keyword.Type, Whitespace, Keyword.Type),
            ),
            # a port, after a dot: may be named like a keyword (`target.out`)
            (rf"(\.)({_NAME})", bygroups(Punctuation, Name.Attribute)),
            # `param threshold:` / `const LEGS =` / `export force =`
            (
                rf"(param|const|export)(\s+)({_NAME})",
                bygroups(Keyword, Whitespace, Name.Variable),
            ),
            # a number with its time unit: `100 Hz`, `3 cycles`, `0.05 s`
            (
                rf"((?:{_NUMBER_FLOAT})|(?:{_NUMBER_DECIMAL})|-?\d+)(\s*)({'|'.join(TIME_UNITS)})\b",
                bygroups(Number, Whitespace, Keyword.Constant),
            ),
            (_NUMBER_FLOAT, Number.Float),
            (_NUMBER_DECIMAL, Number.Float),
            (r"-?\d+", Number.Integer),
            (words(CONSTANTS, suffix=r"\b"), Keyword.Constant),
            (words(TYPES, suffix=r"\b"), Keyword.Type, "type_suffix"),
            (words(PORT_CLASSES, suffix=r"\b"), Keyword.Type),
            (words(STATEMENTS + MODIFIERS, suffix=r"\b"), Keyword),
            (r"\$i\b", Name.Builtin),
            (rf"{_NAME}(?=\s*\()", Name.Class),  # `GroundContact(...)`: instantiation
            (_NAME, Name),
            (r"->|[>*+/=-]", Operator),
            (r"[{}()\[\],;:.]", Punctuation),
            (r".", Text),
        ],
        # after a type: its dimensions `[3]`, `[LEGS]` and its unit `(N*m)`
        "type_suffix": [
            (r"[ \t]+", Whitespace),
            (r"(\[)(\d+)(\])", bygroups(Punctuation, Number.Integer, Punctuation)),
            (rf"(\[)({_NAME})(\])", bygroups(Punctuation, Name.Constant, Punctuation)),
            (r"(\()([^)\n]*)(\))", bygroups(Punctuation, Name.Label, Punctuation), "#pop"),
            default("#pop"),
        ],
        "block_comment": [
            (r"[^*]+", Comment.Multiline),
            (r"\*/", Comment.Multiline, "#pop"),
            (r"\*", Comment.Multiline),
        ],
        "string": [
            (r'\\["\\]', String.Escape),
            (r'[^"\\\r\n]+', String.Double),
            (r'"', String.Double, "#pop"),
            (r"\r\n|\r|\n", Text, "#pop"),  # unterminated: the string ends with its line
            (r"\\", String.Double),
        ],
    }


# Token type -> rich style for terminal output; the nearest listed ancestor applies.
TERMINAL_STYLES: dict[_TokenType, Style] = {
    Comment: Style(color="bright_black", italic=True),
    String: Style(color="green"),
    String.Escape: Style(color="bright_green", bold=True),
    Number: Style(color="cyan"),
    Keyword: Style(color="magenta", bold=True),
    Keyword.Type: Style(color="yellow"),
    Keyword.Constant: Style(color="cyan"),
    Keyword.Declaration: Style(color="magenta", bold=True),
    Name.Class: Style(color="bright_blue", bold=True),
    Name.Attribute: Style(color="blue"),
    Name.Builtin: Style(color="bright_cyan"),
    Name.Variable: Style(bold=True),
    Name.Label: Style(color="green", italic=True),
    Name.Constant: Style(color="cyan"),
    Operator: Style(color="red"),
}

_LINE_LEXER = BehLexer(stripnl=False, ensurenl=False, tabsize=0)


def terminal_style(token_type: _TokenType) -> Style | None:
    """The rich style of a token type: its own entry or its nearest ancestor's."""
    current: _TokenType | None = token_type
    while current is not None:
        style = TERMINAL_STYLES.get(current)
        if style is not None:
            return style
        current = current.parent
    return None


def highlight_beh(line: str) -> RichText:
    """One line of .beh source as rich Text, characters unchanged (so carets still line up)."""
    text = RichText()
    for token_type, value in _LINE_LEXER.get_tokens(line):
        text.append(value, style=terminal_style(token_type))
    return text
