"""AST -> checked Graph: resolve names, evaluate parameters, expand arrays, inline groups.

Elaboration reports every name, type and structure problem it meets and goes on; the pass
checks and lints run afterwards on the Graph it built (pipeline.py). Wiring (endpoints,
edges, arbiters) is in wiring.py.
"""

from __future__ import annotations

import contextlib

from behgraph.compiler import ast
from behgraph.compiler.budget import (
    MAX_ARRAY_SIZE,
    MAX_CONST_DEPTH,
    MAX_GROUP_DEPTH,
    MAX_INSTANCES,
    MAX_PORTS,
    SizeCounter,
)
from behgraph.compiler.diagnostics import Diagnostics, Extra, Label
from behgraph.compiler.expressions import (
    FINITE_HINT,
    INT_MAX,
    NOT_NUMBERS,
    Env,
    EvalCost,
    EvalError,
    Suggestions,
    Value,
    close_match,
    did_you_mean,
    evaluate,
)
from behgraph.compiler.file_access import FileAccess
from behgraph.compiler.graph import PLANT_LEVEL, FlatInstance, FlatPort, Graph
from behgraph.compiler.overrides_apply import OverrideChecks
from behgraph.compiler.overrides_read import OverrideInputs
from behgraph.compiler.paths import PathParams
from behgraph.compiler.schedule import PortClass, PortType
from behgraph.compiler.scope import (
    DEFAULT_RATE_HZ,
    EVAL_HINTS,
    MAX_COUNT,
    MAX_RATE_HZ,
    MIN_RATE_HZ,
    Member,
    Poisoned,
    PortInfo,
    PortSel,
    Scope,
    rejected_member,
)
from behgraph.compiler.span import Span
from behgraph.compiler.tables import wire_table_edge
from behgraph.compiler.types import PARAM_BASES, PORT_BASES, conform, resolve_type, same_type
from behgraph.compiler.wiring import Wiring
from behgraph.compiler.wording import file_start, has_star, number_text, type_ref_text


