"""Compiler inputs from outside the source: `-D NAME=VALUE`, `--set PATH.PARAM=VALUE`, `--rate HZ`.

    from behgraph.compiler.overrides import Overrides
    Overrides(defines={"WAIT_THRESHOLD": "0.004"}, sets={"step[*].stride": "0.14"}, rate_hz=200)
    Overrides.of(defines={"TURNING": True, "TURN_X": 0.0}, sets={"drive.stride": 0.12})
    Overrides.of(defines={"HEADING_HOLD": True, "HEADING_DEG": 30.0}, origin="--heading")

Values are `.beh` expression text, exactly as typed on the command line; `Overrides.of` writes
Python values (bool, int, float, str, lists of them) as that text. The compiler applies overrides
before checking, so they get the same diagnostics as an edit of the source would, and records
them in the Schedule.

A define that the user did not type as `-D` but that an option stands for (`--heading DEG` is
`-D HEADING_HOLD=true -D HEADING_DEG=DEG`) carries that option as its origin, and the compiler's
diagnostics about it name the option typed (`--heading (-D HEADING_DEG): ...`). The origin is
how a define was given, not what is compiled: it is left out of dumps (and so of cache keys).
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence

from pydantic import BaseModel, ConfigDict, Field, model_validator

OverrideValue = bool | int | float | str | Sequence["OverrideValue"]


class Overrides(BaseModel):
    """Constants (`defines`), instance parameters (`sets`) and the base rate, as given."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    defines: dict[str, str] = Field(default_factory=dict)  # constant name -> .beh expression
    sets: dict[str, str] = Field(default_factory=dict)  # "inst[*].param" -> .beh expression
    rate_hz: float | None = None  # replaces the root graph's `rate N Hz`
    # constant name -> the option that stands for its define ("--heading"); absent: a typed -D
    origins: dict[str, str] = Field(default_factory=dict, exclude=True)

    @model_validator(mode="after")
    def _origins_are_of_defines(self) -> Overrides:
        stray = sorted(set(self.origins) - set(self.defines))
        if stray:
            raise ValueError(f"origins of constants not defined: {', '.join(stray)}")
        return self

    @classmethod
    def of(
        cls,
        defines: Mapping[str, OverrideValue] | None = None,
        sets: Mapping[str, OverrideValue] | None = None,
        rate_hz: float | None = None,
        origin: str | None = None,
    ) -> Overrides:
        """Overrides from Python values (each written as its `.beh` literal); `origin`: the
        option all these defines stand for (None: typed as -D)."""
        written = {name: beh_literal(value) for name, value in (defines or {}).items()}
        return cls(
            defines=written,
            sets={path: beh_literal(value) for path, value in (sets or {}).items()},
            rate_hz=rate_hz,
            origins=dict.fromkeys(written, origin) if origin is not None else {},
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
