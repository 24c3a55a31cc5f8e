"""Overrides applied during elaboration, before any check runs on what they change.

- `-D NAME=VALUE` replaces a declared constant's value where the constant is evaluated, so
  everything derived from it (other constants, parameters, array sizes) follows. The value keeps
  the constant's kind (bool, int, float — an int is widened —, string, list): E209 otherwise.
- `--set PATH.PARAM=VALUE` replaces the parameter of every instance (or group instance) PATH
  selects, as the instance is created: it beats the instance's argument and the default, and a
  group parameter set this way flows into the group's inner instances. Checked against the
  parameter's declared type like an argument (E203).
- A name that selects nothing is E113 (constant) / E114 (instance) / E115 (parameter) with a
  "did you mean"; an index is checked like an edge's (E204, E205).

The Elaborator owns one OverrideChecks when overrides are given (none otherwise: no cost).
"""

from __future__ import annotations

from typing import Protocol

from behgraph.compiler import ast
from behgraph.compiler.diagnostics import Diagnostics, Label
from behgraph.compiler.expressions import (
    Env,
    EvalError,
    Value,
    describe,
    did_you_mean,
    evaluate,
)
from behgraph.compiler.overrides_read import (
    VALUE_HINT,
    DefineInput,
    OverrideInputs,
    Selector,
    SetInput,
)
from behgraph.compiler.paths import PathParams
from behgraph.compiler.schedule import AppliedOverride, PortType
from behgraph.compiler.scope import Member, Scope, Segments
from behgraph.compiler.types import TEXT_BASES, conform
from behgraph.compiler.wording import number_text, type_ref_text

_QUOTE_HINT = "a string value is written in double quotes: -D NAME='\"text\"' on a shell"


class Elaboration(Protocol):
    """What the override checks need from the elaborator."""

    diags: Diagnostics
    consts: dict[str, ast.ConstDecl]
    types: dict[str, ast.BehaviourDecl]
    groups: dict[str, ast.GroupDecl]
    const_values: dict[str, Value | None]
    root_env: Env
    paths: PathParams

    def report(self, exc: EvalError) -> None: ...

    def param_type(self, param: ast.ParamDecl) -> PortType | str | None: ...


