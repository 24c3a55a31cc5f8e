"""Diagnostics: what the compiler says about a file, with stable codes and source positions.

Codes: E0xx syntax, E1xx names, E2xx types, E3xx structure and passes, W… warnings. Each code's
meaning is listed in CODES and documented (bad and fixed example) in docs/language.md.
"""

from __future__ import annotations

from enum import StrEnum
from typing import TypedDict, Unpack

from pydantic import BaseModel, Field

from behgraph.compiler.span import Span
from behgraph.compiler.trusted import trusted


class Severity(StrEnum):
    ERROR = "error"
    WARNING = "warning"


CODES: dict[str, str] = {
    "E001": "unexpected token",
    "E002": "unexpected character",
    "E003": "unexpected end of file",
    "E004": "not UTF-8 text",
    "E005": "nesting too deep",
    "E006": "file too large",
    "E101": "unknown type or group",
    "E102": "unknown instance",
    "E103": "unknown port",
    "E104": "unknown level",
    "E105": "unknown parameter",
    "E106": "duplicate name",
    "E107": "unknown name in an expression",
    "E108": "file or import not found or unreadable",
    "E109": "import cycle",
    "E110": "unknown implementation",
    "E111": "missing required parameter",
    "E112": "`$i` outside an instance array",
    "E113": "`-D` names no declared constant",
    "E114": "`--set` names no instance",
    "E115": "`--set` names no parameter of the instance",
    "E116": "malformed override name or path",
    "E120": "file refused by the file-access policy",
    "E121": "`path` parameter refused by the file-access policy",
    "E122": "`path` parameter names no readable file",
    "E201": "type or shape mismatch",
    "E202": "unit mismatch",
    "E203": "parameter value does not fit its type",
    "E204": "index out of range",
    "E205": "array not indexed, or scalar indexed",
    "E206": "`*` sizes differ",
    "E207": "invalid expression",
    "E208": "array size not a positive integer",
    "E209": "`-D` value of another kind than the constant",
    "E213": "table edge: the table has the wrong shape for the names the `for` binds",
    "E214": "table edge: a table entry is not an integer index (or -1)",
    "E215": "table edge: an entry indexes outside its array",
    "E216": "table edge: a name bound twice, or bound and never used",
    "E220": "value or evaluation beyond the limits",
    "E301": "port class violation",
    "E302": "edge against the pass direction",
    "E303": "cycle within a pass",
    "E304": "two writers on one input without an arbiter",
    "E305": "required input unconnected",
    "E306": "divisor not a positive integer",
    "E307": "missing or invalid rate or levels",
    "E308": "equal priorities",
    "E310": "level missing or not allowed",
    "E311": "not exactly one plant instance",
    "E312": "imported file holds instances or edges",
    "E313": "invalid timeout or arbitration",
    "E314": "rate or levels given twice",
    "E315": "plant port of a class a plant cannot have",
    "E316": "more than one `*` in an endpoint",
    "E317": "group contains itself",
    "E318": "behaviour type without implementation",
    "E319": "`optional` on an output",
    "E320": "output export with more than one target",
    "E321": "graph too large once arrays and groups are expanded",
    "E999": "internal compiler error",
    "W001": "empty file",
    "W101": "declared but never used",
    "W102": "group parameter never used",
    "W103": "constant never used",
    "W301": "output connected to nothing",
    "W302": "timeout shorter than one cycle",
    "W303": "arbiter output connected to nothing",
    "W308": "conflicting priorities",
}


class Label(BaseModel):
    """A secondary span with a short message, rendered under its own source line."""

    span: Span
    message: str = ""


class Diagnostic(BaseModel):
    code: str
    severity: Severity
    message: str
    span: Span | None = None
    label: str = ""  # printed after the caret of the primary span
    hint: str | None = None
    notes: list[str] = Field(default_factory=list)
    labels: list[Label] = Field(default_factory=list)

    @property
    def is_error(self) -> bool:
        return self.severity is Severity.ERROR

    def to_record(self) -> dict[str, object]:
        """The flat form of `beh lint --format json`."""
        span = self.span
        return {
            "file": span.file if span else None,
            "line": span.line if span else None,
            "col": span.col if span else None,
            "end_line": span.end_line if span else None,
            "end_col": span.end_col if span else None,
            "severity": self.severity.value,
            "code": self.code,
            "message": self.message,
            "hint": self.hint,
            "notes": list(self.notes),
        }


class Extra(TypedDict, total=False):
    """The optional parts of a diagnostic, as `error(...)` and `warning(...)` take them."""

    label: str
    hint: str | None
    notes: list[str]
    labels: list[Label]


def _diagnostic(
    code: str, severity: Severity, message: str, span: Span | None, extra: Extra
) -> Diagnostic:
    """Built without re-validation (compiler/trusted.py): a file with errors on every line
    makes one per line. The lists are copied, as validation would."""
    return trusted(
        Diagnostic,
        {
            "code": code,
            "severity": severity,
            "message": message,
            "span": span,
            "label": extra.get("label", ""),
            "hint": extra.get("hint") or f"see `{code}` in docs/language.md (Diagnostics)",
            "notes": list(extra.get("notes", ())),
            "labels": list(extra.get("labels", ())),
        },
    )


def error(code: str, message: str, span: Span | None, **extra: Unpack[Extra]) -> Diagnostic:
    return _diagnostic(code, Severity.ERROR, message, span, extra)


def warning(code: str, message: str, span: Span | None, **extra: Unpack[Extra]) -> Diagnostic:
    return _diagnostic(code, Severity.WARNING, message, span, extra)


class Diagnostics:
    """Collects diagnostics; one instance per compilation."""

    def __init__(self) -> None:
        self.items: list[Diagnostic] = []

    def error(self, code: str, message: str, span: Span | None, **extra: Unpack[Extra]) -> None:
        self.items.append(error(code, message, span, **extra))

    def warning(self, code: str, message: str, span: Span | None, **extra: Unpack[Extra]) -> None:
        self.items.append(warning(code, message, span, **extra))

    @property
    def has_errors(self) -> bool:
        return any(d.is_error for d in self.items)
