"""Overrides as the compiler reads them: each `-D`, `--set` and `--rate` becomes one line of the
pseudo-file `<command line>`, and its name, path and value are parsed there, so that every
diagnostic about an override points into that line with a caret, as for a source file.

    <command line>:2:13: error[E115]: `Step` has no parameter `strid`
      |
    2 | --set step[*].strid=0.14
      |               ^^^^^ not a parameter of `step`

What the names mean (which constant, which instances) is decided during elaboration
(overrides_apply.py); here only their form is checked (E116) and their values parsed (E00x).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Literal

from behgraph.compiler import ast
from behgraph.compiler.diagnostics import Diagnostic, Diagnostics
from behgraph.compiler.expressions import Value
from behgraph.compiler.overrides import Overrides
from behgraph.compiler.parse import parse_expression
from behgraph.compiler.scope import MAX_RATE_HZ, MIN_RATE_HZ
from behgraph.compiler.span import Span
from behgraph.compiler.wording import number_text

COMMAND_LINE = "<command line>"
VALUE_HINT = (
    "an override's value is a .beh expression: a number, `true`/`false`, a string in double "
    "quotes (on a shell: -D NAME='\"text\"'), a [list], or arithmetic on constants"
)
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_SELECTOR = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)(?:\[(\d+|\*)\])?")

Index = int | Literal["*"] | None  # `[3]`, `[*]`, or not indexed


@dataclass
class ValueInput:
    text: str
    span: Span
    expr: ast.Expr | None  # None: its syntax error is reported


@dataclass
class DefineInput:
    """`-D NAME=VALUE`."""

    name: str
    name_span: Span
    value: ValueInput
    option: str | None = None  # the option it stands for ("--heading"); None: typed as -D

    @property
    def given_as(self) -> str:
        """What the diagnostics call it: `-D NAME`, or `--heading (-D NAME)`."""
        return f"-D {self.name}" if self.option is None else f"{self.option} (-D {self.name})"


@dataclass(frozen=True)
class Selector:
    """One instance step of a `--set` path: `step[*]` in `walk.step[*].stride`."""

    name: str
    index: Index
    span: Span  # the name
    index_span: Span | None  # the index, inside the brackets


@dataclass
class SetInput:
    """`--set PATH.PARAM=VALUE`: the instance path's selectors, then the parameter."""

    path: str  # as given: "walk.step[*].stride"
    selectors: tuple[Selector, ...]
    param: str
    param_span: Span
    value: ValueInput
    found: bool = False  # an instance it selects has the parameter
    applied_to: list[str] = field(default_factory=list)  # "walk.step[0].stride", ...
    values: dict[int, Value | None] = field(default_factory=dict)  # by id() of the ParamDecl

    @property
    def stars(self) -> int:
        return sum(selector.index == "*" for selector in self.selectors)

    def selects(self, segments: tuple[tuple[str, int | None], ...]) -> bool:
        """Whether the instance at `segments` (("walk", None), ("step", 3)) is selected."""
        if len(segments) != len(self.selectors):
            return False
        for (name, index), selector in zip(segments, self.selectors, strict=True):
            if name != selector.name:
                return False
            if selector.index == "*":
                if index is None:
                    return False
            elif selector.index != index:
                return False
        return True


@dataclass
class RateInput:
    hz: float
    span: Span


@dataclass
class OverrideInputs:
    text: str  # the pseudo-file `<command line>`, one override a line
    defines: dict[str, DefineInput] = field(default_factory=dict)
    sets: list[SetInput] = field(default_factory=list)  # in the order they are applied
    rate: RateInput | None = None


