"""The checker: names, types, structure. Each test pins one rule of docs/language.md."""

from __future__ import annotations

from pathlib import Path

import pytest

from behgraph.compiler import compile_file, compile_text

PRELUDE = """\
rate 100 Hz;
levels low, mid, high;
plant P {
    impl "t.plant";
    sensor out s: float (m);
    sensor out arr[3]: vec3 (N);
    control in c: float (m);
    optional control in carr[3]: vec3 (N);
}
behaviour S { impl "t.s"; param k: int = 0; sensor in i: float (m); sensor out o: float (m); }
behaviour C { impl "t.c"; control in i: float (m); control out o: float (m); }
behaviour OS { impl "t.os"; optional sensor in i: float (m); sensor out o: float (m); }
behaviour OC { impl "t.oc"; optional control in i: float (m); control out o: float (m); }
plant = P();
"""
# A clean tail that connects the plant's required input.
FEED = "feed = OC() at high;\nfeed.o -> plant.c;\n"


def diagnostics(body: str, prelude: str = PRELUDE + FEED, **kw: object) -> list[tuple[str, int]]:
    """(code, line within `body`) of every diagnostic, except the prelude's unused types."""
    offset = prelude.count("\n")
    result = compile_text(prelude + body, "t.beh", **kw)  # type: ignore[arg-type]
    found = [(d.code, d.span.line - offset if d.span else 0) for d in result.diagnostics]
    return [(code, line) for code, line in found if not (code == "W101" and line <= 0)]


def codes(body: str, **kw: object) -> set[str]:
    return {code for code, _ in diagnostics(body, **kw)}


def test_prelude_is_clean() -> None:
    result = compile_text(PRELUDE + FEED, "t.beh")
    assert result.ok and {d.code for d in result.diagnostics} == {"W101"}  # S, C, OS unused


# ---- names (E1xx) ----------------------------------------------------------------------------


def test_unknown_type_suggests_the_close_name() -> None:
    result = compile_text(PRELUDE + FEED + "x = SS() at low;", "t.beh")
    (diag,) = [d for d in result.diagnostics if d.is_error]
    assert diag.code == "E101" and diag.hint == "did you mean `S`?"


def test_unknown_instance_and_port() -> None:
    # errors first; `b.i` is named by the rejected edge and `a.o` is what `a.oo` meant, so
    # neither is reported unconnected
    assert diagnostics("a = OS() at low;\nnope.o -> a.i;\n") == [("E102", 2), ("W301", 1)]
    assert diagnostics("a = OS() at low;\nb = OS() at low;\na.oo -> b.i;\n") == [
        ("E103", 3), ("W301", 2)]


def test_unknown_level_and_missing_level() -> None:
    assert ("E104", 1) in diagnostics("a = OS() at middle;")
    assert ("E310", 1) in diagnostics("a = OS();")


def test_unknown_and_missing_parameters() -> None:
    body = "behaviour R { impl \"t.r\"; param need: int; }\nr = R(nede = 1) at low;\n"
    assert diagnostics(body) == [("E105", 2)]  # `nede` is taken for `need`: no E111
    body = "behaviour R { impl \"t.r\"; param need: int; }\nr = R(zzz = 1) at low;\n"
    found = diagnostics(body)
    assert ("E105", 2) in found and ("E111", 2) in found


def test_duplicate_names() -> None:
    assert ("E106", 2) in diagnostics("a = OS() at low;\na = OS() at mid;\n")
    assert ("E106", 1) in diagnostics("behaviour S { impl \"t\"; }")


def test_unknown_name_in_expression_and_circular_constant() -> None:
    assert ("E107", 1) in diagnostics("b = S(k = NOPE) at low;\nplant.s -> b.i;")
    assert "E107" in codes("const A = B;\nconst B = A;\nx = S(k = A) at low;\nplant.s -> x.i;")


def test_index_var_outside_an_array() -> None:
    assert "E112" in codes("x = S(k = $i) at low;\nplant.s -> x.i;")


