"""`beh fmt`: one canonical layout for .beh source.

The formatter refuses what the compiler's parser refuses, then parses with the project's own
grammar (src/behgraph/grammar/beh.lark, loaded, never copied) keeping every token, collects the
comments the grammar ignores through lark's `lexer_callbacks`, and prints the tokens again with
canonical whitespace. Only whitespace changes: the printed text is parsed again and must give the
very same tokens and comments, otherwise the formatter refuses (FormatterBug) instead of writing
a changed program.

The layout:
- one statement per line; the members of `behaviour`, `plant` and `group` indented 4 spaces;
- one space around `=`, `->`, `>` and binary operators, after `,` and `:`; none inside brackets,
  before `(` of an instantiation, or around `.`; a unit written `float (N)`;
- an edge with two or more `suppressed by` / `inhibited by` clauses (or a longer one than the
  line width) puts each clause on its own continuation line, indented 4 more;
- a table edge `for (…) in T:` puts its edge on the next line, indented 4 more (its clauses,
  when they break, 8 more);
- blank lines between statements kept, at most one; none at the start of a block or file;
- comments kept where they were: an own-line comment stays on its own line before what followed
  it; a trailing `//` comment stays after the token it followed, and the trailing comments of
  consecutive lines are aligned two spaces after the longest line of the run.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field, replace
from functools import lru_cache

from lark import Lark, Token, Tree
from lark.exceptions import LarkError

from behgraph.compiler.diagnostics import Diagnostic
from behgraph.compiler.parse import grammar_text, parse_text

INDENT = "    "
LINE_WIDTH = 100
COMMENT_GAP = 2

# Rules whose Tree children are statements, one per line.
_STATEMENT_PARENTS = frozenset({"start", "behaviour_decl", "plant_decl", "group_decl"})
_NO_SPACE_BEFORE = frozenset({";", ",", ")", "]", ".", ":"})
_NO_SPACE_AFTER = frozenset({"(", "[", "."})


class FormatError(ValueError):
    """The text does not parse; it is left as it is. `line`/`column` are 1-based;
    `diagnostics` are the compiler's (E0xx) for it."""

    def __init__(
        self, message: str, line: int, column: int, diagnostics: list[Diagnostic] | None = None
    ) -> None:
        super().__init__(message)
        self.line = line
        self.column = column
        self.diagnostics = diagnostics or []


class FormatterBug(RuntimeError):
    """The formatted text would not be the same program: a bug in the formatter, never written."""


@dataclass(frozen=True)
class _Piece:
    """A token of the program with the grammar context the layout needs."""

    token: Token
    rule: str  # the rule the token belongs to
    starts_statement: bool = False
    # starts a new line indented this many levels beyond its statement (wrapped statements)
    break_indent: int | None = None


@dataclass
class _Line:
    indent: int
    code: str = ""
    comment: str = ""  # a trailing comment
    padding: int = COMMENT_GAP  # spaces between code and trailing comment


@dataclass
class _Printer:
    """Accumulates output lines; `_Layout` decides what goes where."""

    lines: list[_Line] = field(default_factory=list)
    current: _Line | None = None

    def write(self, text: str, indent: int, space: bool) -> None:
        if self.current is None:
            self.current = _Line(indent=indent, code=text)
        else:
            self.current.code += (" " if space else "") + text

    def trail(self, comment: str) -> None:
        """A comment after the code of the current line; the line ends there."""
        assert self.current is not None
        self.current.comment = comment
        self.end_line()

    def own_line(self, text: str, indent: int) -> None:
        self.end_line()
        self.lines.append(_Line(indent=indent, code=text))

    def end_line(self) -> None:
        if self.current is not None:
            self.lines.append(self.current)
            self.current = None

    def blank(self) -> None:
        """One empty line, never two in a row and never at the start."""
        self.end_line()
        if self.lines and self.lines[-1].code:
            self.lines.append(_Line(indent=0))

    def text(self) -> str:
        self.end_line()
        while self.lines and not self.lines[-1].code:
            self.lines.pop()
        _align_trailing_comments(self.lines)
        rendered = []
        for line in self.lines:
            code = INDENT * line.indent + line.code if line.code else ""
            if line.comment:
                code = f"{code}{' ' * line.padding}{line.comment}"
            rendered.append(code)
        return _strip_line_ends("\n".join(rendered) + "\n") if rendered else ""


