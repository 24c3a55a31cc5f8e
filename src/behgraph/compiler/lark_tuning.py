"""lark run with less overhead: the same tokens, the same tree, the same errors, in about half
the time.

lark's LALR parser pulls tokens from its contextual lexer and feeds them one by one; in pure
Python most of the time goes to the plumbing between the two, not to the work. Per token its
lexer calls several Python methods (match, the line counter's feed, the keyword callback,
Token's constructor, each run of whitespace a token of its own) and its parser a method that
reloads its tables; per reduction it hashes and compares a `Rule` in Python, and its table
keys are partly lark `Token`s, whose `__eq__` is Python too.

`tune(parser)` keeps everything lark computed (the grammar, its LALR table, the terminal set
and compiled regex of each parser state's lexer, the keywords each may turn into, the
callbacks building the tree) and replaces only the loop that drives them with one function:
lex a token with the state's regex, then shift or reduce with the table. Whatever that loop
does not handle itself it hands to lark's own code with lark's state: an action missing from
the table (a syntax error) goes to lark's `feed_token`, which raises lark's `UnexpectedToken`;
a position where no terminal of the state matches goes to lark's own lexer loop, which raises
its error there; the end of the input is fed by lark's `feed_token` too.

tests/test_lark_tuning.py compares the tuned parser with lark's own on every shipped file and
on thousands of mutants of them: the same tree, or the same error at the same place.
"""

from __future__ import annotations

from typing import Any, NamedTuple

from lark import Lark, Token
from lark.exceptions import UnexpectedInput
from lark.lexer import (
    AbstractBasicLexer,
    BasicLexer,
    ContextualLexer,
    LexerThread,
    PatternStr,
    UnlessCallback,
)
from lark.parse_tree_builder import ExpandSingleChild
from lark.parsers.lalr_analysis import Reduce, Shift
from lark.parsers.lalr_interactive_parser import InteractiveParser
from lark.parsers.lalr_parser import _Parser
from lark.parsers.lalr_parser_state import ParserState


class _StateScanner(NamedTuple):
    """What one parser state's lexer matches: lark's union regex of its terminals, the ones
    ignored, the keywords each regex terminal may turn into (`rate` is a NAME unless the
    state accepts `rate`) and the terminals that may span lines."""

    match: Any  # the compiled union regex's bound `match`
    ignore: frozenset[str]
    keywords: dict[str, dict[str, str]]  # terminal -> {text: keyword terminal}
    newline_types: frozenset[str]


def _state_scanner(lexer: AbstractBasicLexer) -> _StateScanner | None:
    """The scanner of lark's `lexer`, or None if only lark's loop can run it (not lark's
    BasicLexer, a union split over several regexes, a user callback, a keyword with flags)."""
    if type(lexer) is not BasicLexer:
        return None
    scanner = lexer.scanner  # built on first use
    if len(scanner._mres) != 1:
        return None
    keywords: dict[str, dict[str, str]] = {}
    for terminal, callback in lexer.callback.items():
        if type(callback) is not UnlessCallback:
            return None
        words: dict[str, str] = {}
        for keyword in callback.scanner.terminals:
            pattern = keyword.pattern
            if not isinstance(pattern, PatternStr) or pattern.flags:
                return None
            words[pattern.value] = keyword.name
        keywords[terminal] = words
    return _StateScanner(
        scanner._mres[0].match,
        frozenset(lexer.ignore_types),
        keywords,
        frozenset(lexer.newline_types),
    )


class _Reduction(NamedTuple):
    size: int  # symbols popped
    callback: Any  # builds the rule's value from theirs; None: the one child is the value
    origin: str  # the rule's name, for the goto


Actions = dict[int, dict[str, "int | _Reduction"]]  # state -> terminal -> shift to, or reduce
Gotos = dict[int, dict[str, int]]  # state -> rule -> the state after reducing to it


def _tables(
    table: dict[int, dict[Any, tuple[Any, Any]]], callbacks: dict[Any, Any]
) -> tuple[Actions, Gotos]:
    """lark's table split in two, keyed by plain strings, each reduction with its callback."""
    actions: Actions = {}
    gotos: Gotos = {}
    made: dict[int, _Reduction] = {}
    for state, entries in table.items():
        actions[state], gotos[state] = {}, {}
        for symbol, (action, target) in entries.items():
            name = str(symbol)
            if action is Shift:
                if name.isupper():  # a terminal (lark's test, as in its `choices`)
                    actions[state][name] = target
                else:
                    gotos[state][name] = target
                continue
            assert action is Reduce
            reduction = made.get(id(target))
            if reduction is None:
                callback = callbacks[target]
                if type(callback) is ExpandSingleChild and len(target.expansion) == 1:
                    callback = None  # a `?rule` of one child: the child itself
                reduction = _Reduction(len(target.expansion), callback, str(target.origin.name))
                made[id(target)] = reduction
            actions[state][name] = reduction
    return actions, gotos