class Elaborator:
    def __init__(
        self,
        root: ast.Module,
        imported: list[ast.Module],
        diags: Diagnostics,
        known_impls: frozenset[str] | set[str] | None,
        overrides: OverrideInputs | None = None,
        paths: PathParams | None = None,
    ) -> None:
        self.root = root
        self.paths = paths or PathParams(FileAccess().rooted_at(root.file), diags)
        self.modules = [root, *imported]
        self.diags = diags
        self.known_impls = known_impls
        self.types: dict[str, ast.BehaviourDecl] = {}
        self.groups: dict[str, ast.GroupDecl] = {}
        self.consts: dict[str, ast.ConstDecl] = {}
        self._type_suggestions: Suggestions | None = None
        self._const_suggestions: Suggestions | None = None
        self.const_values: dict[str, Value | None] = {}
        self.evaluating: list[str] = []
        self.used_names: set[str] = set()  # types, groups and constants referred to
        self.port_infos: dict[str, dict[str, PortInfo] | None] = {}
        self.rejected_ports: set[tuple[str, str]] = set()  # (type, port): endpoints stay silent
        self.param_types: dict[int, PortType | str | None] = {}  # by id() of the ParamDecl
        self.levels: dict[str, int] = {}
        self.level_divisors: list[int] = []
        self.group_stack: list[str] = []
        self.rate = DEFAULT_RATE_HZ
        self.graph = Graph(source=root.file, base_rate_hz=self.rate, levels=[])
        self.wiring = Wiring(self)
        self.root_env = Env(self.lookup_global, self._global_names, cost=EvalCost())
        self.plant_instances: list[FlatInstance] = []
        self.too_large = False  # beyond the limits of budget.py: not built (E321)
        self.is_graph = bool(
            root.instances
            or root.edges
            or root.table_edges
            or root.priorities
            or root.rates
            or root.levels
        )
        self.overrides = OverrideChecks(overrides, self) if overrides is not None else None
        self.rate_override = overrides.rate if overrides is not None else None

    # ---- entry point --------------------------------------------------------------------
    def run(self) -> Graph:
        self._declare()
        if self.overrides is not None:
            self.overrides.check_define_names()
        self._evaluate_constants()
        self._check_imported_modules()
        self._rate_and_levels()
        self._check_types()
        if self._refuse_if_too_large():
            return self.graph
        scope = Scope(prefix="", params={}, group=None)
        self._body(self.root, scope, self.root_env)
        if self.overrides is not None:
            self.overrides.check_sets_found(scope)
        self._plant_count()
        return self.graph

    # ---- declarations ---------------------------------------------------------------------
    def _declare(self) -> None:
        seen: dict[str, Span] = {}
        consts_seen: dict[str, Span] = {}
        for module in self.modules:
            for decl in module.behaviours:
                if self._unique(decl.name, decl.name_span, seen, "type"):
                    self.types[decl.name] = decl
            for group in module.groups:
                if self._unique(group.name, group.name_span, seen, "group"):
                    self.groups[group.name] = group
            for const in module.consts:
                if self._unique(const.name, const.span, consts_seen, "constant"):
                    self.consts[const.name] = const

    def _unique(self, name: str, span: Span, seen: dict[str, Span], what: str) -> bool:
        if name in seen:
            self.diags.error(
                "E106",
                f"the {what} name `{name}` is declared twice",
                span,
                label="declared again here",
                labels=[Label(span=seen[name], message="first declared here")],
                hint="rename one of them",
            )
            return False
        seen[name] = span
        return True

    def _check_imported_modules(self) -> None:
        for module in self.modules[1:]:
            stray: list[
                ast.InstanceStmt
                | ast.EdgeStmt
                | ast.TableEdge
                | ast.PriorityDecl
                | ast.RateStmt
                | ast.LevelsStmt
            ] = [
                *module.instances,
                *module.edges,
                *module.table_edges,
                *module.priorities,
                *module.rates,
                *module.levels,
            ]
            for stmt in stray[:1]:
                self.diags.error(
                    "E312",
                    "an imported file may hold only declarations",
                    stmt.span,
                    label="not a declaration",
                    hint="move instances, edges, `rate` and `levels` into the "
                    "graph file that imports this one",
                )

    def _rate_and_levels(self) -> None:
        root = self.root
        given_once: list[tuple[str, list[ast.RateStmt] | list[ast.LevelsStmt], str]] = [
            ("rate", root.rates, "a graph has one base rate"),
            ("levels", root.levels, "list all levels, bottom to top, in one `levels` statement"),
        ]
        for keyword, stmts, hint in given_once:
            for extra in stmts[1:]:
                self.diags.error(
                    "E314",
                    f"`{keyword}` is given twice",
                    extra.span,
                    labels=[Label(span=stmts[0].span, message="first given here")],
                    hint=hint,
                )
        if self.rate_override is not None:
            self.rate = self.rate_override.hz
        elif root.rates:
            rate = root.rates[0]
            if not MIN_RATE_HZ <= rate.hz <= MAX_RATE_HZ:
                self.diags.error(
                    "E307",
                    f"the base rate must be between {MIN_RATE_HZ:g} Hz and {MAX_RATE_HZ:g} Hz",
                    rate.span,
                    hint="for example `rate 100 Hz;`",
                )
            else:
                self.rate = float(rate.hz)
        elif self.is_graph:
            self.diags.error(
                "E307",
                "the graph has no base rate",
                file_start(root.file),
                hint="add `rate 100 Hz;` (or the rate you want)",
            )
        self.graph.base_rate_hz = self.rate
        if root.levels:
            for decl in root.levels[0].levels:
                self._add_level(decl)
        elif self.is_graph and (root.instances or root.edges or root.table_edges):
            self.diags.error(
                "E307",
                "the graph has no `levels`",
                file_start(root.file),
                hint="add `levels a, b, c;` listing its levels bottom to top",
            )

    def _add_level(self, decl: ast.LevelDecl) -> None:
        if decl.name == "plant":
            self.diags.error(
                "E310",
                "`plant` cannot be a level name",
                decl.span,
                hint="the plant sits below every level; name the levels after what they do",
            )
            return
        if decl.name in self.levels:
            self.diags.error(
                "E106",
                f"level `{decl.name}` is listed twice",
                decl.span,
                hint="each level appears once in `levels`",
            )
            return
        self.levels[decl.name] = len(self.graph.levels)
        self.graph.levels.append(decl.name)
        self.level_divisors.append(self._divisor(decl.rate) if decl.rate else 1)

    def _divisor(self, spec: ast.RateSpec) -> int:
        if spec.kind == "every":
            k = spec.value
            if isinstance(k, int) and 1 <= k <= MAX_COUNT:
                return k
            if isinstance(k, int) and k > MAX_COUNT:
                self._divisor_too_large(f"`every {k}`", spec)
                return 1
            self.diags.error(
                "E306",
                f"`every {k}`: a divisor must be a positive integer",
                spec.span,
                hint="`every 2` runs on every second base cycle",
            )
            return 1
        hz = spec.value
        ratio = self.rate / hz if hz > 0 else 0.0
        k = round(ratio)
        if hz > 0 and k >= 1 and abs(ratio - k) < 1e-9 * max(1.0, ratio):
            if k <= MAX_COUNT:
                return k
            self._divisor_too_large(f"{number_text(hz)} Hz", spec)
            return 1
        self.diags.error(
            "E306",
            f"{number_text(hz)} Hz does not divide the base rate {number_text(self.rate)} Hz",
            spec.span,
            **self._rate_extras(
                "a level or instance runs at the base rate divided by a positive integer"
            ),
        )
        return 1

    def _divisor_too_large(self, what: str, spec: ast.RateSpec) -> None:
        self.diags.error(
            "E306",
            f"{what}: a divisor must be at most 10^9 base cycles",
            spec.span,
            **self._rate_extras(
                f"at {number_text(self.rate)} Hz the slowest rate is "
                f"{number_text(self.rate / MAX_COUNT)} Hz (`every {MAX_COUNT}`)"
            ),
        )

    def _rate_extras(self, hint: str) -> Extra:
        """An E306's hint, and its note and label when the base rate is `--rate`'s."""
        given = self.rate_override
        if given is None:
            return {"hint": hint}
        return {
            "hint": hint,
            "notes": [f"the base rate {number_text(given.hz)} Hz comes from --rate"],
            "labels": [Label(span=given.span, message="the base rate")],
        }

    def _refuse_if_too_large(self) -> bool:
        counter = SizeCounter(self.groups, self._port_count, self._count_quietly)
        size, culprit = counter.overflow(self.root)
        if not size.too_large:
            return False
        self.too_large = True
        self.diags.error(
            "E321",
            f"the expanded graph would have {size.instances} instances and {size.ports} ports "
            f"or more; the limit is {MAX_INSTANCES} instances and {MAX_PORTS} ports",
            culprit.span if culprit is not None else file_start(self.root.file),
            label="this statement takes it past the limit",
            hint="check the sizes of nested instance arrays (an array of groups multiplies "
            "the arrays inside the group)",
        )
        return True

    def _port_count(self, type_name: str) -> int | None:
        if type_name not in self.types:
            return None
        infos = self.port_infos.get(type_name) or {}
        return sum(len(info.names) for info in infos.values())

    def _count_quietly(self, size: ast.Bracket | None) -> int:
        """An array's size for counting; a bad size counts 1 (it is reported later)."""
        if size is None:
            return 1
        try:
            return self.size(size)
        except EvalError:
            return 1

    # ---- types ----------------------------------------------------------------------------
    def _check_types(self) -> None:
        for decl in self.types.values():
            self._ports_of(decl)
            self._check_impl(decl)
            names: dict[str, Span] = {}
            for param in decl.params:
                self._unique(param.name, param.span, names, "parameter or port")
                self.param_type(param)
            for port in decl.ports:
                self._unique(port.name, port.span, names, "parameter or port")

    def _check_impl(self, decl: ast.BehaviourDecl) -> None:
        if not decl.impls:
            self.diags.error(
                "E318",
                f"`{decl.name}` does not name its implementation",
                decl.name_span,
                hint='add `impl "catalog.name";` to the type',
            )
            return
        for extra in decl.impls[1:]:
            self.diags.error(
                "E106",
                "`impl` is given twice",
                extra.span,
                hint="a type has exactly one implementation",
            )
        impl = decl.impls[0]
        if self.known_impls is not None and impl.name not in self.known_impls:
            self.diags.error(
                "E110",
                f"unknown implementation `{impl.name}`",
                impl.span,
                hint=did_you_mean(impl.name, self.known_impls)
                or "implementations are registered in catalogs "
                "(entry points `behgraph.behaviours`)",
            )

    def _ports_of(self, decl: ast.BehaviourDecl) -> dict[str, PortInfo] | None:
        if decl.name in self.port_infos:
            return self.port_infos[decl.name]
        infos: dict[str, PortInfo] = {}
        for port in decl.ports:
            try:
                port_type = resolve_type(port.type, PORT_BASES, self.size)
                size = self.size(port.size) if port.size is not None else None
            except EvalError as exc:
                self.report(exc)
                self.rejected_ports.add((decl.name, port.name))
                continue
            assert isinstance(port_type, PortType)
            if port.optional and not port.port_class.is_input:
                self.diags.error(
                    "E319",
                    "`optional` on an output",
                    port.span,
                    hint="only inputs can be optional; outputs may always stay silent",
                )
            if decl.is_plant and port.port_class not in (
                PortClass.SENSOR_OUT,
                PortClass.CONTROL_IN,
            ):
                self.diags.error(
                    "E315",
                    f"a plant cannot have a {port.port_class.value.replace('_', ' ')} port",
                    port.span,
                    hint="a plant has `sensor out` ports (what it measures) and "
                    "`control in` ports (what it is commanded)",
                )
            infos.setdefault(port.name, PortInfo(decl=port, type=port_type, size=size))
        self.port_infos[decl.name] = infos
        return infos

    def param_type(self, param: ast.ParamDecl) -> PortType | str | None:
        key = id(param)
        if key in self.param_types:
            return self.param_types[key]
        try:
            result: PortType | str | None = resolve_type(param.type, PARAM_BASES, self.size)
        except EvalError as exc:
            self.report(exc)
            result = None
        self.param_types[key] = result
        return result

    def size(self, bracket: ast.Bracket) -> int:
        value: Value = bracket.value
        if value == "*":
            raise EvalError(
                "E208",
                "`*` is not a size",
                bracket.span,
                hint="a size is a positive integer or an integer constant",
            )
        if isinstance(value, str):
            value = self.lookup_global(value, bracket.span)
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise EvalError(
                "E208", f"an array size must be a positive integer, found {value!r}", bracket.span
            )
        if value > MAX_ARRAY_SIZE:
            raise EvalError(
                "E208",
                f"array size {value if value <= INT_MAX else 'beyond 64 bits'} is too large",
                bracket.span,
                hint=f"at most {MAX_ARRAY_SIZE} elements",
            )
        return value

    # ---- names and constants ------------------------------------------------------------
    def _global_names(self) -> list[str]:
        return list(self.consts)

    def lookup_global(self, name: str, span: Span) -> Value:
        if name not in self.consts:
            if self._const_suggestions is None:  # the constants are all declared by now
                self._const_suggestions = Suggestions(self.consts)
            meant = self._const_suggestions.close_match(name)
            if meant is not None:
                self.used_names.add(meant)  # no W103 for the constant a typo stands for
            raise EvalError(
                "E107",
                f"unknown name `{name}`",
                span,
                hint=FINITE_HINT
                if name.lower() in NOT_NUMBERS
                else f"did you mean `{meant}`?"
                if meant
                else f"declare it with `const {name} = ...;`",
            )
        self.used_names.add(name)
        value = self._const(name, span)
        if value is None:
            raise Poisoned(span)  # its own error is already reported
        return value

    def _evaluate_constants(self) -> None:
        """Every constant, used or not, so that a bad one is reported where it is declared."""
        for name in self.consts:
            self._const(name)

    def _const(self, name: str, reference: Span | None = None) -> Value | None:
        if name in self.const_values:
            return self.const_values[name]
        decl = self.consts[name]
        if name in self.evaluating:
            chain = " -> ".join([*self.evaluating[self.evaluating.index(name) :], name])
            self.diags.error(
                "E107",
                f"constant `{name}` is defined in terms of itself ({chain})",
                reference or decl.span,
                hint="break the circle with a literal value",
            )
            self.const_values[name] = None
            return None
        if len(self.evaluating) >= MAX_CONST_DEPTH:
            self.diags.error(
                "E005",
                f"constants defined through more than {MAX_CONST_DEPTH} other constants",
                reference or decl.span,
                hint="define some of them with literal values",
            )
            self.const_values[name] = None
            return None
        self.evaluating.append(name)
        try:
            value: Value | None = evaluate(decl.value, self.root_env)
        except EvalError as exc:
            self.report(exc)
            value = None
        try:
            if self.overrides is not None and self.overrides.defines(name):
                value = self.overrides.defined_value(name, value)
        finally:
            self.evaluating.pop()
        self.const_values.setdefault(name, value)
        return self.const_values[name]

    def _scope_env(self, scope: Scope) -> Env:
        if scope.group is None:
            return self.root_env

        def lookup(name: str, span: Span) -> Value:
            if name in scope.params:
                scope.used_params.add(name)
                return scope.params[name]
            if name in self.consts:
                return self.lookup_global(name, span)
            raise EvalError(
                "E107",
                f"unknown name `{name}`",
                span,
                hint=(FINITE_HINT if name.lower() in NOT_NUMBERS else None)
                or did_you_mean(name, [*scope.params, *self.consts])
                or "inside a group, expressions may use the group's parameters and constants",
            )

        return Env(lookup, lambda: [*scope.params, *self.consts], cost=self.root_env.cost)

    def report(self, exc: EvalError) -> None:
        if isinstance(exc, Poisoned) or exc.silent:
            return
        self.diags.error(exc.code, exc.message, exc.span, hint=exc.hint or EVAL_HINTS.get(exc.code))

    # ---- bodies ---------------------------------------------------------------------------
    def _body(self, body: ast.Body, scope: Scope, env: Env) -> None:
        for stmt in body.instances:
            self._instance_stmt(stmt, scope, env)
        for decl in body.priorities:
            self.wiring.priority(decl, scope)
        for edge in body.edges:
            self.wiring.edge(edge, scope)
        for table_edge in body.table_edges:
            wire_table_edge(self, table_edge, scope, env)

    def declare_member(self, scope: Scope, name: str, member: Member) -> bool:
        previous = scope.members.get(name)
        if previous is not None:
            self.diags.error(
                "E106",
                f"`{name}` is declared twice in this scope",
                member.span,
                labels=[Label(span=previous.span, message="first declared here")],
                hint="instance and priority module names must be unique",
            )
            return False
        scope.members[name] = member
        return True

    def array_size(self, size: ast.Bracket | None) -> int | None:
        if size is None:
            return None
        try:
            return self.size(size)
        except EvalError as exc:
            self.report(exc)
            return None

    def _instance_stmt(self, stmt: ast.InstanceStmt, scope: Scope, env: Env) -> None:
        count = self.array_size(stmt.size)
        if stmt.size is not None and count is None:
            scope.members.setdefault(stmt.name, rejected_member(stmt.span))
            self.used_names.add(stmt.type_name)
            return
        decl = self.types.get(stmt.type_name)
        group = self.groups.get(stmt.type_name)
        if decl is None and group is None:
            self._unknown_type(stmt, scope, env)
            return
        self.used_names.add(stmt.type_name)
        indices: list[int | None] = list(range(count)) if count is not None else [None]
        if group is not None:
            member = Member("group", stmt.span, count is not None, [], stmt.type_name)
            if self.declare_member(scope, stmt.name, member):
                self._group_instances(stmt, group, indices, scope, env, member)
            return
        assert decl is not None
        member = Member("behaviour", stmt.span, count is not None, [], stmt.type_name)
        if not self.declare_member(scope, stmt.name, member):
            return
        level, divisor = self._placement(stmt, decl)
        self._check_arg_names(stmt, decl.params, env)
        ports = self._ports_of(decl) or {}
        impl = decl.impls[0].name if decl.impls else ""
        for index in indices:
            path = scope.prefix + stmt.name + ("" if index is None else f"[{index}]")
            params = self._params(stmt, decl.params, env.with_index(index))
            if self.overrides is not None:
                segments = (*scope.segments, (stmt.name, index))
                self.overrides.apply_sets(segments, path, decl.params, params)
            instance = FlatInstance(
                path=path,
                type_name=decl.name,
                impl=impl,
                level=level,
                divisor=divisor,
                index=index,
                params=params,
                ports={},
                is_plant=decl.is_plant,
                span=stmt.span,
                type_span=stmt.type_span,
            )
            self._add_ports(instance, ports, len(self.graph.instances))
            member.elements.append(len(self.graph.instances))
            self.graph.instances.append(instance)
            if decl.is_plant:
                self.plant_instances.append(instance)

    def _unknown_type(self, stmt: ast.InstanceStmt, scope: Scope, env: Env) -> None:
        """E101, and nothing that follows from it: edges to the instance stay silent (a
        poisoned member), the type it was probably meant to be and the names its arguments
        use count as used."""
        scope.members.setdefault(stmt.name, rejected_member(stmt.span))
        if self._type_suggestions is None:  # the types and groups are all declared by now
            self._type_suggestions = Suggestions([*self.types, *self.groups])
        meant = self._type_suggestions.close_match(stmt.type_name)
        if meant is not None:
            self.used_names.add(meant)
        for arg in stmt.args:
            self._touch_names(arg.value, env)
        self.diags.error(
            "E101",
            f"unknown behaviour type or group `{stmt.type_name}`",
            stmt.type_span,
            label="not declared",
            hint=f"did you mean `{meant}`?"
            if meant
            else "declare it with `behaviour`, `plant` or `group`, or import the file that does",
        )

    def _touch_names(self, expr: ast.Expr, env: Env) -> None:
        """Mark the names a rejected expression uses as used; its errors are not reported."""
        with contextlib.suppress(EvalError):
            evaluate(expr, env.with_index(0))

    def _placement(self, stmt: ast.InstanceStmt, decl: ast.BehaviourDecl) -> tuple[int, int]:
        if decl.is_plant:
            if stmt.level is not None:
                self.diags.error(
                    "E310",
                    "the plant instance has no level",
                    stmt.level_span,
                    hint=f"the plant sits below every level; remove `at {stmt.level}`",
                )
            return PLANT_LEVEL, 1
        if stmt.level is None:
            self.diags.error(
                "E310",
                f"`{stmt.name}` has no level",
                stmt.span,
                hint=f"place it on a level: `... at {next(iter(self.levels), 'LEVEL')};`",
            )
            return 0, 1
        level = self.levels.get(stmt.level)
        if level is None and not self.root.levels:
            return 0, 1  # no `levels` statement at all: E307 says so once
        if level is None:
            self.diags.error(
                "E104",
                f"unknown level `{stmt.level}`",
                stmt.level_span,
                hint=did_you_mean(stmt.level, self.levels)
                or "levels are declared with `levels a, b, c;`",
            )
            return 0, 1
        divisor = self._divisor(stmt.rate) if stmt.rate else self.level_divisors[level]
        return level, divisor

    def _check_arg_names(
        self, stmt: ast.InstanceStmt, params: list[ast.ParamDecl], env: Env
    ) -> None:
        names = {p.name for p in params}
        given: set[str] = set()
        misspelt: set[str | None] = set()  # parameters an unknown argument probably means
        for arg in stmt.args:
            if arg.name not in names:
                self._touch_names(arg.value, env)
                misspelt.add(close_match(arg.name, names))
                self.diags.error(
                    "E105",
                    f"`{stmt.type_name}` has no parameter `{arg.name}`",
                    arg.span,
                    hint=did_you_mean(arg.name, names)
                    or (
                        f"its parameters are {', '.join(sorted(names))}"
                        if names
                        else f"`{stmt.type_name}` has no parameters"
                    ),
                )
            elif arg.name in given:
                self.diags.error("E106", f"parameter `{arg.name}` is given twice", arg.span)
            given.add(arg.name)
        for param in params:
            if param.default is None and param.name not in given | misspelt:
                self.diags.error(
                    "E111",
                    f"missing parameter `{param.name}` of `{stmt.type_name}`",
                    stmt.span,
                    labels=[Label(span=param.span, message="declared here")],
                    hint=f"give it: `{stmt.type_name}({param.name} = ...)`",
                )

    def _params(
        self, stmt: ast.InstanceStmt, params: list[ast.ParamDecl], env: Env
    ) -> dict[str, Value]:
        args = {arg.name: arg for arg in stmt.args}
        values: dict[str, Value] = {}
        for param in params:
            arg = args.get(param.name)
            expr = arg.value if arg is not None else param.default
            if expr is None:
                continue
            try:
                value = evaluate(expr, env if arg is not None else self.root_env)
            except EvalError as exc:
                self.report(exc)
                continue
            param_type = self.param_type(param)
            if param_type is None:
                continue
            base, shape = (
                (param_type, ())
                if isinstance(param_type, str)
                else (param_type.base, tuple(param_type.shape))
            )
            try:
                value = conform(value, base, shape)
                if base == "path":
                    value = self.paths.resolve(value, param.name, expr.span)
                values[param.name] = value
            except ValueError as exc:
                self.diags.error(
                    "E203",
                    f"parameter `{param.name}`: {exc}",
                    expr.span,
                    labels=[Label(span=param.type.span, message="declared here")],
                    hint=f"`{param.name}` is declared `{type_ref_text(param.type)}`",
                )
        return values

    def _add_ports(self, instance: FlatInstance, ports: dict[str, PortInfo], index: int) -> None:
        graph_ports = self.graph.ports
        owner = instance.path
        for info in ports.values():
            for port_name in info.names:
                port_id = len(graph_ports)
                graph_ports.append(
                    FlatPort(
                        port_id,
                        owner,
                        port_name,
                        info.port_class,
                        info.type,
                        info.required,
                        "i",
                        index,
                        info.span,
                    )
                )
                instance.ports[port_name] = port_id

    # ---- groups ---------------------------------------------------------------------------
    def _group_instances(
        self,
        stmt: ast.InstanceStmt,
        group: ast.GroupDecl,
        indices: list[int | None],
        scope: Scope,
        env: Env,
        member: Member,
    ) -> None:
        if stmt.level is not None:
            self.diags.error(
                "E310",
                "a group instance has no level",
                stmt.level_span,
                hint="the instances inside the group carry their own levels",
            )
        if group.name in self.group_stack:
            chain = " -> ".join([*self.group_stack, group.name])
            self.diags.error(
                "E317",
                f"group `{group.name}` contains itself ({chain})",
                stmt.span,
                hint="a group cannot instantiate itself, directly or through other groups",
            )
            return
        if len(self.group_stack) >= MAX_GROUP_DEPTH:
            self.diags.error(
                "E005",
                f"groups nested too deeply (more than {MAX_GROUP_DEPTH} inside one another)",
                stmt.span,
                hint="flatten some of the groups into their parent",
            )
            return
        self._check_arg_names(stmt, group.params, env)
        self.group_stack.append(group.name)
        try:
            for index in indices:
                params = self._params(stmt, group.params, env.with_index(index))
                name = stmt.name + ("" if index is None else f"[{index}]")
                segments = (*scope.segments, (stmt.name, index))
                if self.overrides is not None:
                    self.overrides.apply_sets(segments, scope.prefix + name, group.params, params)
                inner = Scope(
                    prefix=scope.prefix + name + ".", params=params, group=group, segments=segments
                )
                if self.overrides is not None:
                    self.overrides.record_scope(inner)
                self._body(group, inner, self._scope_env(inner))
                member.elements.append(self._exports(group, inner))
                if index in (0, None):
                    self._unused_group_params(group, inner)
        finally:
            self.group_stack.pop()

    def _unused_group_params(self, group: ast.GroupDecl, inner: Scope) -> None:
        for param in group.params:
            if param.name not in inner.used_params and param.name in inner.params:
                self.diags.warning(
                    "W102",
                    f"parameter `{param.name}` of group `{group.name}` is never used",
                    param.span,
                    hint="remove it, or pass it to an instance inside the group",
                )

    def _exports(self, group: ast.GroupDecl, inner: Scope) -> dict[str, PortSel | None]:
        """The group's exports by name; None for a rejected export (reported already)."""
        exports: dict[str, PortSel | None] = {}
        for export in group.exports:
            if export.name in exports:
                self.diags.error("E106", f"export `{export.name}` is declared twice", export.span)
                continue
            selection = self._export_selection(export, inner)
            if selection is None:
                for target in export.targets:
                    self.wiring.excuse_endpoint(target, inner)
            exports[export.name] = selection
        return exports

    def _export_selection(self, export: ast.ExportStmt, inner: Scope) -> PortSel | None:
        merged: PortSel | None = None
        for target in export.targets:
            selection = self.wiring.port_selection(target, inner)
            if selection is None:
                return None
            if has_star(target):  # `gc[*].loaded`: a port array, one element per index
                selection = PortSel(
                    selection.port_class, selection.type, selection.elements, is_array=True
                )
            if merged is None:
                merged = PortSel(
                    selection.port_class,
                    selection.type,
                    [list(e) for e in selection.elements],
                    selection.is_array,
                )
                continue
            if (
                selection.port_class != merged.port_class
                or not same_type(selection.type, merged.type)
                or len(selection.elements) != len(merged.elements)
            ):
                self.diags.error(
                    "E201",
                    f"export `{export.name}`: `{target}` does not match "
                    "the first target's class and type",
                    target.span,
                    hint="all targets of one export have the same class and type",
                )
                return None
            for mine, theirs in zip(merged.elements, selection.elements, strict=True):
                mine.extend(theirs)
        if merged is not None and not merged.port_class.is_input and len(export.targets) > 1:
            self.diags.error(
                "E320",
                f"output export `{export.name}` has {len(export.targets)} targets",
                export.span,
                hint="an exported output aliases exactly one inner output; use a "
                "priority module to combine outputs",
            )
            return None
        return merged

    # ---- graph-level checks ---------------------------------------------------------------
    def _plant_count(self) -> None:
        if not self.is_graph:
            return
        if not self.plant_instances:
            self.diags.error(
                "E311",
                "the graph has no plant instance",
                file_start(self.root.file),
                hint="declare one: `plant = MyPlant();` (import the file that "
                "declares the plant type)",
            )
        for extra in self.plant_instances[1:]:
            self.diags.error(
                "E311",
                "a graph has exactly one plant instance",
                extra.span,
                labels=[Label(span=self.plant_instances[0].span, message="the first plant")],
                hint="remove the extra plant",
            )
