"""The grammar and the parser: every construct parses to the AST the language reference says."""

from __future__ import annotations

from pathlib import Path

import pytest
from lark import Lark

from behgraph.compiler import ast
from behgraph.compiler.parse import MAX_SYNTAX_ERRORS, grammar_text, parse_text
from behgraph.compiler.schedule import PortClass

EXAMPLES = sorted((Path(__file__).parent.parent / "examples").glob("*.beh"))


def parse(text: str) -> ast.Module:
    module, problems = parse_text(text, "t.beh")
    assert not problems, problems
    assert module is not None
    return module


def test_behaviour_type_with_ports_params_and_impl() -> None:
    module = parse("""
        behaviour GroundContact {
            impl "walking.ground_contact";
            param threshold: float (N) = 2.0;
            param index: int;
            sensor in force: vec3 (N);
            optional sensor in loaded: bool;
            control out target: float[3] (rad);
            sensor out forces[6]: vec3[2] (N*m);
        }""")
    decl = module.behaviours[0]
    assert decl.name == "GroundContact" and not decl.is_plant
    assert decl.impls[0].name == "walking.ground_contact"
    assert [(p.name, p.type.name, p.type.unit) for p in decl.params] == [
        ("threshold", "float", "N"), ("index", "int", None)]
    assert isinstance(decl.params[0].default, ast.Number) and decl.params[1].default is None
    ports = {p.name: p for p in decl.ports}
    assert ports["force"].port_class is PortClass.SENSOR_IN and not ports["force"].optional
    assert ports["loaded"].optional
    assert ports["target"].type.dims[0].value == 3
    assert ports["forces"].size is not None and ports["forces"].size.value == 6
    assert ports["forces"].type.unit == "N*m" and ports["forces"].type.dims[0].value == 2


def test_plant_declaration_and_instance_named_plant() -> None:
    module = parse('plant Hexapod { impl "sim.lauron"; sensor out s: float; }\n'
                   "plant = Hexapod();\nplant.s -> a.b;")
    assert module.behaviours[0].is_plant
    assert module.instances[0].name == "plant" and module.instances[0].level is None
    assert module.edges[0].src.instance == "plant"


def test_rate_levels_with_divisors() -> None:
    module = parse("rate 100 Hz;\nlevels a, b every 2, c at 10 Hz;")
    assert module.rates[0].hz == 100
    levels = module.levels[0].levels
    assert [lv.name for lv in levels] == ["a", "b", "c"]
    assert levels[0].rate is None
    assert (levels[1].rate.kind, levels[1].rate.value) == ("every", 2)
    assert (levels[2].rate.kind, levels[2].rate.value) == ("hz", 10)


def test_instances_arrays_and_per_index_parameters() -> None:
    module = parse("bal[6] = BalanceDof(dof = $i, side = SIDES[$i] * 2) at balance every 5;")
    stmt = module.instances[0]
    assert stmt.size.value == 6 and stmt.type_name == "BalanceDof" and stmt.level == "balance"
    assert stmt.rate.value == 5
    dof, side = stmt.args
    assert isinstance(dof.value, ast.IndexVar)
    assert isinstance(side.value, ast.BinOp) and isinstance(side.value.left, ast.Subscript)


def test_edges_with_indices_stars_delay_and_arbitration() -> None:
    module = parse("plant.foot_force[*] -> gc[*].force;\n"
                   "gc[2].target -> prio[2].contact delayed;\n"
                   "a.x -> b.y suppressed by c.z for 3 cycles inhibited by d[1].w for 0.05 s;")
    star, delayed, arbitrated = module.edges
    assert star.src.port_index.is_star and star.dst.instance_index.is_star
    assert delayed.delayed and delayed.src.instance_index.value == 2
    first, second = arbitrated.arbitrations
    assert (first.kind, first.timeout.value, first.timeout.unit) == ("suppress", 3, "cycles")
    assert (second.kind, second.timeout.value, second.timeout.unit) == ("inhibit", 0.05, "s")
    assert str(second.by) == "d[1].w"


def test_priority_module_slots_in_order() -> None:
    module = parse("priority target[6]: control vec3 (m) = step > contact > balance;")
    decl = module.priorities[0]
    assert decl.port_class == "control" and decl.size.value == 6
    assert [s.name for s in decl.slots] == ["step", "contact", "balance"]


