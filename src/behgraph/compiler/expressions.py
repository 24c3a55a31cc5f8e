"""Evaluation of .beh expressions (constants, parameter defaults, instance arguments).

Bounded (docs/language.md, "Limits"; tests/test_budgets.py): integers stay within int64 (what
the runtime and the recorder store), a list value holds at most MAX_LIST_ELEMENTS numbers, and
one compilation evaluates at most MAX_EVAL_STEPS expression nodes; beyond any of them an
expression is E220 at its own span.
"""

from __future__ import annotations

import math
import sys
from collections import Counter
from collections.abc import Callable, Iterable
from difflib import SequenceMatcher
from functools import lru_cache

from behgraph.compiler import ast
from behgraph.compiler.schedule import ParamValue
from behgraph.compiler.span import Span

Value = ParamValue

INT_MIN, INT_MAX = -(2**63), 2**63 - 1  # int64: what the runtime and the recorder can hold
MAX_LIST_ELEMENTS = 100_000  # numbers (leaves) in one list value, nested lists included
MAX_EVAL_STEPS = 2_000_000  # expression nodes evaluated in one compilation


class Text(str):
    """A string value that remembers the literal that wrote it (`span`; its file is
    `<command line>` for `-D`/`--set`): a `path` parameter is resolved relative to that file
    (compiler/paths.py). Equal to, and used as, the plain string."""

    span: Span

    def __new__(cls, value: str, span: Span) -> Text:
        text = super().__new__(cls, value)
        text.span = span
        return text

    def __reduce__(self) -> tuple[type[Text], tuple[str, Span]]:  # copy and pickle keep the span
        return (Text, (str(self), self.span))


FINITE_HINT = (
    f".beh numbers are finite 64-bit floats, at most {sys.float_info.max:.3g} in size; "
    "there is no `nan` or `inf`"
)
NOT_NUMBERS = frozenset({"nan", "inf", "infinity"})  # names a user may mean as numbers


class EvalError(Exception):
    """An expression that cannot be evaluated; carries its diagnostic code and span.
    `silent`: already reported once (the evaluation budget ran out earlier)."""

    def __init__(
        self, code: str, message: str, span: Span, hint: str | None = None, silent: bool = False
    ) -> None:
        super().__init__(message)
        self.code = code
        self.message = message
        self.span = span
        self.hint = hint
        self.silent = silent


class EvalCost:
    """The expression nodes one compilation has evaluated, shared by all its environments."""

    def __init__(self, limit: int = MAX_EVAL_STEPS) -> None:
        self.limit = limit
        self.steps = 0
        self.exhausted = False

    def spend(self, steps: int, span: Span) -> None:
        self.steps += steps
        if self.steps <= self.limit:
            return
        silent, self.exhausted = self.exhausted, True
        raise EvalError(
            "E220",
            f"evaluating the graph's expressions takes too long (more than {self.limit} steps)",
            span,
            hint="large instance arrays evaluate their arguments once per element; "
            "compute shared values once, in constants",
            silent=silent,
        )


def close_match(name: str, candidates: Iterable[str]) -> str | None:
    """The candidate `name` is most likely a misspelling of, if any: difflib's best match
    (ratio >= 0.6), looked for among a shortlist from a trigram index of the candidates, so
    thousands of unknown names against thousands of candidates stay near-linear."""
    shortlist = _suggestion_index(tuple(candidates)).shortlist(name)  # one index per set
    return _best_match(name, shortlist, cutoff=0.6)


class Suggestions:
    """`close_match` against one fixed set of candidates, indexed once: for a caller asking
    about many names (thousands of unknown types would otherwise copy and hash the whole
    candidate set for each)."""

    def __init__(self, candidates: Iterable[str]) -> None:
        self._index = _SuggestionIndex(tuple(candidates))

    def close_match(self, name: str) -> str | None:
        return _best_match(name, self._index.shortlist(name), cutoff=0.6)


