"""Evaluation of .beh expressions (constants, parameter defaults, instance arguments)."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from difflib import get_close_matches

from behgraph.compiler import ast
from behgraph.compiler.schedule import ParamValue
from behgraph.compiler.span import Span

Value = ParamValue


class EvalError(Exception):
    """An expression that cannot be evaluated; carries its diagnostic code and span."""

    def __init__(self, code: str, message: str, span: Span, hint: str | None = None) -> None:
        super().__init__(message)
        self.code = code
        self.message = message
        self.span = span
        self.hint = hint


def close_match(name: str, candidates: Iterable[str]) -> str | None:
    """The candidate `name` is most likely a misspelling of, if any."""
    matches = get_close_matches(name, sorted(candidates), n=1, cutoff=0.6)
    return matches[0] if matches else None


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
    ) -> None:
        self.lookup = lookup
        self.names = names
        self.index = index

    def with_index(self, index: int | None) -> Env:
        return Env(self.lookup, self.names, index)


def evaluate(expr: ast.Expr, env: Env) -> Value:
    if isinstance(expr, ast.Number):
        if not math.isfinite(expr.value):
            raise EvalError("E207", "number out of range", expr.span)
        return expr.value
    if isinstance(expr, ast.String | ast.Bool):
        return expr.value
    if isinstance(expr, ast.Ref):
        return env.lookup(expr.name, expr.span)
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
        return [evaluate(item, env) for item in expr.items]
    if isinstance(expr, ast.Neg):
        return -_number(evaluate(expr.operand, env), expr.operand.span)
    if isinstance(expr, ast.BinOp):
        return _binop(expr, env)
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
        raise EvalError("E207", "result out of range", expr.span)
    return result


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