def test_unknown_implementation_only_when_catalog_given() -> None:
    body = "a = OS() at low;\n"
    assert "E110" not in codes(body)
    known = {"t.plant", "t.s", "t.c", "t.oc"}
    result = compile_text(PRELUDE + FEED + body, "t.beh", known_impls=known)
    (diag,) = [d for d in result.diagnostics if d.is_error]
    assert (diag.code, diag.span.line) == ("E110", 12)  # the `impl` of OS
    assert diag.hint is not None and diag.hint.startswith("did you mean")


def test_type_without_impl() -> None:
    assert "E318" in codes("behaviour N { sensor out o: float; }")


# ---- types (E2xx) ----------------------------------------------------------------------------


def test_type_shape_and_unit_mismatch() -> None:
    body = ("behaviour V { impl \"t\"; optional sensor in v: vec3 (m); "
            "optional sensor in f: float (s); }\nv = V() at low;\n")
    assert ("E201", 3) in diagnostics(body + "plant.s -> v.v;\n")
    assert ("E202", 3) in diagnostics(body + "plant.s -> v.f;\n")


def test_units_are_compared_only_when_both_sides_have_one() -> None:
    body = "behaviour U { impl \"t\"; sensor in f: float; }\nu = U() at low;\nplant.s -> u.f;\n"
    assert codes(body) == set()


def test_parameter_value_must_fit_its_type() -> None:
    body = ("behaviour R { impl \"t\"; param v: vec3; param n: int = 0; param b: bool = false; }\n"
            "r1 = R(v = [1, 2]) at low;\nr2 = R(v = [1, 2, 3], n = 1.5) at low;\n"
            "r3 = R(v = [1, 2, 3], b = 1) at low;\n")
    found = diagnostics(body)
    assert [line for code, line in found if code == "E203"] == [2, 3, 4]


def test_int_parameters_widen_to_float() -> None:
    result = compile_text(PRELUDE + FEED + "behaviour R { impl \"t\"; param g: float = 1; }\n"
                          "r = R() at low;\n", "t.beh")
    assert result.ok
    (r,) = [i for i in result.schedule.instances if i.path == "r"]
    assert r.params == {"g": 1.0} and isinstance(r.params["g"], float)


def test_index_out_of_range_and_missing_index() -> None:
    assert ("E204", 2) in diagnostics("a[2] = OS() at low;\nplant.s -> a[2].i;\n")
    assert ("E205", 2) in diagnostics("a[2] = OS() at low;\nplant.s -> a.i;\n")
    assert ("E205", 2) in diagnostics("a = OS() at low;\nplant.arr -> a.i;\n")
    assert ("E205", 2) in diagnostics("a = OS() at low;\nplant.s -> a[0].i;\n")


def test_star_sizes_must_match() -> None:
    body = ("behaviour F { impl \"t\"; sensor in f: vec3 (N); }\nf[2] = F() at low;\n"
            "plant.arr[*] -> f[*].f;\n")
    assert ("E206", 3) in diagnostics(body)


def test_invalid_expressions() -> None:
    assert "E207" in codes("const A = 1 / 0;\nx = S(k = A) at low;\nplant.s -> x.i;")
    assert "E207" in codes('const A = "a" * 2;\nx = S(k = A) at low;\nplant.s -> x.i;')


def test_array_size_must_be_positive_integer() -> None:
    assert ("E208", 1) in diagnostics("a[0] = OS() at low;")
    assert ("E208", 2) in diagnostics("const N = 2.5;\na[N] = OS() at low;")


# ---- structure (E3xx) ------------------------------------------------------------------------


def test_port_class_violations() -> None:
    assert ("E301", 2) in diagnostics("a = OC() at low;\nplant.s -> a.i;\n")
    assert ("E301", 2) in diagnostics("a = OS() at low;\na.i -> a.i;\n")


def test_two_writers_on_one_input() -> None:
    body = "a = OS() at mid;\nb = OS() at low;\nplant.s -> a.i;\nb.o -> a.i;\n"
    assert ("E304", 4) in diagnostics(body)


def test_unconnected_required_input_is_an_error_optional_is_not() -> None:
    assert diagnostics("a = S() at low;\n") == [("E305", 1), ("W301", 1)]
    assert diagnostics("a = OS() at low;\n") == [("W301", 1)]


