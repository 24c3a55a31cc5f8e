"""Rustc-style rendering of diagnostics: header, source line, caret, labels, hint and notes.

examples/bad.beh:7:9: error[E101]: unknown behaviour type or group `GrondContact`
  |
7 | gc[6] = GrondContact(index = $i) at compliance;
  |         ^^^^^^^^^^^^ not declared
  = hint: did you mean `GroundContact`?
"""

from __future__ import annotations

from collections.abc import Callable
from functools import lru_cache

from rich.text import Text

from behgraph.compiler.diagnostics import Diagnostic
from behgraph.compiler.span import Span

_SEVERITY_STYLE = {"error": "bold red", "warning": "bold yellow"}


# Colours one source line without changing its characters (the CLI passes the .beh lexer's).
Highlighter = Callable[[str], Text]


SHOWN_COLUMNS = 200  # a longer source line is quoted as a window round its carets


def _window(line: str, start: int, end: int) -> tuple[str, int, int]:
    """What to quote of `line` for carets from `start` to `end`: the text, where the carets
    start in it and how many there are. A line longer than SHOWN_COLUMNS is cut to a window
    round the carets, marked `…` where it was cut (a 1 MB line is never printed whole)."""
    count = max(1, min(end, len(line)) - start)
    if len(line) <= SHOWN_COLUMNS:
        return line, start, count
    count = min(count, SHOWN_COLUMNS // 2)
    left = max(0, start - (SHOWN_COLUMNS - count) // 2)
    right = min(len(line), left + SHOWN_COLUMNS)
    left = max(0, right - SHOWN_COLUMNS)
    prefix = "…" if left > 0 else ""
    suffix = "…" if right < len(line) else ""
    return prefix + line[left:right] + suffix, start - left + len(prefix), count


def render(diag: Diagnostic, sources: dict[str, str], highlight: Highlighter | None = None) -> Text:
    """The diagnostic as rich Text; `highlight`, if given, colours the quoted source lines."""
    style = _SEVERITY_STYLE[diag.severity.value]
    out = Text()
    where = f"{diag.span}: " if diag.span else ""
    out.append(where, style="bold")
    out.append(f"{diag.severity.value}[{diag.code}]", style=style)
    out.append(f": {diag.message}\n", style="bold")
    spans = [(diag.span, diag.label, style)] if diag.span else []
    spans += [(label.span, label.message, "bold blue") for label in diag.labels]
    width = max((len(str(span.line)) for span, _, _ in spans), default=1)
    gutter = " " * width + " |"
    shown_any = False
    for span, message, caret_style in spans:
        line = _source_line(sources, span)
        if line is None:
            if span is not diag.span:
                out.append(f"{' ' * width} = note: {message} at {span}\n", style="dim")
            continue
        shown_any = True
        out.append(gutter + "\n", style="bold blue")
        out.append(f"{span.line:>{width}} | ", style="bold blue")
        start = min(span.col - 1, len(line))
        end = span.end_col - 1 if span.end_line == span.line else len(line)
        line, start, count = _window(line, start, end)
        out.append(highlight(line) if highlight else line)
        out.append("\n")
        out.append(gutter, style="bold blue")
        out.append(
            " " + " " * start + "^" * count + (f" {message}" if message else "") + "\n",
            style=caret_style,
        )
    if diag.hint:
        out.append(f"{' ' * width} = ", style="bold blue")
        out.append(f"hint: {diag.hint}\n")
    for note in diag.notes:
        out.append(f"{' ' * width} = ", style="bold blue")
        out.append(f"note: {note}\n")
    if not shown_any and diag.label:
        out.append(f"{' ' * width} = note: {diag.label}\n", style="dim")
    return out


def source_lines(text: str) -> list[str]:
    """`text`'s lines as the parser counts them: `\n`, `\r\n` and a lone `\r` each end one."""
    return list(_lines(text))


@lru_cache(maxsize=16)
def _lines(text: str) -> tuple[str, ...]:
    """A file split into lines once, not once per diagnostic (str hashes are cached)."""
    parts = text.split("\n")
    lines: list[str] = []
    for k, part in enumerate(parts):
        ended_by_newline = k < len(parts) - 1
        lines += (part.removesuffix("\r") if ended_by_newline else part).split("\r")
    return tuple(lines)


def render_plain(diag: Diagnostic, sources: dict[str, str]) -> str:
    return render(diag, sources).plain


def _source_line(sources: dict[str, str], span: Span) -> str | None:
    text = sources.get(span.file)
    if text is None:
        return None
    lines = _lines(text)
    if not 1 <= span.line <= len(lines):
        return None
    line = lines[span.line - 1].rstrip("\r").expandtabs(1)
    return "".join(ch if ch.isprintable() else "?" for ch in line)
