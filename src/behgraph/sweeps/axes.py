"""The axes of a sweep: what varies from run to run, and the values it takes.

    Axis.parse("define", "WAIT_THRESHOLD=0.002:0.010:5")   # a range: start:stop:count
    Axis.parse("set", "lower.walk.step[*].stride=0.10,0.14")  # a list
    Axis.of_list("terrain", "terrain", "flat,rough")

An axis of kind `define` or `set` is a compiler override (`-D NAME=VALUE`, `--set PATH=VALUE`):
its values are .beh expression text, handed to the compiler as they are (a range gives numbers
written with 12 significant digits). `terrain` and `robot` axes are run options. Values are
split at top-level commas only, so a list value (`[1, 2]`) or a string with a comma stays
whole. An axis with one value is a fixed setting of every run. Malformed axes raise AxisError
(tests/test_sweep_axes.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

AxisKind = Literal["define", "set", "terrain", "robot"]
KINDS: tuple[AxisKind, ...] = ("define", "set", "terrain", "robot")
OPTION = {"define": "-D", "set": "--set", "terrain": "--terrain", "robot": "--robot"}
MAX_RANGE_COUNT = 10_000


class AxisError(ValueError):
    """An axis that cannot be read; the message names the option and the text."""


@dataclass(frozen=True)
class Axis:
    kind: AxisKind
    name: str  # the constant, the PATH.PARAM, or "terrain" / "robot"
    values: tuple[str, ...]

    @property
    def column(self) -> str:
        """The name of the axis's column in the sweep's table."""
        return self.name

    @property
    def varies(self) -> bool:
        return len(self.values) > 1

    @classmethod
    def parse(cls, kind: AxisKind, text: str) -> Axis:
        """`NAME=VALUES` of a -D or --set axis: a list `a,b,c` or a range `start:stop:count`."""
        name, equals, values = text.partition("=")
        option = OPTION[kind]
        if not equals or not name.strip():
            form = "NAME=VALUES" if kind == "define" else "PATH.PARAM=VALUES"
            raise AxisError(f"{option} {text!r}: expected {form}, e.g. {_example(kind)}")
        return cls(kind, name.strip(), parse_values(values, f"{option} {name.strip()}"))

    @classmethod
    def of_list(cls, kind: AxisKind, name: str, text: str) -> Axis:
        return cls(kind, name, parse_values(text, OPTION[kind]))


def _example(kind: AxisKind) -> str:
    if kind == "define":
        return "-D WAIT_THRESHOLD=0.002:0.010:5"
    return "--set 'lower.walk.step[*].stride=0.10,0.12,0.14'"


def parse_values(text: str, where: str) -> tuple[str, ...]:
    """A range `start:stop:count` (count values, both ends included) or a comma list."""
    text = text.strip()
    if not text:
        raise AxisError(f"{where}: no values")
    if _is_range(text):
        return _range(text, where)
    values = tuple(value.strip() for value in split_top_level(text))
    if any(not value for value in values):
        raise AxisError(f"{where}: an empty value in {text!r}")
    if len(set(values)) != len(values):
        raise AxisError(f"{where}: a value is given twice in {text!r}")
    return values


def _is_range(text: str) -> bool:
    return text.count(":") == 2 and not any(c in text for c in "\"'[],")


def _range(text: str, where: str) -> tuple[str, ...]:
    start_text, stop_text, count_text = (part.strip() for part in text.split(":"))
    try:
        start, stop = float(start_text), float(stop_text)
        count = int(count_text)
    except ValueError:
        raise AxisError(
            f"{where}: {text!r} is not start:stop:count (numbers, and a whole count)"
        ) from None
    if not (math.isfinite(start) and math.isfinite(stop)):
        raise AxisError(f"{where}: {text!r}: start and stop must be finite")
    if not 1 <= count <= MAX_RANGE_COUNT:
        raise AxisError(f"{where}: {text!r}: the count must be 1 to {MAX_RANGE_COUNT}")
    if count == 1:
        return (format_number(start),)
    step = (stop - start) / (count - 1)
    whole = "." not in start_text + stop_text and step.is_integer()  # 1:5:5 -> 1, 2, 3, 4, 5
    values = tuple(
        str(int(start + i * step)) if whole else format_number(start + i * step)
        for i in range(count)
    )
    if len(set(values)) != count:
        raise AxisError(f"{where}: {text!r}: the values are too close to tell apart")
    return values


def format_number(value: float) -> str:
    """A number as .beh text (12 significant digits: 0.1 + 2 * 0.02 is 0.14, not 0.14000000001)."""
    text = format(value, ".12g")
    return text if any(c in text for c in ".en") else f"{text}.0"


def split_top_level(text: str) -> list[str]:
    """`text` split at the commas outside brackets, parentheses and quotes."""
    parts: list[str] = []
    depth, quote, start = 0, "", 0
    for index, char in enumerate(text):
        if quote:
            quote = "" if char == quote else quote
        elif char in "\"'":
            quote = char
        elif char in "([{":
            depth += 1
        elif char in ")]}":
            depth -= 1
        elif char == "," and depth == 0:
            parts.append(text[start:index])
            start = index + 1
    parts.append(text[start:])
    return parts
