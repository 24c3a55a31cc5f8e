"""Compiler inputs from outside the source: `-D NAME=VALUE`, `--set PATH.PARAM=VALUE`, `--rate HZ`.

    from behgraph.compiler.overrides import Overrides
    Overrides(defines={"WAIT_THRESHOLD": "0.004"}, sets={"step[*].stride": "0.14"}, rate_hz=200)
    Overrides.of(defines={"TURNING": True, "TURN_X": 0.0}, sets={"drive.gain": 2})

Values are `.beh` expression text, exactly as typed on the command line; `Overrides.of` writes
Python values (bool, int, float, str, lists of them) as that text. The compiler applies overrides
before checking, so they get the same diagnostics as an edit of the source would, and records
them in the Schedule.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence

from pydantic import BaseModel, ConfigDict, Field

OverrideValue = bool | int | float | str | Sequence["OverrideValue"]


class Overrides(BaseModel):
    """Constants (`defines`), instance parameters (`sets`) and the base rate, as given."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    defines: dict[str, str] = Field(default_factory=dict)  # constant name -> .beh expression
    sets: dict[str, str] = Field(default_factory=dict)  # "inst[*].param" -> .beh expression
    rate_hz: float | None = None  # replaces the root graph's `rate N Hz`

    @classmethod
    def of(
        cls,
        defines: Mapping[str, OverrideValue] | None = None,
        sets: Mapping[str, OverrideValue] | None = None,
        rate_hz: float | None = None,
    ) -> Overrides:
        """Overrides from Python values (each written as its `.beh` literal)."""
        return cls(
            defines={name: beh_literal(value) for name, value in (defines or {}).items()},
            sets={path: beh_literal(value) for path, value in (sets or {}).items()},
            rate_hz=rate_hz,
        )

    @property
    def empty(self) -> bool:
        return not self.defines and not self.sets and self.rate_hz is None


def beh_literal(value: OverrideValue) -> str:
    """The `.beh` literal of a Python value: true/false, numbers, "strings", [lists]."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"{value!r} has no .beh literal (numbers must be finite)")
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    return "[" + ", ".join(beh_literal(item) for item in value) + "]"