def test_divisors_must_be_positive_integers_dividing_the_base_rate() -> None:
    prelude = PRELUDE.replace("levels low, mid, high;", "levels low every 0, mid at 30 Hz, "
                              "high every 2.5;")
    found = diagnostics("", prelude=prelude + FEED)
    assert [code for code, _ in found].count("E306") == 3


def test_instance_divisor_overrides_its_level() -> None:
    result = compile_text(PRELUDE + FEED + "a = OS() at low every 4;\nb = OS() at low at 25 Hz;"
                          "\nc = OS() at mid;\nplant.s -> a.i;\nplant.s -> b.i;\nplant.s -> c.i;\n",
                          "t.beh")
    divisors = {i.path: i.divisor for i in result.schedule.instances}
    assert divisors["a"] == 4 and divisors["b"] == 4 and divisors["c"] == 1


def test_rate_and_levels_required_and_unique() -> None:
    text = PRELUDE.replace("rate 100 Hz;\n", "") + FEED
    assert "E307" in {d.code for d in compile_text(text, "t.beh").diagnostics}
    assert "E314" in codes("rate 50 Hz;")
    assert "E310" in codes("", prelude=PRELUDE.replace("levels low,", "levels plant, low,") + FEED)


def test_equal_priorities() -> None:
    assert ("E308", 1) in diagnostics("priority p: control float (m) = a > b > a;")


def test_conflicting_priorities_warn() -> None:
    body = ("x = OC() at high;\ny = OC() at high;\nd1 = OC() at low;\nd2 = OC() at low;\n"
            "priority p1: control float (m) = first > second;\n"
            "priority p2: control float (m) = first > second;\n"
            "x.o -> p1.first;\ny.o -> p1.second;\ny.o -> p2.first;\nx.o -> p2.second;\n"
            "p1.out -> d1.i;\np2.out -> d2.i;\nd1.o -> plant.carr[0];\nd2.o -> plant.carr[1];")
    assert ("W308", 6) in diagnostics(body)


def test_exactly_one_plant() -> None:
    assert "E311" in codes("plant2 = P();")
    assert "E311" in codes("", prelude=PRELUDE.replace("plant = P();\n", ""))
    assert "E310" in codes("x = P() at low;")


def test_timeouts() -> None:
    body = "a = OC() at high;\nb = OC() at high;\nt = OC() at low;\n"
    assert ("E313", 4) in diagnostics(body + "a.o -> t.i suppressed by b.o for 1.5 cycles;")
    assert ("W302", 4) in diagnostics(body + "a.o -> t.i suppressed by b.o for 0.001 s;")
    assert ("E313", 4) in diagnostics(body + "a.o -> t.i delayed suppressed by b.o;")


def test_plant_port_classes() -> None:
    assert "E315" in codes('plant Q { impl "t"; sensor in x: float; }')


def test_star_on_both_parts_of_an_endpoint() -> None:
    body = "behaviour F { impl \"t\"; sensor in f[3]: vec3 (N); }\nf[3] = F() at low;\n"
    assert ("E316", 3) in diagnostics(body + "plant.arr[0] -> f[*].f[*];")


def test_optional_output_is_an_error() -> None:
    assert "E319" in codes('behaviour Z { impl "t"; optional sensor out o: float; }')


def test_output_export_has_one_target() -> None:
    body = ("group G { a = OS() at low; b = OS() at low; export o = a.o, b.o; }\n"
            "g = G();\n")
    assert "E320" in codes(body)


def test_group_containing_itself() -> None:
    assert "E317" in codes("group G { g = G(); }\ng = G();")


# ---- lints (W…) ------------------------------------------------------------------------------


def test_unused_declarations() -> None:
    found = codes("behaviour Unused { impl \"t\"; }\nconst K = 1;\n"
                  "group G { param p: int; a = OS() at low; }\ng = G(p = 1);\n")
    assert {"W101", "W102", "W103"} <= found


def test_dangling_outputs_warn_except_the_plant() -> None:
    assert diagnostics("a = OS() at low;\nplant.s -> a.i;\n") == [("W301", 1)]


# ---- groups, arrays, imports -----------------------------------------------------------------