def format_text(text: str, path: str = "<string>") -> str:
    """The canonical layout of `text`. Raises FormatError if the compiler's parser rejects it
    (syntax errors, nesting too deep, too large): such a file is left as it is."""
    _refuse_what_the_compiler_refuses(text, path)
    tree, comments = _parse(text)
    formatted = _Layout().run(_pieces(tree), comments)
    _check_same_program(tree, comments, formatted)
    return _with_line_ends_of(text, formatted)


_LINE_END = re.compile(r"\r\n|\r|\n")


def _with_line_ends_of(original: str, formatted: str) -> str:
    """`formatted` with `\r\n` line ends if `original`'s first line ends so (a Windows checkout
    stays as it is), else with `\n`."""
    first = _LINE_END.search(original)
    if first is not None and first.group() == "\r\n":
        return _LINE_END.sub("\r\n", formatted)
    return formatted


def comments_of(text: str) -> list[str]:
    """The comments of `text` in order, trailing whitespace of their lines removed."""
    _, comments = _parse(text)
    return _comment_texts(comments)


def _refuse_what_the_compiler_refuses(text: str, path: str) -> None:
    module, diagnostics = parse_text(text, path)
    if module is None:
        first = diagnostics[0] if diagnostics else None
        span = first.span if first is not None else None
        raise FormatError(
            first.message if first is not None else "syntax error",
            span.line if span else 0,
            span.col if span else 0,
            diagnostics,
        )


class _CommentCollector:
    """lexer_callbacks sink: lark calls it for every COMMENT, which the grammar ignores."""

    def __init__(self) -> None:
        self.comments: list[Token] = []

    def __call__(self, token: Token) -> Token:
        self.comments.append(token)
        return token


@lru_cache(maxsize=1)
def _parser() -> tuple[Lark, _CommentCollector]:
    collector = _CommentCollector()
    parser = Lark(
        grammar_text(),
        parser="lalr",
        lexer="contextual",
        keep_all_tokens=True,
        lexer_callbacks={"COMMENT": collector},
    )
    return parser, collector


def _parse(text: str) -> tuple[Tree, list[Token]]:
    parser, collector = _parser()
    collector.comments = []
    try:
        tree = parser.parse(text)
    except LarkError as error:
        line = getattr(error, "line", 0) or 0
        column = getattr(error, "column", 0) or 0
        raise FormatError(_first_line(str(error)), line, column) from None
    except RecursionError:
        raise FormatError("nesting too deep", 0, 0) from None
    return tree, list(collector.comments)


def _first_line(message: str) -> str:
    return message.strip().splitlines()[0] if message.strip() else "syntax error"


def _pieces(tree: Tree) -> list[_Piece]:
    """Every token of the tree in source order, with its rule and its line-breaking marks."""
    try:
        return _collect(tree, "start", depth=0)
    except RecursionError:
        raise FormatError("nesting too deep", 0, 0) from None


def _collect(node: Tree | Token, rule: str, depth: int) -> list[_Piece]:
    """The pieces of a subtree; `depth` is the indent of the statements directly inside it."""
    if isinstance(node, Token):
        return [_Piece(node, rule)]
    pieces: list[_Piece] = []
    statements_inside = node.data in _STATEMENT_PARENTS
    inner_depth = depth + 1 if statements_inside and node.data != "start" else depth
    for child in node.children:
        child_pieces = _collect(child, node.data, inner_depth)
        if statements_inside and isinstance(child, Tree) and child_pieces:
            child_pieces[0] = replace(child_pieces[0], starts_statement=True)
            _wrap_statement(child.data, child_pieces, inner_depth)
        pieces += child_pieces
    return pieces


