"""Completion from what the compiler knows about the text before the cursor: after `inst.` the
ports valid on that side of the arrow (outputs before `->` and after `by`, inputs after `->`,
of the source's class and type where it is known), type and group names after `=`, levels after
`at`, parameter names inside `Type(…)`, implementation names from the installed catalogs inside
`impl "…"`; otherwise the instances in scope and the statement keywords."""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass

from lsprotocol import types

from behgraph.compiler import ast
from behgraph.compiler.schedule import PortClass
from behgraph.lsp.documents import Analysis
from behgraph.lsp.positions import text_lines

_NAME = r"[A-Za-z_][A-Za-z0-9_]*"
_AFTER_DOT = re.compile(rf"({_NAME})\s*(?:\[[^\]]*\])?\s*\.\s*({_NAME})?$")
_IMPL = re.compile(r'\bimpl\s+"([^"]*)$')
_ARGS = re.compile(rf"=\s*({_NAME})\s*\(([^()]*)$")
_TYPE = re.compile(rf"^\s*{_NAME}\s*(?:\[[^\]]*\])?\s*=\s*({_NAME})?$")
_LEVEL = re.compile(rf"\)\s*at\s+({_NAME})?$")
_ENDPOINT = re.compile(rf"({_NAME})\s*(?:\[[^\]]*\])?\s*\.\s*({_NAME})")
STATEMENTS = ("import", "rate", "levels", "const", "behaviour", "plant", "group", "priority")
MEMBERS = ("impl", "param", "sensor in", "sensor out", "control in", "control out", "optional")


@dataclass
class _Port:
    name: str
    port_class: PortClass | None  # None: a priority module's port of unknown direction
    type_text: str
    detail: str


def complete(
    analysis: Analysis, text: str, line: int, col: int, impl_names: Iterable[str]
) -> list[types.CompletionItem]:
    """Completions at (line, col) (1-based) of `text`, the document as it is now."""
    lines = text_lines(text)
    current = lines[line - 1][: col - 1] if line <= len(lines) else ""
    prefix = _prefix(lines, line, col)
    cut = max(prefix.rfind(";"), prefix.rfind("{"), prefix.rfind("}"))
    statement = prefix[cut + 1 :]
    if _IMPL.search(current) is not None:
        return [
            _item(name, types.CompletionItemKind.Module, "implementation")
            for name in sorted(impl_names)
        ]
    if (match := _AFTER_DOT.search(statement)) is not None:
        return _ports(analysis, prefix, statement[: match.start()], match.group(1))
    if (match := _ARGS.search(statement)) is not None:
        return _params(analysis, match.group(1), match.group(2))
    if _LEVEL.search(statement) is not None:
        root = _root(analysis)
        stmts = root.levels[:1] if root is not None else []
        levels = [level.name for stmt in stmts for level in stmt.levels]
        return [_item(name, types.CompletionItemKind.EnumMember, "level") for name in levels]
    if _TYPE.search(statement) is not None:
        return _types(analysis)
    return _statement_start(analysis, statement)


def _prefix(lines: list[str], line: int, col: int) -> str:
    """The text before the cursor, `//` comments dropped."""
    last = lines[line - 1][: col - 1] if line <= len(lines) else ""
    return re.sub(r"//[^\n]*", "", "\n".join([*lines[: line - 1], last]))


def _root(analysis: Analysis) -> ast.Module | None:
    return analysis.result.module


def _ports(
    analysis: Analysis, prefix: str, before: str, instance: str
) -> list[types.CompletionItem]:
    """The ports of `instance` valid at the cursor; `before`: the statement up to `instance`."""
    ports = _ports_of(analysis, instance, prefix)
    arrow = before.rfind("->")
    after_by = re.search(r"\bby\s*$", before) is not None
    wanted_input = arrow >= 0 and not after_by and not re.search(r"\bby\b", before[arrow:])
    source = _ENDPOINT.search(before[:arrow]) if arrow >= 0 else None
    source_port = (
        _port_named(analysis, source.group(1), source.group(2), prefix) if source else None
    )
    items = []
    for port in ports:
        if port.port_class is not None and port.port_class.is_input != wanted_input:
            continue
        if wanted_input and source_port is not None and source_port.port_class is not None:
            if (
                port.port_class is not None
                and port.port_class.is_sensor != source_port.port_class.is_sensor
            ):
                continue
            if port.type_text and source_port.type_text and port.type_text != source_port.type_text:
                continue
        items.append(_item(port.name, types.CompletionItemKind.Field, port.detail))
    return items