GROUPS = """\
behaviour V { impl "t.v"; param index: int; param side: float = 1;
              sensor in f: vec3 (N); control out t: vec3 (N); }
behaviour W { impl "t.w"; optional sensor in f: vec3 (N); sensor out seen: bool; }
behaviour B { impl "t.b"; optional sensor in seen: bool; }
const SIDES = [1, 1, -1];
group Leg {
    param index: int;
    param side: float = 1.0;
    v = V(index = index, side = side) at low;
    w = W() at mid;
    export force = v.f, w.f;
    export target = v.t;
    export seen = w.seen;
}
leg[3] = Leg(index = $i, side = SIDES[$i]);
plant.arr[*] -> leg[*].force;
leg[*].target -> plant.carr[*];
watch = B() at high;
leg[1].seen -> watch.seen;
"""


def test_groups_inline_with_explicit_exports_and_per_index_parameters() -> None:
    result = compile_text(PRELUDE + FEED + GROUPS, "t.beh")
    found = [d.code for d in result.diagnostics if d.code != "W101"]
    assert found == ["W301"]  # leg[0].w.seen, leg[2].w.seen
    schedule = result.schedule
    by_path = {i.path: i for i in schedule.instances}
    assert by_path["leg[2].v"].params == {"index": 2, "side": -1.0}
    assert by_path["leg[2].v"].level == "low" and by_path["leg[2].w"].level == "mid"
    ports = schedule.ports
    copies = {(ports[st.src].path, ports[st.dst].path) for st in schedule.steps
              if st.kind == "copy"}
    assert ("plant.arr[2]", "leg[2].v.f") in copies and ("plant.arr[2]", "leg[2].w.f") in copies
    assert ("leg[0].v.t", "plant.carr[0]") in copies
    assert ("leg[1].w.seen", "watch.seen") in copies


STAR_EXPORTS = """
behaviour V { impl "t.v"; sensor in f: vec3 (N); control out t: vec3 (N); }
group Bank {
    v[3] = V() at low;
    export force = v[*].f;
    export target = v[*].t;
}
bank = Bank();
plant.arr[*] -> bank.force[*];
bank.target[*] -> plant.carr[*];
"""


def test_star_exports_are_port_arrays() -> None:
    result = compile_text(PRELUDE + FEED + STAR_EXPORTS, "t.beh")
    assert result.ok and [d.code for d in result.diagnostics if d.code != "W101"] == []
    ports = result.schedule.ports
    copies = {(ports[st.src].path, ports[st.dst].path) for st in result.schedule.steps
              if st.kind == "copy"}
    for k in range(3):
        assert (f"plant.arr[{k}]", f"bank.v[{k}].f") in copies
        assert (f"bank.v[{k}].t", f"plant.carr[{k}]") in copies
    assert "E206" in codes(STAR_EXPORTS.replace("v[3]", "v[2]"))  # 2 exported, 3 on the plant
    double = 'behaviour W { impl "t.w"; optional sensor in g[2]: vec3 (N); }\n'
    double += "group G { w[3] = W() at low; export g = w[*].g[*]; }\ng = G();\n"
    assert "E316" in codes(double)


def test_group_internals_are_not_visible_outside() -> None:
    found = codes(GROUPS + "leg[0].v -> watch.seen;")
    assert "E103" in found or "E001" in found
    assert "E103" in codes(GROUPS + "leg[0].t -> plant.c;")


def test_imports_bring_declarations(tmp_path: Path) -> None:
    (tmp_path / "lib").mkdir()
    (tmp_path / "lib" / "types.beh").write_text(
        'behaviour OS2 { impl "t"; optional sensor in i: float (m); }\nconst Q = 3;\n')
    (tmp_path / "main.beh").write_text(PRELUDE + FEED + 'import "lib/types.beh";\n'
                                       "a[Q] = OS2() at low;\n")
    result = compile_file(str(tmp_path / "main.beh"))
    assert result.ok, result.diagnostics
    assert len([i for i in result.schedule.instances if i.type_name == "OS2"]) == 3