def test_group_with_params_exports_and_body() -> None:
    module = parse("""
        group Leg {
            param index: int;
            gc = GroundContact(index = index) at compliance;
            step = Step() at walk;
            step.lifted -> gc.loaded;
            priority p: control vec3 = a > b;
            export force = gc.force, step.force;
            export target = gc.target;
        }""")
    group = module.groups[0]
    assert [p.name for p in group.params] == ["index"]
    assert [i.name for i in group.instances] == ["gc", "step"]
    assert len(group.edges) == 1 and len(group.priorities) == 1
    assert [len(e.targets) for e in group.exports] == [2, 1]


def test_import_const_and_comments() -> None:
    module = parse('// line comment\nimport "lib/x.beh"; /* block\n comment */ const A = -1e-3;')
    assert module.imports[0].path == "lib/x.beh"
    assert module.consts[0].name == "A"
    assert isinstance(module.consts[0].value, ast.Neg)


def test_keywords_are_names_where_no_keyword_fits() -> None:
    module = parse("prio[*].out -> plant.in[*];\nx = T(for = 1, s = 2) at out;")
    assert module.edges[0].src.port == "out" and module.edges[0].dst.port == "in"
    assert [a.name for a in module.instances[0].args] == ["for", "s"]


def test_spans_point_at_the_source() -> None:
    module = parse("\n\n  gc[6] = GroundContact() at compliance;")
    stmt = module.instances[0]
    assert (stmt.span.line, stmt.span.col) == (3, 3)
    assert (stmt.type_span.line, stmt.type_span.col, stmt.type_span.end_col) == (3, 11, 24)
    assert stmt.span.end_col == len("  gc[6] = GroundContact() at compliance;") + 1


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_ast_round_trips_through_json(path: Path) -> None:
    module = parse(path.read_text())
    assert ast.Module.model_validate_json(module.model_dump_json()) == module


def test_comments_are_a_named_terminal_a_formatter_can_collect() -> None:
    comments: list[str] = []
    parser = Lark(grammar_text(), parser="lalr",
                  lexer_callbacks={"COMMENT": lambda tok: comments.append(str(tok))})
    parser.parse("// one\nrate 100 Hz; /* two */\n")
    assert comments == ["// one", "/* two */"]


@pytest.mark.parametrize(("text", "code", "line", "col"), [
    ("rate 100 Hz", "E003", 1, 12),
    ("levels a b;", "E001", 1, 10),
    ("x = T() at l; @", "E002", 1, 15),
    ("/* never closed", "E002", 1, 1),
    ('import "no end;', "E002", 1, 8),
    ("const A = " + "(" * 150 + "1" + ")" * 150 + ";", "E005", 1, 161),  # the innermost expression
])
def test_syntax_errors_have_code_and_position(text: str, code: str, line: int, col: int) -> None:
    module, problems = parse_text(text, "t.beh")
    assert module is None
    assert [(d.code, d.span.line, d.span.col) for d in problems] == [(code, line, col)]


def test_syntax_error_says_what_was_expected() -> None:
    _, problems = parse_text("behaviour X { foo }", "t.beh")
    assert problems[0].code == "E001"
    assert "`sensor` or `control`" in problems[0].label and "`impl`" in problems[0].label


def syntax_errors(text: str) -> list[tuple[str, int, int]]:
    module, problems = parse_text(text, "t.beh")
    assert module is None
    return [(d.code, d.span.line, d.span.col) for d in problems if d.span]


def test_each_broken_statement_gives_its_own_error() -> None:
    text = "x = T(a = ) at l;\nlevels a b;\ny.o -> z.i @;\nrate 100 Hz\n"
    assert syntax_errors(text) == [("E001", 1, 11), ("E001", 2, 10), ("E002", 3, 12),
                                   ("E003", 5, 1)]


def test_errors_inside_bodies_resume_at_the_next_member() -> None:
    text = ("behaviour B {\n  impl x;\n  sensor in i: float;\n  sensr out o: float;\n}\n"
            "group G {\n  a = B() at l\n  a.o -> ;\n  b.o -> c.i @;\n}\nc = B(;\n")
    # the missing `;` of line 7 runs its statement on to the `;` of line 8: one error for both
    assert syntax_errors(text) == [("E001", 2, 8), ("E001", 4, 3), ("E001", 8, 3),
                                   ("E002", 9, 14), ("E001", 11, 7)]