def _ports_of(analysis: Analysis, instance: str, before: str) -> list[_Port]:
    body = _enclosing_body(analysis, before)
    if body is None:
        return []
    stmt = next((s for s in body.instances if s.name == instance), None)
    if stmt is not None:
        decl = _type_decl(analysis, stmt.type_name)
        if decl is not None:
            return [
                _Port(
                    p.name,
                    p.port_class,
                    _type_key(p.type),
                    f"{p.port_class.value.replace('_', ' ')}: {p.type.name}",
                )
                for p in decl.ports
            ]
        group = _group_decl(analysis, stmt.type_name)
        if group is not None:
            return [
                _Port(e.name, _export_class(analysis, group, e), "", "export")
                for e in group.exports
            ]
        return []
    prio = next((p for p in body.priorities if p.name == instance), None)
    if prio is None:
        return []
    in_class = PortClass(f"{prio.port_class}_in")
    out_class = PortClass(f"{prio.port_class}_out")
    key = _type_key(prio.type)
    slots = [_Port(s.name, in_class, key, f"slot {k + 1}") for k, s in enumerate(prio.slots)]
    return [*slots, _Port("out", out_class, key, "the winner")]


def _port_named(analysis: Analysis, instance: str, port: str, before: str) -> _Port | None:
    return next((p for p in _ports_of(analysis, instance, before) if p.name == port), None)


def _export_class(
    analysis: Analysis, group: ast.GroupDecl, export: ast.ExportStmt
) -> PortClass | None:
    if not export.targets:
        return None
    target = export.targets[0]
    stmt = next((s for s in group.instances if s.name == target.instance), None)
    decl = _type_decl(analysis, stmt.type_name) if stmt is not None else None
    port = next((p for p in decl.ports if p.name == target.port), None) if decl else None
    return port.port_class if port is not None else None


def _enclosing_body(analysis: Analysis, before: str) -> ast.Body | None:
    """The group being written (the last `group NAME {` not closed before the cursor), else
    the file."""
    root = _root(analysis)
    if root is None:
        return None
    inside: str | None = None
    for match in re.finditer(rf"\bgroup\s+({_NAME})\s*\{{", before):
        rest = before[match.end() :]
        if rest.count("{") >= rest.count("}"):
            inside = match.group(1)
    group = _group_decl(analysis, inside) if inside is not None else None
    return group if group is not None else root


def _type_decl(analysis: Analysis, name: str) -> ast.BehaviourDecl | None:
    return next((d for m in analysis.modules for d in m.behaviours if d.name == name), None)


def _group_decl(analysis: Analysis, name: str) -> ast.GroupDecl | None:
    return next((g for m in analysis.modules for g in m.groups if g.name == name), None)


def _type_key(ref: ast.TypeRef) -> str:
    return ref.name + "".join(f"[{d.value}]" for d in ref.dims)


def _params(analysis: Analysis, type_name: str, written: str) -> list[types.CompletionItem]:
    current = written.rsplit(",", 1)[-1]
    if "=" in current:
        return []
    decl = _type_decl(analysis, type_name)
    params = decl.params if decl is not None else []
    group = _group_decl(analysis, type_name)
    if group is not None:
        params = group.params
    given = set(re.findall(rf"({_NAME})\s*=", written))
    return [
        _item(
            p.name,
            types.CompletionItemKind.Property,
            f"{p.type.name}" + (" (required)" if p.default is None else ""),
            insert=f"{p.name} = ",
        )
        for p in params
        if p.name not in given
    ]


def _types(analysis: Analysis) -> list[types.CompletionItem]:
    items = []
    for module in analysis.modules:
        for decl in module.behaviours:
            items.append(
                _item(
                    decl.name,
                    types.CompletionItemKind.Class,
                    "plant" if decl.is_plant else "behaviour",
                )
            )
        for group in module.groups:
            items.append(_item(group.name, types.CompletionItemKind.Module, "group"))
    return items


def _statement_start(analysis: Analysis, statement: str) -> list[types.CompletionItem]:
    if not re.fullmatch(rf"\s*({_NAME})?", statement):
        return []
    root = _root(analysis)
    items = [_item(k, types.CompletionItemKind.Keyword, "keyword") for k in (*STATEMENTS, *MEMBERS)]
    if root is not None:
        items += [
            _item(s.name, types.CompletionItemKind.Variable, s.type_name) for s in root.instances
        ]
        items += [
            _item(p.name, types.CompletionItemKind.Variable, "priority") for p in root.priorities
        ]
    return items


def _item(
    label: str, kind: types.CompletionItemKind, detail: str, insert: str | None = None
) -> types.CompletionItem:
    return types.CompletionItem(label=label, kind=kind, detail=detail, insert_text=insert)