def test_import_cycles_missing_files_and_symlink_loops(tmp_path: Path) -> None:
    (tmp_path / "a.beh").write_text('import "b.beh";\nconst A = 1;\n')
    (tmp_path / "b.beh").write_text('import "a.beh";\nconst B = 1;\n')
    assert "E109" in {d.code for d in compile_file(str(tmp_path / "a.beh")).diagnostics}
    (tmp_path / "c.beh").write_text('import "missing.beh";\n')
    assert {d.code for d in compile_file(str(tmp_path / "c.beh")).diagnostics} == {"E108"}
    (tmp_path / "loop.beh").symlink_to(tmp_path / "loop.beh")
    (tmp_path / "d.beh").write_text('import "loop.beh";\n')
    assert {d.code for d in compile_file(str(tmp_path / "d.beh")).diagnostics} == {"E109"}


def test_imported_file_may_hold_only_declarations(tmp_path: Path) -> None:
    (tmp_path / "lib.beh").write_text("rate 10 Hz;\n")
    (tmp_path / "main.beh").write_text(PRELUDE + FEED + 'import "lib.beh";\n')
    assert "E312" in {d.code for d in compile_file(str(tmp_path / "main.beh")).diagnostics}


def test_a_library_file_checks_clean_without_a_graph() -> None:
    result = compile_text('behaviour X { impl "t"; sensor in a: float; }\nconst K = 2;\n')
    assert result.diagnostics == [] and result.schedule is None


@pytest.mark.parametrize("graph", ["graphs/lauron.beh", "graphs/balance_only.beh"])
def test_the_projects_graphs_have_no_errors(graph: str) -> None:
    from behgraph.catalogs import implementation_names

    path = Path(__file__).parent.parent / graph
    result = compile_file(str(path), known_impls=implementation_names())
    assert result.ok, [f"{d.span}: {d.code} {d.message}" for d in result.errors]


def test_an_unconnected_priority_slot_is_an_unconnected_input() -> None:
    body = ("x = OC() at high;\nd = OC() at low;\npriority p: control float (m) = a > b;\n"
            "x.o -> p.a;\np.out -> d.i;\n")
    assert ("E305", 3) in diagnostics(body)


def test_suppressor_must_be_an_output_of_the_wires_class_and_type() -> None:
    body = "a = OC() at high;\nt = OC() at low;\ns = OS() at low;\n"
    assert ("E301", 4) in diagnostics(body + "a.o -> t.i suppressed by s.o;\nplant.s -> s.i;")
    assert ("E301", 4) in diagnostics(body + "a.o -> t.i inhibited by t.i;")
    vec = "behaviour VC { impl \"t\"; control out v: vec3 (N); }\nvc = VC() at high;\n"
    assert ("E201", 6) in diagnostics(body + vec + "a.o -> t.i suppressed by vc.v;")


def test_any_output_of_the_wires_class_may_inhibit() -> None:
    body = ("behaviour Flag { impl \"t\"; control out stop: bool; }\nstop = Flag() at high;\n"
            "a = OC() at high;\nt = OC() at low;\na.o -> t.i inhibited by stop.stop;\n")
    assert [c for c, _ in diagnostics(body) if c.startswith("E")] == []


def test_suppressor_arrays_pair_with_the_wires_or_fan_out() -> None:
    body = ("a[3] = OC() at high;\nt[3] = OC() at low;\nz = OC() at high;\nb[2] = OC() at high;\n")
    assert [c for c, _ in diagnostics(body + "a[*].o -> t[*].i suppressed by z.o;")
            if c.startswith("E")] == []
    assert ("E206", 5) in diagnostics(body + "a[*].o -> t[*].i suppressed by b[*].o;")


def test_suppression_into_an_exported_input_feeds_every_target() -> None:
    body = ("group Two { x = OC() at low; y = OC() at low; export cmd = x.i, y.i; }\n"
            "two = Two();\na = OC() at high;\nb = OC() at high;\n"
            "a.o -> two.cmd suppressed by b.o;\n")
    result = compile_text(PRELUDE + FEED + body, "t.beh")
    assert result.ok
    (arbiter,) = result.schedule.arbiters
    readers = {result.schedule.ports[st.dst].path for st in result.schedule.steps
               if st.kind == "copy" and st.src == arbiter.output}
    assert readers == {"two.x.i", "two.y.i"}


def test_an_arbiter_nobody_reads_warns() -> None:
    assert ("W303", 1) in diagnostics("priority p: control float (m) = a > b;\n"
                                      "x = OC() at high;\nx.o -> p.a;\nx.o -> p.b;\n")