class OverrideChecks:
    def __init__(self, inputs: OverrideInputs, elaboration: Elaboration) -> None:
        self.inputs = inputs
        self.elaboration = elaboration
        self.diags = elaboration.diags
        self.group_scopes: dict[Segments, Scope] = {}  # every group instance's inner scope

    # ---- -D -------------------------------------------------------------------------------
    def check_define_names(self) -> None:
        consts = self.elaboration.consts
        for define in self.inputs.defines.values():
            if define.name in consts:
                continue
            self.diags.error(
                "E113",
                f"{define.given_as}: the graph declares no constant `{define.name}`",
                define.name_span,
                label="not a declared constant",
                hint=_unknown_constant_hint(define, consts),
            )

    def defines(self, name: str) -> bool:
        return name in self.inputs.defines

    def defined_value(self, name: str, declared: Value | None) -> Value | None:
        """The value `-D name=...` gives, in the kind of the declared value. A value that is
        reported leaves the declared one in place, so nothing derived from it cascades."""
        define = self.inputs.defines[name]
        expr = define.value.expr
        if expr is None:
            return declared  # its syntax error is reported
        try:
            value = evaluate(expr, self.elaboration.root_env)
        except EvalError as exc:
            if exc.code == "E107" and isinstance(declared, str):
                exc.hint = _QUOTE_HINT
            self.elaboration.report(exc)
            return declared
        if declared is None:
            return value  # the declaration's own error is reported there
        try:
            return in_kind_of(declared, value)
        except ValueError as exc:
            decl = self.elaboration.consts[name]
            self.diags.error(
                "E209",
                f"{define.given_as}: {exc}",
                define.value.span,
                label=f"not {kind_of(declared)}",
                labels=[Label(span=decl.span, message=f"declared as {kind_of(declared)}")],
                hint=_QUOTE_HINT
                if isinstance(declared, str)
                else f"`{name}` is {describe(declared)}; an override keeps the constant's kind",
            )
            return declared

    # ---- --set ------------------------------------------------------------------------------
    def record_scope(self, scope: Scope) -> None:
        self.group_scopes[scope.segments] = scope

    def apply_sets(
        self,
        segments: Segments,
        path: str,
        decls: list[ast.ParamDecl],
        values: dict[str, Value],
    ) -> None:
        """Replace the parameters of the instance at `segments` that a `--set` selects."""
        for setting in self.inputs.sets:
            if not setting.selects(segments):
                continue
            decl = next((p for p in decls if p.name == setting.param), None)
            if decl is None:
                continue  # reported once, after elaboration (E115)
            setting.found = True
            value = self._set_value(setting, decl)
            if value is not None:
                values[setting.param] = value
                setting.applied_to.append(f"{path}.{setting.param}")

    def _set_value(self, setting: SetInput, decl: ast.ParamDecl) -> Value | None:
        key = id(decl)
        if key not in setting.values:
            setting.values[key] = self._evaluate_set(setting, decl)
        return setting.values[key]

    def _evaluate_set(self, setting: SetInput, decl: ast.ParamDecl) -> Value | None:
        expr = setting.value.expr
        param_type = self.elaboration.param_type(decl)
        if expr is None or param_type is None:
            return None
        try:
            value = evaluate(expr, self.elaboration.root_env)
        except EvalError as exc:
            if exc.code == "E107" and param_type in TEXT_BASES:
                exc.hint = _QUOTE_HINT
            self.elaboration.report(exc)
            return None
        base, shape = (
            (param_type, ())
            if isinstance(param_type, str)
            else (
                param_type.base,
                param_type.shape,
            )
        )
        try:
            value = conform(value, base, shape)
        except ValueError as exc:
            declared = type_ref_text(decl.type)
            self.diags.error(
                "E203",
                f"--set {setting.path}: {exc}",
                setting.value.span,
                label=f"not `{declared}`",
                labels=[Label(span=decl.type.span, message="declared here")],
                hint=f"`{setting.param}` is declared `{declared}`; {VALUE_HINT}",
            )
            return None
        if base == "path":
            return self.elaboration.paths.resolve(value, setting.param, setting.value.span)
        return value

    def check_sets_found(self, root: Scope) -> None:
        """Each `--set` that selected no instance with its parameter: say which part is wrong."""
        for setting in self.inputs.sets:
            if not setting.found:
                self._explain(setting, root)

    def _explain(self, setting: SetInput, root: Scope) -> None:
        scope: Scope | None = root
        member: Member | None = None
        for k, selector in enumerate(setting.selectors):
            assert scope is not None
            member = self._member(selector, scope, k)
            if member is None or not self._index_fits(selector, member):
                return
            if k + 1 < len(setting.selectors):
                if member.kind != "group":
                    self._not_a_group(setting.selectors[k + 1], selector, member)
                    return
                # every element of a group array holds the same instances: look into the first
                index = 0 if selector.index == "*" else selector.index
                scope = self.group_scopes.get((*scope.segments, (selector.name, index)))
                if scope is None:
                    return  # the group instance was rejected (reported)
        assert member is not None
        self._unknown_param(setting, member)

    def _member(self, selector: Selector, scope: Scope, depth: int) -> Member | None:
        member = scope.members.get(selector.name)
        if member is not None and member.kind == "error":
            return None  # a rejected statement: reported already
        if member is not None and member.kind != "priority":
            return member
        where = "the graph" if depth == 0 else f"group instance `{scope.prefix.rstrip('.')}`"
        if member is not None:
            message = f"`{selector.name}` is a priority module: it has no parameters"
        else:
            message = f"{where} has no instance `{selector.name}`"
        instances = sorted(n for n, m in scope.members.items() if m.kind in ("behaviour", "group"))
        self.diags.error(
            "E114",
            message,
            selector.span,
            label="not an instance",
            hint=did_you_mean(selector.name, instances)
            or (f"the instances of {where} are {_listing(instances)}"),
        )
        return None

    def _index_fits(self, selector: Selector, member: Member) -> bool:
        count = len(member.elements)
        if member.is_array and selector.index is None:
            self.diags.error(
                "E205",
                f"`{selector.name}` is an array of {count}: select its elements",
                selector.span,
                label="not indexed",
                hint=f"`{selector.name}[*]` sets every element, `{selector.name}[0]` one",
            )
            return False
        if not member.is_array and selector.index is not None:
            assert selector.index_span is not None
            self.diags.error(
                "E205",
                f"`{selector.name}` is not an array",
                selector.index_span,
                label="a single instance is not indexed",
                hint=f"write `{selector.name}.` without an index",
            )
            return False
        if isinstance(selector.index, int) and selector.index >= count:
            assert selector.index_span is not None
            self.diags.error(
                "E204",
                f"index {selector.index} out of range: `{selector.name}` has {count} elements",
                selector.index_span,
                label="out of range",
                hint=f"valid indices are 0 to {count - 1}",
            )
            return False
        return True

    def _not_a_group(self, inner: Selector, outer: Selector, member: Member) -> None:
        self.diags.error(
            "E114",
            f"`{outer.name}` is an instance of `{member.type_name}`, not a group instance: "
            f"it holds no instance `{inner.name}`",
            inner.span,
            label="not an instance",
            hint=f"to set a parameter of `{outer.name}`, write `--set {outer.name}.PARAM=VALUE`",
        )

    def _unknown_param(self, setting: SetInput, member: Member) -> None:
        decl = self.elaboration.types.get(member.type_name) or self.elaboration.groups.get(
            member.type_name
        )
        names = sorted(p.name for p in decl.params) if decl is not None else []
        owner = setting.selectors[-1].name
        self.diags.error(
            "E115",
            f"`{member.type_name}` has no parameter `{setting.param}`",
            setting.param_span,
            label=f"not a parameter of `{owner}`",
            hint=did_you_mean(setting.param, names)
            or (
                f"the parameters of `{member.type_name}` are {_listing(names)}"
                if names
                else f"`{member.type_name}` has no parameters"
            ),
        )

    # ---- the record ------------------------------------------------------------------------
    def applied(self, rate_hz: float) -> list[AppliedOverride]:
        """Every override as applied, for `Schedule.overrides` (only called without errors)."""
        records: list[AppliedOverride] = []
        for name in sorted(self.inputs.defines):
            defined = self.elaboration.const_values[name]
            assert defined is not None
            text = self.inputs.defines[name].value.text
            records.append(AppliedOverride(option="define", target=name, text=text, value=defined))
        for setting in self.inputs.sets:
            value = next(v for v in setting.values.values() if v is not None)
            records.append(
                AppliedOverride(
                    option="set",
                    target=setting.path,
                    text=setting.value.text,
                    value=value,
                    applied_to=setting.applied_to,
                )
            )
        if self.inputs.rate is not None:
            records.append(
                AppliedOverride(
                    option="rate", target="rate", text=number_text(rate_hz), value=rate_hz
                )
            )
        return records


