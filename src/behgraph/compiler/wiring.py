"""Wiring: endpoints resolved to ports, edges to copies, priority modules and suppression /
inhibition clauses to arbiters. Part of elaboration: the Elaborator owns one Wiring."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Literal, Protocol

from behgraph.compiler import ast
from behgraph.compiler.diagnostics import Diagnostics, Label
from behgraph.compiler.expressions import (
    EvalError,
    Suggestions,
    Value,
    close_match,
    did_you_mean,
)
from behgraph.compiler.graph import Copy, FlatArbiter, FlatPort, Graph
from behgraph.compiler.schedule import PortClass, PortType, Timeout
from behgraph.compiler.scope import (
    MAX_COUNT,
    Member,
    PortInfo,
    PortSel,
    Resolved,
    Scope,
    rejected_member,
)
from behgraph.compiler.span import Span
from behgraph.compiler.types import PORT_BASES, resolve_type, same_type
from behgraph.compiler.wording import class_text, class_word, listing, number_text, type_word


class Elaboration(Protocol):
    """What wiring needs from the elaborator: its tables, and name, size and member lookups."""

    diags: Diagnostics
    graph: Graph
    port_infos: dict[str, dict[str, PortInfo] | None]
    rejected_ports: set[tuple[str, str]]  # (type, port) whose declaration was rejected

    def lookup_global(self, name: str, span: Span) -> Value: ...

    def report(self, exc: EvalError) -> None: ...

    def size(self, bracket: ast.Bracket) -> int: ...

    def array_size(self, size: ast.Bracket | None) -> int | None: ...

    def declare_member(self, scope: Scope, name: str, member: Member) -> bool: ...


def _flat_index(element: object) -> int:
    """A behaviour's or priority module's member element: its index in the flat graph."""
    assert isinstance(element, int), element
    return element


class Wiring:
    """Endpoint, edge and arbiter elaboration into the elaborator's graph. Entry points:
    `edge`, `priority` and `port_selection` (for exports)."""

    def __init__(self, elaboration: Elaboration) -> None:
        self.elaboration = elaboration
        self.diags = elaboration.diags
        self.graph = elaboration.graph
        self.port_infos = elaboration.port_infos
        self.writers: dict[int, list[Span]] = {}  # input port -> the spans of its writers
        # per scope (kept alive here, so its id stays its own): its member names as indexed
        self._member_names: dict[int, tuple[Scope, int, Suggestions]] = {}

    @property
    def rate(self) -> float:
        return self.graph.base_rate_hz

    # ---- endpoints --------------------------------------------------------------------------
    def port_selection(self, ep: ast.Endpoint, scope: Scope) -> PortSel | None:
        """The port that `ep` names, with the instance part indexed (for exports)."""
        resolved = self._resolve(ep, scope, allow_port_array=True)
        if resolved is None:
            return None
        return resolved  # type: ignore[return-value]

    def excuse_endpoint(self, ep: ast.Endpoint, scope: Scope) -> None:
        """The port `ep` names belongs to a rejected statement: the connection lints pass
        over it (its being unconnected follows from the error already reported)."""
        member = scope.members.get(ep.instance)
        if member is not None:
            self._excuse_meant(member, ep.port)

    def _resolve(
        self, ep: ast.Endpoint, scope: Scope, allow_port_array: bool = False
    ) -> Resolved | PortSel | None:
        resolved = self._resolve_member(ep, scope, allow_port_array)
        if resolved is None:
            self.excuse_endpoint(ep, scope)
        return resolved

    def _member_suggestions(self, scope: Scope) -> Suggestions:
        """The names of the scope's members, indexed once for all its unknown instances (and
        again if members were added since)."""
        known = self._member_names.get(id(scope))
        if known is None or known[1] != len(scope.members):
            known = (scope, len(scope.members), Suggestions(scope.members))
            self._member_names[id(scope)] = known
        return known[2]

    def _resolve_member(
        self, ep: ast.Endpoint, scope: Scope, allow_port_array: bool
    ) -> Resolved | PortSel | None:
        member = scope.members.get(ep.instance)
        if member is None:
            meant = self._member_suggestions(scope).close_match(ep.instance)
            if meant is not None:
                self._excuse_meant(scope.members[meant], ep.port)
            self.diags.error(
                "E102",
                f"unknown instance `{ep.instance}`",
                ep.span,
                hint=(f"did you mean `{meant}`?" if meant else None)
                or (
                    "names inside a group refer to the group's own instances"
                    if scope.group is not None
                    else None
                ),
            )
            return None
        if member.kind == "error" or not member.elements:
            return None  # its statement was rejected, and reported
        if (
            not allow_port_array
            and member.kind == "behaviour"
            and not member.is_array
            and ep.instance_index is None
            and ep.port_index is None
        ):
            simple = self._scalar_port(member, ep)
            if simple is not None:
                return simple
        elements = self._pick(member, ep.instance_index, ep, ep.instance)
        if elements is None:
            return None
        selections = [self._member_ports(member, element, ep) for element in elements]
        if any(sel is None for sel in selections):
            return None
        first = selections[0]
        assert first is not None
        if first.is_array and ep.port_index is None:
            if allow_port_array and len(elements) == 1:
                return first
            self.diags.error(
                "E205",
                f"`{ep.port}` is a port array of {len(first.elements)}; index it",
                ep.span,
                hint=f"`{ep.instance}.{ep.port}[0]`, or `[*]` for every element",
            )
            return None
        port_picks = self._pick_port(first, ep)
        if port_picks is None:
            return None
        star_instance = ep.instance_index is not None and ep.instance_index.is_star
        star_port = ep.port_index is not None and ep.port_index.is_star
        if star_instance and star_port:
            self.diags.error(
                "E316",
                "more than one `*` in an endpoint",
                ep.span,
                hint="pair one index at a time; write separate edges for the rest",
            )
            return None
        entries: list[list[int]] = []
        for sel in selections:
            assert sel is not None
            for k in port_picks:
                entries.append(sel.elements[k])
        if allow_port_array:
            return PortSel(first.port_class, first.type, entries, False)
        return Resolved(entries, star_instance or star_port, first.port_class, first.type)

    def _scalar_port(self, member: Member, ep: ast.Endpoint) -> Resolved | None:
        """The common case `name.port` (no arrays), resolved without building selections."""
        instance = self.graph.instances[_flat_index(member.elements[0])]
        info = (self.port_infos.get(instance.type_name) or {}).get(ep.port)
        if info is None or info.size is not None:
            return None  # the general path reports it
        return Resolved([[instance.ports[ep.port]]], False, info.port_class, info.type)

    def _pick(
        self, member: Member, bracket: ast.Bracket | None, ep: ast.Endpoint, name: str
    ) -> list[object] | None:
        if not member.is_array:
            if bracket is not None:
                self.diags.error(
                    "E205",
                    f"`{name}` is not an array",
                    bracket.span,
                    hint=f"write `{name}.{ep.port}`",
                )
                return None
            return member.elements
        if bracket is None:
            self.diags.error(
                "E205",
                f"`{name}` is an array of {len(member.elements)}; index it",
                ep.span,
                hint=f"`{name}[0].{ep.port}`, or `{name}[*].{ep.port}` for all",
            )
            return None
        picks = self._index(bracket, len(member.elements), name)
        return None if picks is None else [member.elements[k] for k in picks]

    def _pick_port(self, sel: PortSel, ep: ast.Endpoint) -> list[int] | None:
        if not sel.is_array:
            if ep.port_index is not None:
                self.diags.error(
                    "E205",
                    f"port `{ep.port}` is not a port array",
                    ep.port_index.span,
                    hint="remove the index",
                )
                return None
            return [0]
        assert ep.port_index is not None
        return self._index(ep.port_index, len(sel.elements), ep.port)

    def _index(self, bracket: ast.Bracket, size: int, name: str) -> list[int] | None:
        if bracket.is_star:
            return list(range(size))
        value: Value = bracket.value
        if isinstance(value, str):
            try:
                value = self.elaboration.lookup_global(value, bracket.span)
            except EvalError as exc:
                self.elaboration.report(exc)
                return None
        if isinstance(value, bool) or not isinstance(value, int):
            self.diags.error("E207", f"an index must be an integer, found {value!r}", bracket.span)
            return None
        if not 0 <= value < size:
            self.diags.error(
                "E204",
                f"index {value} out of range for `{name}` of {size}",
                bracket.span,
                hint=f"valid indices are 0 to {size - 1}",
            )
            return None
        return [value]

    def _member_ports(self, member: Member, element: object, ep: ast.Endpoint) -> PortSel | None:
        if member.kind == "behaviour":
            instance = self.graph.instances[_flat_index(element)]
            infos = self.port_infos.get(instance.type_name) or {}
            info = infos.get(ep.port)
            if info is None and (instance.type_name, ep.port) in self.elaboration.rejected_ports:
                return None  # its declaration was rejected, and reported
            if info is None:
                self._excuse_meant(member, close_match(ep.port, infos))
                self._unknown_port(f"`{instance.type_name}` has no port", ep, infos)
                return None
            if info.size is None:
                ids = [[instance.ports[ep.port]]]
            else:
                ids = [[instance.ports[f"{ep.port}[{k}]"]] for k in range(info.size)]
            return PortSel(info.decl.port_class, info.type, ids, info.size is not None)
        if member.kind == "priority":
            arbiter = self.graph.arbiters[_flat_index(element)]
            names = self._arbiter_port_names(arbiter)
            if ep.port not in names:
                self._unknown_port(f"priority module `{ep.instance}` has no port", ep, names)
                return None
            port = self.graph.ports[names[ep.port]]
            return PortSel(port.port_class, port.type, [[port.id]], False)
        exports: dict[str, PortSel | None] = element  # type: ignore[assignment]
        sel = exports.get(ep.port)
        if sel is None:
            if ep.port in exports:
                return None  # a rejected export: its error is reported
            self._excuse_meant(member, close_match(ep.port, exports))
            self._unknown_port(
                f"group instance `{ep.instance}` exports no port", ep, exports, "it exports"
            )
            return None
        return sel

    def _excuse_meant(self, member: Member, port: str | None) -> None:
        """A misspelt endpoint probably meant `port` of `member`: that port's being unconnected
        follows from the misspelling, so the connection lints pass over it."""
        if port is None or member.kind == "priority":
            return
        if member.kind == "group":
            for exports in member.elements:
                sel = exports.get(port)  # type: ignore[attr-defined]
                if sel is not None:
                    self.graph.excused.update(i for ids in sel.elements for i in ids)
            return
        for element in member.elements:
            ports = self.graph.instances[_flat_index(element)].ports
            self.graph.excused.update(
                port_id
                for name, port_id in ports.items()
                if name == port or name.startswith(port + "[")
            )

    def _unknown_port(
        self, what: str, ep: ast.Endpoint, names: Iterable[str], listed: str = "its ports are"
    ) -> None:
        self.diags.error(
            "E103",
            f"{what} `{ep.port}`",
            ep.span,
            hint=did_you_mean(ep.port, names) or listing(listed, names),
        )

    def _arbiter_port_names(self, arbiter: FlatArbiter) -> dict[str, int]:
        names = {self.graph.ports[i].name: i for i in arbiter.inputs}
        names["out"] = arbiter.output
        return names

    # ---- priority modules and arbiters ----------------------------------------------------
    def priority(self, decl: ast.PriorityDecl, scope: Scope) -> None:
        count = self.elaboration.array_size(decl.size)
        if decl.size is not None and count is None:
            scope.members.setdefault(decl.name, rejected_member(decl.span))
            return
        member = Member("priority", decl.span, count is not None, [])
        if not self.elaboration.declare_member(scope, decl.name, member):
            return
        try:
            port_type = resolve_type(decl.type, PORT_BASES, self.elaboration.size)
        except EvalError as exc:
            self.elaboration.report(exc)
            return
        assert isinstance(port_type, PortType)
        seen: dict[str, Span] = {}
        slots: list[ast.Slot] = []
        for slot in decl.slots:
            if slot.name in seen:
                self.diags.error(
                    "E308",
                    f"slot `{slot.name}` appears twice: equal priorities",
                    slot.span,
                    labels=[Label(span=seen[slot.name], message="first here")],
                    hint="each slot has its own priority; name them differently",
                )
            elif slot.name == "out":
                self.diags.error(
                    "E106",
                    "a slot cannot be called `out`",
                    slot.span,
                    hint="`out` is the priority module's output port",
                )
            else:
                seen[slot.name] = slot.span
                slots.append(slot)
        indices: list[int | None] = list(range(count)) if count is not None else [None]
        for index in indices:
            path = scope.prefix + decl.name + ("" if index is None else f"[{index}]")
            arbiter = self._new_arbiter(
                path,
                "priority",
                decl.port_class,
                port_type,
                [s.name for s in slots],
                None,
                decl.span,
            )
            member.elements.append(arbiter)

    def _new_arbiter(
        self,
        path: str,
        kind: Literal["priority", "suppress", "inhibit"],
        port_class: Literal["sensor", "control"],
        port_type: PortType,
        input_names: list[str],
        timeout: Timeout | None,
        span: Span,
        input_types: Mapping[str, PortType] | None = None,
    ) -> int:
        """`input_types`: the inputs whose type is not the wire's (an inhibitor's)."""
        index = len(self.graph.arbiters)
        own_types = input_types or {}
        in_class = PortClass(f"{port_class}_in")
        out_class = PortClass(f"{port_class}_out")
        inputs = [
            self._arbiter_port(
                path, name, in_class, own_types.get(name, port_type), index, span, required=True
            )
            for name in input_names
        ]
        output = self._arbiter_port(path, "out", out_class, port_type, index, span, False)
        self.graph.arbiters.append(
            FlatArbiter(
                path=path,
                kind=kind,
                port_class=port_class,
                inputs=inputs,
                output=output,
                timeout=timeout,
                span=span,
            )
        )
        return index

    def _arbiter_port(
        self,
        owner: str,
        name: str,
        port_class: PortClass,
        port_type: PortType,
        index: int,
        span: Span,
        required: bool,
    ) -> int:
        port_id = len(self.graph.ports)
        self.graph.ports.append(
            FlatPort(
                id=port_id,
                owner=owner,
                name=name,
                port_class=port_class,
                type=port_type,
                required=required,
                owner_kind="a",
                owner_index=index,
                span=span,
            )
        )
        return port_id

    # ---- edges ----------------------------------------------------------------------------
    def edge(self, edge: ast.EdgeStmt, scope: Scope) -> None:
        """Wire one edge; if it is rejected, the ports it names are excused from the
        connection lints (their being unconnected follows from the error already reported)."""
        src = self._resolve(edge.src, scope)
        dst = self._resolve(edge.dst, scope)
        clause_ends: list[Resolved] = []  # the `by` endpoints, as they are resolved
        if (
            isinstance(src, Resolved)
            and isinstance(dst, Resolved)
            and self._connect(edge, src, dst, scope, clause_ends)
        ):
            return
        for resolved in (src, dst, *clause_ends):
            if isinstance(resolved, Resolved):
                for entry in resolved.entries:
                    self.graph.excused.update(entry)
        for clause in edge.arbitrations:
            self.excuse_endpoint(clause.by, scope)

    def _connect(
        self,
        edge: ast.EdgeStmt,
        src: Resolved,
        dst: Resolved,
        scope: Scope,
        clause_ends: list[Resolved],
    ) -> bool:
        if not self._compatible(src, dst, edge.src, edge.dst):
            return False
        pairs = self._pairs(src, dst, edge)
        if pairs is None:
            return False
        if edge.delayed and edge.arbitrations:
            self.diags.error(
                "E313",
                "a delayed edge cannot be suppressed or inhibited",
                edge.arbitrations[0].span,
                hint="delay the suppressing edge instead, or drop `delayed`",
            )
            return False
        sources = [src_ids[0] for src_ids, _ in pairs]
        for j, clause in enumerate(edge.arbitrations, start=1):
            wrapped = self._arbitrate(clause, j, sources, pairs, src, scope, edge, clause_ends)
            if wrapped is None:
                return False
            sources = wrapped
        for source, (_, dst_ids) in zip(sources, pairs, strict=True):
            for dst_id in dst_ids:
                self._copy(source, dst_id, edge.delayed, edge.span)
        return True

    def _compatible(
        self, src: Resolved, dst: Resolved, src_ep: ast.Endpoint, dst_ep: ast.Endpoint
    ) -> bool:
        if src.port_class.is_input:
            self.diags.error(
                "E301",
                f"`{src_ep}` is an input; an edge starts at an output",
                src_ep.span,
                hint=f"did you mean `{dst_ep} -> {src_ep}`?"
                if not dst.port_class.is_input
                else None,
            )
            return False
        if not dst.port_class.is_input:
            self.diags.error(
                "E301",
                f"`{dst_ep}` is an output; an edge ends at an input",
                dst_ep.span,
                hint="edges go from an output to an input",
            )
            return False
        if src.port_class.is_sensor != dst.port_class.is_sensor:
            self.diags.error(
                "E301",
                f"`{class_text(src.port_class)}` cannot feed `{class_text(dst.port_class)}`",
                dst_ep.span,
                labels=[Label(span=src_ep.span, message=class_text(src.port_class))],
                hint="sensor outputs feed sensor inputs, control outputs feed control inputs",
            )
            return False
        return self._same_type(src.type, dst.type, src_ep, dst_ep)

    def _same_type(self, a: PortType, b: PortType, a_ep: ast.Endpoint, b_ep: ast.Endpoint) -> bool:
        if not same_type(a, b):
            self.diags.error(
                "E201",
                f"type mismatch: `{a_ep}` is {type_word(a)}, `{b_ep}` is {type_word(b)}",
                b_ep.span,
                labels=[Label(span=a_ep.span, message=f"this is {type_word(a)}")],
                hint="both ends of an edge carry the same type and shape",
            )
            return False
        if a.unit and b.unit and a.unit != b.unit:
            self.diags.error(
                "E202",
                f"unit mismatch: `{a_ep}` is in {a.unit}, `{b_ep}` in {b.unit}",
                b_ep.span,
                labels=[Label(span=a_ep.span, message=f"in {a.unit}")],
                hint="convert in a behaviour, or fix the declared unit",
            )
            return False
        return True

    def _pairs(
        self, src: Resolved, dst: Resolved, edge: ast.EdgeStmt
    ) -> list[tuple[list[int], list[int]]] | None:
        if src.star and dst.star:
            if len(src.entries) != len(dst.entries):
                self.diags.error(
                    "E206",
                    f"`*` stands for {len(src.entries)} on the left but "
                    f"{len(dst.entries)} on the right",
                    edge.span,
                    hint="pair arrays of the same size",
                )
                return None
            return list(zip(src.entries, dst.entries, strict=True))
        if src.star:
            self.diags.error(
                "E304",
                f"`{edge.src}` gives `{edge.dst}` {len(src.entries)} writers",
                edge.span,
                hint="an input has one writer; combine them with a priority module",
            )
            return None
        return [(src.entries[0], entry) for entry in dst.entries]

    def _arbitrate(
        self,
        clause: ast.Arbitration,
        j: int,
        sources: list[int],
        pairs: list[tuple[list[int], list[int]]],
        src: Resolved,
        scope: Scope,
        edge: ast.EdgeStmt,
        clause_ends: list[Resolved],
    ) -> list[int] | None:
        by = self._resolve(clause.by, scope)
        if not isinstance(by, Resolved):
            return None
        clause_ends.append(by)
        if by.port_class.is_input or by.port_class.is_sensor != src.port_class.is_sensor:
            self.diags.error(
                "E301",
                f"`{clause.by}` must be a {class_word(src.port_class)} output",
                clause.by.span,
                hint="the suppressing (inhibiting) message comes from an output of "
                "the same class as the wire",
            )
            return None
        if clause.kind == "suppress" and not self._same_type(
            src.type, by.type, edge.src, clause.by
        ):
            return None
        if by.star and len(by.entries) != len(pairs):
            self.diags.error(
                "E206",
                f"`*` stands for {len(by.entries)} in `{clause.by}` but the "
                f"edge has {len(pairs)} wires",
                clause.by.span,
            )
            return None
        by_ids = [by.entries[k if by.star else 0][0] for k in range(len(pairs))]
        if any(by_id == source for by_id, source in zip(by_ids, sources, strict=True)):
            verb = "suppress" if clause.kind == "suppress" else "inhibit"
            self.diags.error(
                "E313",
                f"`{clause.by}` would {verb} its own message",
                clause.by.span,
                labels=[Label(span=edge.src.span, message="the same output")],
                hint=f"a wire is {clause.kind}ed by a different output; "
                "remove the clause or name the other output",
            )
            return None
        timeout = self._timeout(clause.timeout)
        port_class: Literal["sensor", "control"] = (
            "sensor" if src.port_class.is_sensor else "control"
        )
        controller = "suppressor" if clause.kind == "suppress" else "inhibitor"
        outputs: list[int] = []
        for by_id, source, (_, dst_ids) in zip(by_ids, sources, pairs, strict=True):
            target = self.graph.ports[dst_ids[0]]
            path = f"{target.path}:{clause.kind}{j}"
            index = self._new_arbiter(
                path,
                clause.kind,
                port_class,
                src.type,
                [controller, "subsumed"],
                timeout,
                clause.span,
                input_types={controller: by.type},
            )
            arbiter = self.graph.arbiters[index]
            self._copy(by_id, arbiter.inputs[0], False, edge.span)
            self._copy(source, arbiter.inputs[1], False, edge.span)
            outputs.append(arbiter.output)
        return outputs

    def _timeout(self, spec: ast.TimeoutSpec | None) -> Timeout | None:
        if spec is None:
            return None
        if spec.value * (1 if spec.unit == "cycles" else self.rate) > MAX_COUNT:
            self.diags.error(
                "E313",
                f"timeout `{number_text(spec.value)} {spec.unit}` is too long",
                spec.span,
                hint=f"at most {MAX_COUNT:g} cycles",
            )
            return None
        if spec.unit == "cycles" and not isinstance(spec.value, int):
            self.diags.error(
                "E313",
                f"`{number_text(spec.value)} cycles`: a timeout in cycles is a whole number",
                spec.span,
                hint="write whole cycles, or a time in seconds: `for 0.05 s`",
            )
            return None
        if spec.value * (1 if spec.unit == "cycles" else self.rate) < 1 - 1e-9:
            self.diags.warning(
                "W302",
                f"timeout `{number_text(spec.value)} {spec.unit}` is shorter "
                f"than one cycle ({number_text(1 / self.rate)} s)",
                spec.span,
                hint="it has no effect; drop it or make it at least one cycle",
            )
        return Timeout.at_rate(spec.value, spec.unit, self.rate)

    def _copy(self, src: int, dst: int, delayed: bool, span: Span) -> None:
        previous = self.writers.get(dst)
        if previous is not None:
            port = self.graph.ports[dst]
            self.diags.error(
                "E304",
                f"`{port.path}` has two writers",
                span,
                label="second writer",
                labels=[Label(span=previous[0], message="first writer")],
                hint="an input has one writer: combine them with a priority module "
                "or a suppression (`... suppressed by ...`)",
            )
            previous.append(span)
            self.graph.excused.add(src)  # its being unread follows from this error
            return
        self.writers[dst] = [span]
        self.graph.copies.append(Copy(src=src, dst=dst, delayed=delayed, span=span))