def _best_match(name: str, candidates: list[str], cutoff: float) -> str | None:
    """`difflib.get_close_matches(name, candidates, n=1, cutoff)[0]`: the highest ratio, ties
    to the greatest candidate. difflib's matching blocks are a common subsequence, so its ratio
    is at most 2 * LCS / total: the exact ratio is computed only for candidates whose bound can
    still win, best bound first."""
    mask = _positions(name).get
    size = len(name)
    full = (1 << size) - 1
    bounded: list[tuple[float, str]] = []
    for candidate in candidates:
        total = len(candidate) + size
        if 2.0 * min(len(candidate), size) / total < cutoff:
            continue  # difflib's real_quick_ratio: the lengths alone rule it out
        # the longest common subsequence of candidate and name, bit-parallel (Allison and
        # Dix): one big-integer step per character of the candidate
        row = full
        for char in candidate:
            matched = row & mask(char, 0)
            row = ((row + matched) | (row - matched)) & full
        bound = 2.0 * (size - row.bit_count()) / total
        if bound >= cutoff:
            bounded.append((bound, candidate))
    if not bounded:
        return None
    matcher = SequenceMatcher(None, "", name)
    best: tuple[float, str] | None = None
    for bound, candidate in sorted(bounded, reverse=True):
        if best is not None and (bound, candidate) < best:
            break  # neither this nor any later one can reach (score, candidate) > best
        matcher.set_seq1(candidate)
        score = matcher.ratio()
        if score >= cutoff and (best is None or (score, candidate) > best):
            best = (score, candidate)
    return best[1] if best else None


def _positions(text: str) -> dict[str, int]:
    """Each character of `text` -> the bit mask of where it occurs."""
    masks: dict[str, int] = {}
    for k, char in enumerate(text):
        masks[char] = masks.get(char, 0) | 1 << k
    return masks


SHORTLIST = 24  # candidates compared exactly (difflib) per unknown name
MAX_SCANNED = 1024  # index entries read per unknown name


class _SuggestionIndex:
    """Candidates by the trigrams of `^name$`; an unknown name is compared with the candidates
    sharing most of its trigrams (rarest trigrams first, a bounded number of entries read)."""

    def __init__(self, candidates: tuple[str, ...]) -> None:
        self.candidates = sorted(set(candidates))
        self.postings: dict[str, list[str]] = {}
        if len(self.candidates) > SHORTLIST:
            for candidate in self.candidates:
                for gram in set(_trigrams(candidate)):
                    self.postings.setdefault(gram, []).append(candidate)

    def shortlist(self, name: str) -> list[str]:
        if len(self.candidates) <= SHORTLIST:
            return self.candidates
        grams = sorted(
            {g for g in _trigrams(name) if g in self.postings},
            key=lambda g: (len(self.postings[g]), g),
        )
        shared: Counter[str] = Counter()
        budget = MAX_SCANNED
        for gram in grams:
            entries = self.postings[gram][:budget]
            shared.update(entries)
            budget -= len(entries)
            if budget <= 0:
                break
        # most shared trigrams first, then by name: by name, then stably by count (two sorts
        # in C with plain comparisons, no tuple per entry)
        return sorted(sorted(shared), key=shared.__getitem__, reverse=True)[:SHORTLIST]


def _trigrams(name: str) -> list[str]:
    padded = f"^{name}$"
    return [padded[k : k + 3] for k in range(len(padded) - 2)]


@lru_cache(maxsize=16)
def _suggestion_index(candidates: tuple[str, ...]) -> _SuggestionIndex:
    return _SuggestionIndex(candidates)


def did_you_mean(name: str, candidates: Iterable[str]) -> str | None:
    match = close_match(name, candidates)
    return f"did you mean `{match}`?" if match else None


class Env:
    """Names visible to an expression: group parameters, then constants; and `$i`."""

    def __init__(
        self,
        lookup: Callable[[str, Span], Value],
        names: Callable[[], list[str]],
        index: int | None = None,
        cost: EvalCost | None = None,
    ) -> None:
        self.lookup = lookup
        self.names = names
        self.index = index
        self.cost = cost if cost is not None else EvalCost()

    def with_index(self, index: int | None) -> Env:
        if index is None and self.index is None:
            return self  # an Env is never changed: the same names, the same (no) index
        return Env(self.lookup, self.names, index, self.cost)