def _unknown_constant_hint(define: DefineInput, consts: dict[str, ast.ConstDecl]) -> str:
    if define.option is not None:  # not typed: a "did you mean" would name a -D never typed
        return (
            f"{define.option} sets the constant `{define.name}`: it works on a graph that "
            f"declares `const {define.name}` (or imports a file that does), as the walking "
            "levels do; this graph does not"
        )
    return did_you_mean(define.name, consts) or (
        "-D overrides a constant the graph (or a file it imports) declares with `const`"
    )


def in_kind_of(declared: Value, value: Value) -> Value:
    """`value` in the kind of `declared` (an int widens to a float); ValueError otherwise."""
    if isinstance(declared, bool):
        return conform(value, "bool", ())
    if isinstance(declared, int):
        return conform(value, "int", ())
    if isinstance(declared, float):
        return conform(value, "float", ())
    if isinstance(declared, str):
        return conform(value, "string", ())
    if not isinstance(value, list):
        raise ValueError(f"expected a list, found {describe(value)}")
    element = _element_kind(declared)
    return value if element is None else [in_kind_of(element, item) for item in value]


def _element_kind(items: list[Value]) -> Value | None:
    """A value of the kind every element of a declared list has (None: empty or mixed)."""
    if not items:
        return None
    if all(isinstance(v, int | float) and not isinstance(v, bool) for v in items):
        return 0.0 if any(isinstance(v, float) for v in items) else 0
    first = items[0]
    if all(type(v) is type(first) for v in items):
        return first
    return None


def kind_of(value: Value) -> str:
    if isinstance(value, bool):
        return "a bool"
    if isinstance(value, int):
        return "an int"
    if isinstance(value, float):
        return "a float"
    if isinstance(value, str):
        return "a string"
    return "a list"


def _listing(names: list[str], limit: int = 8) -> str:
    if not names:
        return "none"
    shown = ", ".join(f"`{n}`" for n in names[:limit])
    return shown + (", …" if len(names) > limit else "")