def _wrap_statement(kind: str, pieces: list[_Piece], depth: int) -> None:
    """Break a statement over lines: arbitration clauses, or a too long argument/list sequence."""
    clauses = [i for i, p in enumerate(pieces) if p.token.type == "ARBITRATION"]
    if kind == "table_edge":
        _wrap_table_edge(pieces, clauses, depth)
        return
    too_long = _one_line_width(pieces, depth) > LINE_WIDTH
    if kind == "edge_stmt" and (len(clauses) >= 2 or (clauses and too_long)):
        for index in clauses:
            pieces[index] = replace(pieces[index], break_indent=1)
        return
    if not too_long:
        return
    opening = next((i for i, p in enumerate(pieces) if _opens_sequence(kind, p)), None)
    if opening is not None:
        _wrap_sequence(pieces, opening)


def _wrap_table_edge(pieces: list[_Piece], clauses: list[int], depth: int) -> None:
    """`for (…) in T:` on its line, the edge on the next, indented; its clauses as an edge's,
    one indent further."""
    colon = next(i for i, p in enumerate(pieces) if p.token.value == ":" and p.rule == "table_edge")
    pieces[colon + 1] = replace(pieces[colon + 1], break_indent=1)
    edge_width = _one_line_width(pieces[colon + 1 :], depth + 1)
    if len(clauses) >= 2 or (clauses and edge_width > LINE_WIDTH):
        for index in clauses:
            pieces[index] = replace(pieces[index], break_indent=2)


def _opens_sequence(kind: str, piece: _Piece) -> bool:
    value = piece.token.value
    if kind == "instance_stmt":
        return value == "(" and piece.rule == "instance_stmt"
    return value == "[" and piece.rule == "list"


def _wrap_sequence(pieces: list[_Piece], opening: int) -> None:
    """One element per line after `opening`, the closing bracket back at the statement's indent."""
    level = 0
    for index in range(opening, len(pieces)):
        value = pieces[index].token.value
        if value in ("(", "["):
            level += 1
        elif value in (")", "]"):
            level -= 1
            if level == 0:
                if index > opening + 1:
                    pieces[index] = replace(pieces[index], break_indent=0)
                return
        starts_element = level == 1 and value in ("(", "[", ",")
        if starts_element and pieces[index + 1].token.value not in (")", "]"):
            pieces[index + 1] = replace(pieces[index + 1], break_indent=1)


def _one_line_width(pieces: list[_Piece], depth: int) -> int:
    width = len(INDENT) * depth
    for previous, piece in zip([None, *pieces], pieces, strict=False):
        space = previous is not None and _space_between(previous, piece)
        width += len(piece.token.value) + (1 if space else 0)
    return width


def _space_between(previous: _Piece, piece: _Piece) -> bool:
    before, value = previous.token.value, piece.token.value
    if value in _NO_SPACE_BEFORE or before in _NO_SPACE_AFTER:
        return False
    if previous.rule == "neg":  # unary minus
        return False
    if value == "(":
        return piece.rule != "instance_stmt"  # `Cart(` but `float (N)` and `* (a + b)`
    if value == "[":
        return piece.rule == "list"  # `leg[6]`, `SIDES[$i]`, but `= [1, 2]`
    return True