def evaluate(expr: ast.Expr, env: Env) -> Value:
    env.cost.spend(1, expr.span)
    if isinstance(expr, ast.Number):
        if isinstance(expr.value, int):
            return _in_range(expr.value, expr.span)
        if not math.isfinite(expr.value):
            raise EvalError("E207", "number out of range", expr.span, hint=FINITE_HINT)
        return expr.value
    if isinstance(expr, ast.BinOp):  # the common kinds first
        return _binop(expr, env)
    if isinstance(expr, ast.Ref):
        return env.lookup(expr.name, expr.span)
    if isinstance(expr, ast.String):
        return Text(expr.value, expr.span)
    if isinstance(expr, ast.Bool):
        return expr.value
    if isinstance(expr, ast.IndexVar):
        if env.index is None:
            raise EvalError(
                "E112",
                "`$i` used outside an instance array",
                expr.span,
                hint="`$i` is the index of the array being created: `x[6] = T(i = $i)`",
            )
        return env.index
    if isinstance(expr, ast.ListExpr):
        items = [evaluate(item, env) for item in expr.items]
        env.cost.spend(_elements(items, expr.span), expr.span)
        return items
    if isinstance(expr, ast.Neg):
        value = -_number(evaluate(expr.operand, env), expr.operand.span)
        return _in_range(value, expr.span) if isinstance(value, int) else value
    if isinstance(expr, ast.Subscript):
        return _subscript(expr, env)
    raise AssertionError(expr)


def _number(value: Value, span: Span) -> int | float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise EvalError("E207", f"expected a number, found {describe(value)}", span)
    return value


def _binop(expr: ast.BinOp, env: Env) -> Value:
    left = _number(evaluate(expr.left, env), expr.left.span)
    right = _number(evaluate(expr.right, env), expr.right.span)
    if expr.op == "+":
        result = left + right
    elif expr.op == "-":
        result = left - right
    elif expr.op == "*":
        result = left * right
    else:
        if right == 0:
            raise EvalError("E207", "division by zero", expr.span)
        result = left / right
    if isinstance(result, float) and not math.isfinite(result):
        raise EvalError("E207", "result out of range", expr.span, hint=FINITE_HINT)
    if isinstance(result, int):
        return _in_range(result, expr.span)
    return result


def _in_range(value: int, span: Span) -> int:
    if INT_MIN <= value <= INT_MAX:
        return value
    raise EvalError(
        "E220",
        "integer out of range (beyond 64 bits)",
        span,
        hint=f"integers lie between {INT_MIN} and {INT_MAX}; use a float (`1e30`) for more",
    )


def _elements(items: list[Value], span: Span) -> int:
    """The elements (numbers and nested lists) of a list value, counted (and refused) up to
    MAX_LIST_ELEMENTS; lists are shared between constants, so `[L, L]` is counted, not copied."""
    total = 0
    pending: list[Value] = list(items)
    while pending:
        item = pending.pop()
        total += 1  # a nested list counts too: `[[], []]` cannot grow for free
        if isinstance(item, list):
            pending.extend(item)
        if total > MAX_LIST_ELEMENTS:
            raise EvalError(
                "E220",
                f"list too large (more than {MAX_LIST_ELEMENTS} elements)",
                span,
                hint="a parameter value holds at most as many numbers as an array has elements",
            )
    return total


def _subscript(expr: ast.Subscript, env: Env) -> Value:
    base = evaluate(expr.base, env)
    index = evaluate(expr.index, env)
    if not isinstance(base, list):
        raise EvalError("E207", f"cannot index {describe(base)}", expr.base.span)
    if isinstance(index, bool) or not isinstance(index, int):
        raise EvalError(
            "E207", f"an index must be an integer, found {describe(index)}", expr.index.span
        )
    if not 0 <= index < len(base):
        raise EvalError(
            "E204",
            f"index {index} out of range for a list of {len(base)}",
            expr.index.span,
            hint=f"valid indices are 0 to {len(base) - 1}",
        )
    return base[index]


def describe(value: Value) -> str:
    if isinstance(value, bool):
        return f"a bool ({str(value).lower()})"
    if isinstance(value, int):
        return f"an int ({value})"
    if isinstance(value, float):
        return f"a float ({value})"
    if isinstance(value, str):
        return f'a string ("{value}")'
    return f"a list of {len(value)}"