class TunedParser(_Parser):
    """lark's LALR `_Parser` whose main loop lexes and parses in one function."""

    def __init__(self, base: _Parser, lexer: ContextualLexer) -> None:
        super().__init__(base.parse_table, base.callbacks, base.debug)
        self.lexer = lexer
        self.scanners = {state: _state_scanner(basic) for state, basic in lexer.lexers.items()}
        self.actions, self.gotos = _tables(base.parse_table.states, base.callbacks)

    def parse_from_state(self, state: ParserState, last_token: Token | None = None) -> Any:
        thread = state.lexer
        if (
            self.debug
            or not isinstance(thread, LexerThread)
            or thread.lexer is not self.lexer
            or state.parse_conf.callbacks is not self.callbacks
        ):
            return super().parse_from_state(state, last_token)
        try:
            return self._run(state, thread, last_token)
        except UnexpectedInput as exc:
            exc.interactive_parser = InteractiveParser(self, state, thread)
            raise

    def _run(self, state: ParserState, thread: LexerThread, token: Token | None) -> Any:
        lexer_state = thread.state
        assert lexer_state is not None
        text, end = lexer_state.text.text, lexer_state.text.end
        counter = lexer_state.line_ctr
        pos, line, line_start = counter.char_pos, counter.line, counter.line_start_pos
        scanners, actions, gotos = self.scanners, self.actions, self.gotos
        stack, values = state.state_stack, state.value_stack
        new_token = str.__new__
        handover = False  # to lark's lexer loop, at `pos`
        while pos < end:
            scanner = scanners[stack[-1]]
            if scanner is None:
                handover = True
                break
            match, ignore, keywords, newline_types = scanner
            found = match(text, pos, end)
            while found is not None and found.lastgroup in ignore:
                stop = found.end()
                if found.lastgroup in newline_types:
                    newlines = text.count("\n", pos, stop)
                    if newlines:
                        line += newlines
                        line_start = text.rindex("\n", pos, stop) + 1
                pos = stop
                found = match(text, pos, end) if pos < end else None
            if found is None:
                handover = pos < end  # lark's lexer raises its error there
                break
            # the token, as lark's lexer makes it
            kind = matched = found.lastgroup
            value = found.group()
            stop = found.end()
            words = keywords.get(kind)
            if words is not None:
                kind = words.get(value, kind)
            column = pos - line_start + 1
            if matched in newline_types and "\n" in value:  # lark tests the matched type
                end_line = line + value.count("\n")
                line_start = pos + value.rindex("\n") + 1
                end_column = stop - line_start + 1
            else:
                end_line, end_column = line, column + stop - pos
            token = new_token(Token, value)
            token.type, token.value, token.start_pos, token.end_pos = kind, value, pos, stop
            token.line, token.column, token.end_line, token.end_column = (
                line,
                column,
                end_line,
                end_column,
            )
            pos, line = stop, end_line
            # fed, as lark's feed_token does: reduce while the table says so, then shift
            while True:
                action = actions[stack[-1]].get(kind)
                if action is None:  # a syntax error: lark raises it
                    self._sync(lexer_state, pos, line, line_start, token)
                    state.feed_token(token)
                    raise AssertionError("lark accepted a token its table has no action for")
                if isinstance(action, int):
                    stack.append(action)
                    values.append(token)
                    break
                size, callback, origin = action
                if callback is None:  # the child stays on the stack as the rule's value
                    stack[-1] = gotos[stack[-2]][origin]
                    continue
                if size:
                    children = values[-size:]
                    del stack[-size:]
                    del values[-size:]
                else:
                    children = []
                built = callback(children)
                stack.append(gotos[stack[-1]][origin])
                values.append(built)
        self._sync(lexer_state, pos, line, line_start, token)
        if handover:
            for token in ContextualLexer.lex(self.lexer, lexer_state, state):
                state.feed_token(token)
        end_token = Token.new_borrow_pos("$END", "", token) if token else Token("$END", "", 0, 1, 1)
        return state.feed_token(end_token, True)

    @staticmethod
    def _sync(lexer_state: Any, pos: int, line: int, line_start: int, token: Token | None) -> None:
        """Leave lark's lexer state where lark's own loop would have left it."""
        counter = lexer_state.line_ctr
        counter.char_pos, counter.line = pos, line
        counter.line_start_pos, counter.column = line_start, pos - line_start + 1
        if token is not None:
            lexer_state.last_token = token


def tune(parser: Lark) -> None:
    """Drive `parser` (lark, parser="lalr", lexer="contextual", no terminal callbacks) with
    `TunedParser`, in place."""
    frontend = parser.parser
    lexer = frontend.lexer
    lalr = frontend.parser
    base = lalr.parser
    if not isinstance(lexer, ContextualLexer) or type(base) is not _Parser:
        raise TypeError("tune() takes a fresh LALR parser with the contextual lexer")
    if any(isinstance(key, str) for key in base.callbacks):
        raise TypeError("tune() keeps no terminal callbacks")
    lalr.parser = TunedParser(base, lexer)
