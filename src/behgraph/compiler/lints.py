"""Connection lints on the checked graph: unconnected inputs, dangling outputs, unused
declarations, conflicting priorities."""

from __future__ import annotations

from behgraph.compiler import ast
from behgraph.compiler.diagnostics import Diagnostics, Label
from behgraph.compiler.graph import Graph
from behgraph.compiler.span import Span


def check_connections(graph: Graph, diags: Diagnostics) -> None:
    written = {c.dst for c in graph.copies}
    read = {c.src for c in graph.copies}
    missing: dict[tuple[Span, str], list[str]] = {}
    dangling: dict[tuple[Span, str], list[str]] = {}
    for port in graph.ports:
        if port.id in graph.excused:
            continue
        if port.owner_kind == "i":
            instance = graph.instances[port.owner_index]
            key = (instance.span, port.name.split("[")[0])
            if port.is_input:
                if port.required and port.id not in written:
                    missing.setdefault(key, []).append(port.path)
            elif port.id not in read and not instance.is_plant:
                dangling.setdefault(key, []).append(port.path)
        elif port.is_input:
            if port.required and port.id not in written:
                missing.setdefault((port.span, port.name), []).append(port.path)
        elif port.id not in read:
            arbiter = graph.arbiters[port.owner_index]
            diags.warning(
                "W303",
                f"the output of `{arbiter.path}` is connected to nothing",
                arbiter.span,
                hint="connect its `out` port, or remove it",
            )
    for (span, name), paths in missing.items():
        diags.error(
            "E305",
            f"required input `{name}` is not connected: {_paths(paths)}",
            span,
            hint=f"connect it with an edge `... -> {paths[0]};`, or declare the port `optional`",
        )
    for (span, name), paths in dangling.items():
        diags.warning(
            "W301",
            f"output `{name}` is connected to nothing: {_paths(paths)}",
            span,
            hint="connect it, or remove the port if nothing needs it",
        )


def _paths(paths: list[str]) -> str:
    shown = ", ".join(f"`{p}`" for p in paths[:3])
    return shown + (f" and {len(paths) - 3} more" if len(paths) > 3 else "")


def check_priorities(graph: Graph, diags: Diagnostics) -> None:
    """W308: two arbiters that order the same two source ports oppositely."""
    writer = {c.dst: c.src for c in graph.copies}
    order: dict[tuple[int, int], Span] = {}
    for arbiter in graph.arbiters:
        sources = [writer.get(port) for port in arbiter.inputs]
        ranked = [src for src in sources if src is not None]
        for hi, winner in enumerate(ranked):
            for loser in ranked[hi + 1 :]:
                if winner == loser:
                    continue
                reverse = order.get((loser, winner))
                if reverse is not None and reverse != arbiter.span:
                    a, b = graph.ports[winner].path, graph.ports[loser].path
                    diags.warning(
                        "W308",
                        f"conflicting priorities: `{a}` wins over `{b}` here "
                        "but loses to it elsewhere",
                        arbiter.span,
                        labels=[Label(span=reverse, message="the opposite order")],
                        hint="give the two sources one consistent order",
                    )
                order.setdefault((winner, loser), arbiter.span)


def check_unused(root: ast.Module, used: set[str], diags: Diagnostics, is_graph: bool) -> None:
    if is_graph:
        declared: list[tuple[str, str, Span]] = [
            ("plant type" if d.is_plant else "behaviour type", d.name, d.name_span)
            for d in root.behaviours
        ]
        declared += [("group", group.name, group.name_span) for group in root.groups]
        for what, name, span in declared:
            if name not in used:
                diags.warning(
                    "W101",
                    f"{what} `{name}` is never instantiated",
                    span,
                    hint="remove it, or create an instance",
                )
    for const in root.consts if is_graph else []:
        if const.name not in used:
            diags.warning(
                "W103",
                f"constant `{const.name}` is never used",
                const.span,
                hint="remove it, or use it in a parameter",
            )