def read_overrides(overrides: Overrides, diags: Diagnostics) -> OverrideInputs:
    """The overrides as lines of `<command line>`, their form checked and values parsed."""
    lines: list[str] = []
    inputs = OverrideInputs(text="")
    for name, text in overrides.defines.items():
        define = _define(name, text, len(lines) + 1, diags, overrides.origins.get(name))
        lines.append(f"-D {name}={text}")
        if define is not None:
            inputs.defines[name] = define
    sets: list[SetInput] = []
    for path, text in overrides.sets.items():
        setting = _setting(path, text, len(lines) + 1, diags)
        lines.append(f"--set {path}={text}")
        if setting is not None:
            sets.append(setting)
    # the more specific wins: `step[*]` first, then `step[2]`; equally specific ones by path
    inputs.sets = sorted(sets, key=lambda s: (-s.stars, s.path))
    if overrides.rate_hz is not None:
        inputs.rate = _rate(overrides.rate_hz, len(lines) + 1, diags)
        lines.append(f"--rate {number_text(overrides.rate_hz)}")
    inputs.text = "\n".join(lines) + "\n"
    return inputs


def _define(
    name: str, text: str, line: int, diags: Diagnostics, option: str | None
) -> DefineInput | None:
    name_span = _span(line, 4, len(name))
    value = _value(text, line, 4 + len(name) + 1, diags)
    if _NAME.fullmatch(name) is None:
        diags.error(
            "E116",
            f"`-D {name}`: not the name of a constant",
            name_span,
            label="a constant's name is letters, digits and `_`",
            hint="write -D NAME=VALUE, e.g. -D STRIDE=0.14",
        )
        return None
    return DefineInput(name, name_span, value, option)


def _setting(path: str, text: str, line: int, diags: Diagnostics) -> SetInput | None:
    start = 7  # after "--set "
    value = _value(text, line, start + len(path) + 1, diags)
    selectors: list[Selector] = []
    pos = 0
    while True:
        match = _SELECTOR.match(path, pos)
        if match is None:
            _malformed_path(path, pos, line, start, diags)
            return None
        name, index_text = match.group(1), match.group(2)
        index: Index = None
        index_span = None
        if index_text is not None:
            index = "*" if index_text == "*" else int(index_text)
            index_span = _span(line, start + match.start(2), len(index_text))
        selectors.append(Selector(name, index, _span(line, start + pos, len(name)), index_span))
        pos = match.end()
        if pos == len(path):
            break
        if path[pos] != ".":
            _malformed_path(path, pos, line, start, diags)
            return None
        pos += 1
    *instance, param = selectors
    if not instance or param.index is not None:
        _malformed_path(path, len(path) if not instance else pos, line, start, diags)
        return None
    return SetInput(path, tuple(instance), param.name, param.span, value)


def _malformed_path(path: str, pos: int, line: int, start: int, diags: Diagnostics) -> None:
    diags.error(
        "E116",
        f"`--set {path}`: not an instance parameter's path",
        _span(line, start + pos, 1),
        label="expected INSTANCE.PARAM here",
        hint="write --set INSTANCE.PARAM=VALUE: `drive.stride`, `step[*].stride` (every element), "
        "`step[2].stride` (one), `walk.step[*].stride` (inside the group instance `walk`)",
    )


def _rate(hz: float, line: int, diags: Diagnostics) -> RateInput | None:
    span = _span(line, 8, len(number_text(hz)))
    if not (math.isfinite(hz) and MIN_RATE_HZ <= hz <= MAX_RATE_HZ):
        diags.error(
            "E307",
            f"--rate: the base rate must be between {MIN_RATE_HZ:g} Hz and {MAX_RATE_HZ:g} Hz",
            span,
            hint="for example --rate 200",
        )
        return None
    return RateInput(float(hz), span)


def _value(text: str, line: int, col: int, diags: Diagnostics) -> ValueInput:
    expr, problem = parse_expression(text, COMMAND_LINE, line, col)
    if problem is not None:
        diags.items.append(_about_a_value(problem, text))
    return ValueInput(text, _span(line, col, max(1, len(text))), expr)


def _about_a_value(problem: Diagnostic, text: str) -> Diagnostic:
    """A syntax error worded for a value rather than a file."""
    if problem.code == "E003":
        problem.message = "the value ends too early" if text.strip() else "no value after `=`"
        problem.label = "the value ends here"
    problem.hint = f"{problem.hint}; {VALUE_HINT}" if problem.hint else VALUE_HINT
    return problem


def _span(line: int, col: int, length: int) -> Span:
    return Span(file=COMMAND_LINE, line=line, col=col, end_line=line, end_col=col + length)