class _Layout:
    """Walks tokens and comments in source order and decides lines, indents and spaces."""

    def __init__(self) -> None:
        self.printer = _Printer()
        self.depth = 0
        self.in_statement = False
        self.after_open_brace = False
        self.line_done = False  # the current line ends before the next token
        self.after_inline_comment = False
        self.previous: _Piece | None = None
        self.previous_end_line = 0  # source line where the last token or comment ended

    def run(self, pieces: list[_Piece], comments: list[Token]) -> str:
        items: list[_Piece | Token] = [*pieces, *comments]
        items.sort(key=lambda item: _start(item))
        for index, item in enumerate(items):
            if isinstance(item, Token):
                following = items[index + 1] if index + 1 < len(items) else None
                self.comment(item, following)
            else:
                self.token(item)
        return self.printer.text()

    def _gap_before(self, line: int) -> bool:
        return self.previous_end_line > 0 and line - self.previous_end_line > 1

    def comment(self, comment: Token, following: _Piece | Token | None) -> None:
        text = comment.value
        same_line = self.printer.current is not None and comment.line == self.previous_end_line
        inline = (
            same_line
            and not self.line_done
            and text.startswith("/*")
            and following is not None
            and _line_of(following) == comment.end_line
            and _stays_on_the_line(following)
        )
        if inline:
            space = self.previous is None or self.previous.token.value not in _NO_SPACE_AFTER
            self.printer.write(text, self.depth, space=space)
        elif same_line:
            self.printer.trail(text)
        else:
            if self._gap_before(_line_of(comment)) and not self.after_open_brace:
                self.printer.blank()
            self.printer.own_line(text, self.depth + (1 if self.in_statement else 0))
        self.previous_end_line = comment.end_line or _line_of(comment)
        self.after_open_brace = False
        self.after_inline_comment = inline

    def token(self, piece: _Piece) -> None:
        token = piece.token
        value = token.value
        if self.line_done:
            self.printer.end_line()
            self.line_done = False
        if value == "}":
            self.depth -= 1
            self.printer.end_line()
            self.printer.write(value, self.depth, space=False)
            self.in_statement = False
        elif piece.starts_statement:
            self.printer.end_line()
            if self._gap_before(_line_of(token)) and not self.after_open_brace:
                self.printer.blank()
            self.printer.write(value, self.depth, space=False)
            self.in_statement = True
        elif piece.break_indent is not None:
            self.printer.end_line()
            self.printer.write(value, self.depth + piece.break_indent, space=False)
        elif self.printer.current is None:  # the statement goes on after an own-line comment
            self.printer.write(value, self.depth + 1, space=False)
        else:
            assert self.previous is not None
            after_comment = self.after_inline_comment and value not in _NO_SPACE_BEFORE
            space = after_comment or _space_between(self.previous, piece)
            self.printer.write(value, self.depth, space)
        self.after_open_brace = value == "{"
        if value in ("{", ";", "}"):
            self.line_done = True  # kept open only for a trailing comment
            self.in_statement = False
        if value == "{":
            self.depth += 1
        self.previous = piece
        self.previous_end_line = token.end_line or _line_of(token)
        self.after_inline_comment = False


def _stays_on_the_line(item: _Piece | Token) -> bool:
    """False for a token the layout puts at the start of a new line."""
    if isinstance(item, Token):
        return True
    return item.break_indent is None and not item.starts_statement and item.token.value != "}"


def _start(item: _Piece | Token) -> int:
    token = item if isinstance(item, Token) else item.token
    return token.start_pos or 0


def _line_of(item: _Piece | Token) -> int:
    token = item if isinstance(item, Token) else item.token
    return token.line or 0


def _align_trailing_comments(lines: list[_Line]) -> None:
    """In each paragraph (consecutive lines at one indent) trailing comments share one column,
    two spaces after the longest line that has one."""
    paragraph: list[_Line] = []
    for line in [*lines, _Line(indent=-1)]:
        breaks = not line.code or "\n" in line.code or "\n" in line.comment
        if paragraph and (breaks or line.indent != paragraph[0].indent):
            _align(paragraph)
            paragraph = []
        if not breaks:
            paragraph.append(line)


def _align(paragraph: list[_Line]) -> None:
    commented = [line for line in paragraph if line.comment]
    width = max((_width(line) for line in commented), default=0)
    for line in commented:
        line.padding = width - _width(line) + COMMENT_GAP


def _width(line: _Line) -> int:
    return len(INDENT) * line.indent + len(line.code)


def _strip_line_ends(text: str) -> str:
    return "\n".join(part.rstrip() for part in text.split("\n"))


def _tokens_of(tree: Tree) -> list[tuple[str, str]]:
    return [(t.type, t.value) for t in tree.scan_values(lambda v: isinstance(v, Token))]


def _comment_texts(comments: list[Token]) -> list[str]:
    return [_strip_line_ends(c.value).rstrip() for c in comments]


def _check_same_program(tree: Tree, comments: list[Token], formatted: str) -> None:
    """The formatted text must hold the very same tokens and comments, in the same order."""
    try:
        new_tree, new_comments = _parse(formatted)
    except FormatError as error:
        raise FormatterBug(f"formatted text does not parse: {error}") from None
    if _tokens_of(new_tree) != _tokens_of(tree):
        raise FormatterBug("formatting changed the program's tokens")
    if _comment_texts(new_comments) != _comment_texts(comments):
        raise FormatterBug("formatting lost, moved or changed a comment")
