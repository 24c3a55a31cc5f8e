"""Go to definition, find references and rename, across the files of a graph and every open
file. A rename is refused, with the reason, where it would break the program: the ports and
parameters of a behaviour type are read by name by its implementation, an import names a file,
the new name must be free in its scope and a name of the language."""

from __future__ import annotations

import re
from collections.abc import Iterable

from behgraph.authoring.lexer import KEYWORDS
from behgraph.compiler.symbols import Occurrence, Symbol, SymbolIndex
from behgraph.lsp.documents import Analysis

_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


class RenameRefused(ValueError):
    """The rename would break the program; the message says why."""


def definition_of(analysis: Analysis, occurrence: Occurrence) -> Occurrence | None:
    if occurrence.is_definition:
        return occurrence
    symbol = occurrence.symbol
    found = analysis.index.definition(symbol)
    if found is None and symbol.kind == "slot" and symbol.name == "out":
        scope, name = symbol.key[1].removeprefix("priority:").rsplit(":", 1)
        found = analysis.index.definition(Symbol("priority", name, ("instance", scope, name)))
    return found


def references(
    symbol: Symbol, indexes: Iterable[SymbolIndex], include_definition: bool = True
) -> list[Occurrence]:
    """Every occurrence of `symbol` in the indexes, each place once, in file order."""
    seen: dict[tuple[str, int, int], Occurrence] = {}
    for index in indexes:
        for occurrence in index.references(symbol):
            if occurrence.is_definition and not include_definition:
                continue
            span = occurrence.span
            seen.setdefault((span.file, span.line, span.col), occurrence)
    return [seen[key] for key in sorted(seen)]


def check_rename(analysis: Analysis, occurrence: Occurrence, new_name: str | None) -> None:
    """Raise RenameRefused if renaming `occurrence`'s symbol (to `new_name`) would break."""
    symbol = occurrence.symbol
    definition = definition_of(analysis, occurrence)
    if symbol.kind == "import":
        raise RenameRefused("an import names a file: rename the file and the import's path")
    if symbol.kind in ("port", "param") and _owned_by_a_behaviour_type(analysis, symbol):
        what = "ports" if symbol.kind == "port" else "parameters"
        raise RenameRefused(
            f"`{symbol.key[1]}`'s implementation reads its {what} by name: renaming "
            f"`{symbol.name}` here would break it"
        )
    if symbol.kind == "slot" and symbol.name == "out":
        raise RenameRefused("`out` is the priority module's output port; it has no other name")
    if definition is None:
        raise RenameRefused(f"`{symbol.name}` is not declared in the files read")
    if new_name is None:
        return
    if not _IDENTIFIER.match(new_name):
        raise RenameRefused(f"`{new_name}` is not a name (letters, digits and `_`)")
    if new_name in KEYWORDS or new_name == "plant":
        raise RenameRefused(f"`{new_name}` is a keyword of the language")
    clash = _clash(analysis.index, symbol, new_name)
    if clash is not None:
        raise RenameRefused(f"`{new_name}` is already declared here: {clash.span}")


def _owned_by_a_behaviour_type(analysis: Analysis, symbol: Symbol) -> bool:
    owner = symbol.key[1]
    return any(decl.name == owner for m in analysis.modules for decl in m.behaviours)


def _clash(index: SymbolIndex, symbol: Symbol, new_name: str) -> Occurrence | None:
    """A declaration the renamed symbol would collide with (the same namespace)."""
    namespace = symbol.key[:-1]
    for occurrence in index.occurrences:
        if not occurrence.is_definition or occurrence.symbol.name != new_name:
            continue
        other = occurrence.symbol.key
        if other[:-1] == namespace:
            return occurrence
        owner = symbol.key[1] if len(symbol.key) == 3 else None
        member_of_same_owner = symbol.kind in ("port", "param", "export") and other[0] in (
            "port",
            "param",
        )
        if member_of_same_owner and len(other) == 3 and other[1] == owner:
            return occurrence  # a parameter and a port of one type share their names
    return None