@pytest.mark.parametrize("text", [
    "levels a b;\nrate 100 Hz;\n",  # the rest of the file is fine
    "x = T() at l\ny.o -> z.i;\n",  # a missing `;` swallows the next statement, nothing more
    "group G {\n  a = T() at l\n}\n",  # a missing `;` before the body's `}`
    "behaviour {\n  impl \"x\";\n  sensor in i: float @;\n}\n",  # a broken header skips its body
    "group G {\n  a = T() at l;\nx.o -> y.i @;\n",  # unbalanced braces: the first error only
    "/* never closed\nx @;\n",  # a comment to the end of the file hides the rest
    "x = T(a = 1; b = 2) at l;\ny.o -> z.i;\n",  # a stray `;`: the rest of its statement skipped
    "behaviour B (\n  impl \"x\";\n  sensor in a: float;\n}\n",  # `(` for `{`: stop there
    # a `}` closing a body early: the members after it are outside any body, not reported
    'behaviour B {\n  impl "x";\n  sensor in a: float; }\n  sensor in b: float;\n'
    "  param k: float;\n  control out c: float;\n{ }\n",
])
def test_one_mistake_gives_exactly_one_error(text: str) -> None:
    assert len(syntax_errors(text)) == 1


def test_syntax_errors_are_capped_with_a_note() -> None:
    text = "".join(f"x{i} = T(a = ) at l;\n" for i in range(MAX_SYNTAX_ERRORS + 5))
    _, problems = parse_text(text, "t.beh")
    assert [d.span.line for d in problems if d.span] == list(range(1, MAX_SYNTAX_ERRORS + 1))
    assert problems[-1].notes == [
        f"further syntax errors not shown (at most {MAX_SYNTAX_ERRORS} per file)"]
    assert all(not d.notes for d in problems[:-1])


def test_exactly_the_cap_has_no_note() -> None:
    text = "".join(f"x{i} = T(a = ) at l;\n" for i in range(MAX_SYNTAX_ERRORS))
    _, problems = parse_text(text, "t.beh")
    assert len(problems) == MAX_SYNTAX_ERRORS and not problems[-1].notes


def test_a_misplaced_brace_does_not_cascade_through_the_body() -> None:
    members = "".join(f"  sensor in m{i}: float;\n" for i in range(8))
    text = f'behaviour B {{\n  impl "x";\n  sensor in a: }} float;\n{members}{{ }}\n'
    assert len(syntax_errors(text)) <= 2  # the `}` and, at most, the rest of its line


@pytest.mark.parametrize(("text", "col", "label"), [
    # LALR merges the lookaheads of states with one core: `Hz` is listed after a number
    # anywhere, `=` after any instance name. Restructuring the grammar changes these words.
    ("rate 1 Hz; x = F(a = 2.0 at low;", 26,
     "expected one of `)`, `*` or `/`, `+` or `-`, `,`, `;`, `Hz`, `[`, `]`, …"),
    ("a.p -> b;", 9, "expected one of `.`, `=`, `[`"),
    ("x = F(a = [1, 2);", 16, "expected one of `,`, `]`"),
    ("behaviour B { sensor x: float; }", 22, "expected `in` or `out`"),
])
def test_e001_lists_what_the_parser_state_expects(text: str, col: int, label: str) -> None:
    _, problems = parse_text(text, "t.beh")
    assert [(p.code, p.span.col, p.label) for p in problems if p.span] == [("E001", col, label)]


@pytest.mark.parametrize(
    ("source", "col", "shown"),
    [
        ('const A = "a\\u0041";\n', 13, "\\u"),
        ('import "a\\q.beh";\n', 10, "\\q"),
        ('const A = "ok \\" \\\\ \\n \\t and \\x";\r\n', 31, "\\x"),
    ],
)
def test_an_unknown_escape_in_a_string_is_e002_at_the_backslash(
    source: str, col: int, shown: str
) -> None:
    """`"a\\u0041"` was read as `au0041`: the backslash of an escape the language does not
    know was dropped without a word."""
    from behgraph.compiler.pipeline import compile_text

    (diag,) = [d for d in compile_text(source, "esc.beh").diagnostics if d.code == "E002"]
    assert diag.message == f"unknown escape `{shown}` in a string"
    assert (diag.span.line, diag.span.col, diag.span.end_col) == (1, col, col + 2)
    assert "`\\n` and `\\t`" in (diag.hint or "")


def test_the_four_escapes_are_read_and_a_backslash_ending_the_line_is_unterminated() -> None:
    from behgraph.compiler.pipeline import compile_text

    module = parse('const A = "q\\" b\\\\ n\\n t\\t";\n')
    assert module.consts[0].value.value == 'q" b\\ n\n t\t'  # type: ignore[union-attr]
    (diag,) = compile_text('const A = "abc\\\n', "esc.beh").diagnostics
    assert diag.code == "E002" and diag.message == "unterminated string"
