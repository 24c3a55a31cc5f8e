"""One mistake, one diagnostic: what follows from a rejected statement is not reported again;
errors come before warnings. Also the limits and hints added after the QA review."""

from __future__ import annotations

from pathlib import Path

from behgraph.compiler import compile_bytes, compile_file, compile_text
from behgraph.compiler.render import render_plain

HEADER = """\
rate 100 Hz;
levels joints, posture;
const STAND = [0.0, 0.35, -1.1];
plant Legs { impl "t.plant"; control in targets[6]: vec3 (rad); }
behaviour Hold { impl "t.hold"; param value: vec3 (rad); control out out: vec3 (rad); }
behaviour Relay { impl "t.relay"; control in inp: vec3 (rad); control out out: vec3 (rad); }
plant = Legs();
"""
GOOD = """\
stand = Hold(value = STAND) at posture;
relay[6] = Relay() at joints;
stand.out -> relay[*].inp;
relay[*].out -> plant.targets[*];
"""


def codes(text: str) -> list[str]:
    return [d.code for d in compile_text(HEADER + text, "t.beh").diagnostics]


def test_the_good_graph_is_clean() -> None:
    assert codes(GOOD) == []


def test_a_misspelt_type_gives_only_e101() -> None:
    assert codes(GOOD.replace("Relay()", "Relya()")) == ["E101"]


def test_a_misspelt_parameter_gives_only_e105() -> None:
    assert codes(GOOD.replace("value =", "vlaue =")) == ["E105"]


def test_a_wrong_class_priority_gives_only_the_class_errors() -> None:
    text = """\
a[6] = Hold(value = STAND) at posture;
priority p[6]: sensor vec3 (rad) = x > y;
a[*].out -> p[*].x; a[*].out -> p[*].y; p[*].out -> plant.targets[*];
"""
    assert codes(text) == ["E301", "E301", "E301", "W101"]  # Relay is really unused


def test_unconnected_ports_not_named_by_a_rejected_edge_are_still_reported() -> None:
    text = "stand = Hold(value = STAND) at posture;\nstand.out -> nope.inp;\n"
    assert codes(text) == ["E305", "E102", "W101"]  # plant.targets is unconnected anyway


def test_errors_come_before_warnings_each_in_reading_order() -> None:
    text = GOOD.replace("relay[*].out -> plant.targets[*];", "") + "x = Nope() at joints;\n"
    diags = compile_text(HEADER + text, "t.beh").diagnostics
    assert [d.code for d in diags] == ["E305", "E101", "W301"]
    errors = [d.span.line for d in diags if d.is_error]  # type: ignore[union-attr]
    assert errors == sorted(errors)


def test_a_self_suppression_is_e313() -> None:
    text = GOOD.replace(
        "relay[*].out -> plant.targets[*];",
        "relay[*].out -> plant.targets[*] suppressed by relay[*].out;",
    )
    assert codes(text) == ["E313"]


def test_rates_beyond_the_divisor_limit_are_e306() -> None:
    level = compile_text(HEADER.replace("posture;", "posture at 0.0000000001 Hz;") + GOOD, "t.beh")
    assert [d.code for d in level.diagnostics] == ["E306"] and level.schedule is None
    instance = GOOD.replace("at posture", "at posture at 1e-9 Hz")
    assert codes(instance) == ["E306"]
    assert codes(GOOD.replace("at posture", "at posture every 1000000000")) == []
    (every,) = compile_text(
        HEADER + GOOD.replace("at posture", "at posture every 100000000000"), "t.beh"
    ).diagnostics
    assert "at most 10^9" in every.message and "positive integer" not in every.message


def test_the_instance_limit_is_checked_before_expanding() -> None:
    text = "group G { s[1000] = Relay() at joints; }\ng[1000] = G();\n" + GOOD
    result = compile_text(HEADER + text, "t.beh")
    assert [d.code for d in result.diagnostics] == ["E321"]
    assert result.graph is None and "1001001 instances" in result.diagnostics[0].message


def test_a_graph_just_within_the_limit_is_built() -> None:
    text = "group G { s[98] = Hold(value = STAND) at joints; }\ng[1000] = G();\n" + GOOD
    result = compile_text(HEADER + text, "t.beh")
    assert "E321" not in {d.code for d in result.diagnostics}
    assert result.graph is not None and len(result.graph.instances) == 98_000 + 8


def test_syntax_hints_say_what_is_wrong() -> None:
    def hint(text: str, code: str = "E001") -> str:  # E001: a token of the language misplaced
        (diag,) = compile_text(text, "t.beh").diagnostics
        assert diag.code == code
        return diag.hint or ""

    assert "positive" in hint("rate -5 Hz;")
    assert "timeout is a positive" in hint("a.o -> b.i suppressed by c.o for -3 cycles;")
    assert "export" in hint("l[*].h.out -> plant.targets[*];")
    assert "ASCII" in hint("const Ä = 1;", "E002")


def test_an_error_in_an_imported_file_notes_the_import(tmp_path: Path) -> None:
    (tmp_path / "lib.beh").write_text('behaviour X { impl "a";\n param p: flot; }\n')
    (tmp_path / "main.beh").write_text('// main\nimport "lib.beh";\n')
    result = compile_file(str(tmp_path / "main.beh"))
    (diag,) = result.errors
    note = f"imported from {tmp_path / 'main.beh'}:2"
    assert diag.span is not None and diag.span.file.endswith("lib.beh")
    assert diag.to_record()["notes"] == [note]
    assert f"note: {note}" in render_plain(diag, result.sources)


def test_a_missing_top_level_file_does_not_get_the_import_hint(tmp_path: Path) -> None:
    (top,) = compile_file(str(tmp_path / "nope.beh")).diagnostics
    (tmp_path / "main.beh").write_text('import "nope.beh";\n')
    (imported,) = compile_file(str(tmp_path / "main.beh")).diagnostics
    assert top.code == imported.code == "E108"
    assert "import" in (imported.hint or "") and "import" not in (top.hint or "")


def test_bytes_that_are_not_text_give_e004_named_as_given() -> None:
    for data in (b"rate 1 Hz;\xff\n", b"rate 1 Hz;\0\n"):
        (diag,) = compile_bytes(data, "<stdin>").diagnostics
        assert diag.code == "E004" and str(diag.span) == "<stdin>:1:11"
    assert compile_bytes(b"const A = 1;\n").diagnostics == []


class _CountingText(str):
    splits = 0

    def split(self, *args: object, **kwargs: object) -> list[str]:  # type: ignore[override]
        _CountingText.splits += 1
        return super().split(*args, **kwargs)  # type: ignore[arg-type]


def test_rendering_many_diagnostics_splits_the_source_once() -> None:
    text = "".join(f"x{k} = Nope() at joints;\n" for k in range(200))
    result = compile_text(HEADER + text, "t.beh")
    assert len(result.diagnostics) > 200
    sources = {"t.beh": _CountingText(result.sources["t.beh"])}
    for diag in result.diagnostics:
        render_plain(diag, sources)
    assert _CountingText.splits == 1


def test_a_rejected_array_leaves_its_edges_silent() -> None:
    assert codes(GOOD.replace("relay[6]", "relay[0]")) == ["E208"]
    text = GOOD + "priority p[0]: control vec3 (rad) = x > y;\nstand.out -> p[0].x;\n"
    assert codes(text) == ["E208"]


def test_edges_to_a_priority_module_of_an_unknown_type_stay_silent() -> None:
    text = GOOD + "priority p: control flot = x > y;\nstand.out -> p.x;\n"
    assert codes(text) == ["E101"]  # was E999 (an IndexError)


def test_edges_to_a_recursive_group_stay_silent() -> None:
    text = GOOD + "group L { l = L(); export o = l.out; }\nx = L();\nx.o -> relay[0].inp;\n"
    assert codes(text) == ["E317"]  # was E999, then E103 for the rejected export


def test_a_misspelt_instance_port_or_constant_gives_only_its_error() -> None:
    assert codes(GOOD.replace("stand.out ->", "stnad.out ->")) == ["E102"]  # no W301 for stand
    assert codes(GOOD.replace("plant.targets[*]", "plant.target[*]")) == ["E103"]  # no E305
    assert codes(GOOD.replace("value = STAND", "value = STADN")) == ["E107"]  # no W103


def test_an_imported_file_that_is_not_text_notes_the_import(tmp_path: Path) -> None:
    (tmp_path / "lib.beh").write_bytes(b"const A = 1;\xff\n")
    (tmp_path / "main.beh").write_text('import "lib.beh";\n')
    (diag,) = compile_file(str(tmp_path / "main.beh")).diagnostics
    assert diag.code == "E004" and diag.notes == [f"imported from {tmp_path / 'main.beh'}:1"]


# ---- one diagnostic per mistake, while the text is half typed (issue 13) ------------------
def test_a_rejected_source_endpoint_draws_no_w301_on_its_port() -> None:
    text = GOOD.replace("relay[*].out -> plant.targets[*];", "relay.out -> plant.targets[*];")
    assert codes(text) == ["E205"]


def test_a_second_writer_draws_no_w301_on_its_source() -> None:
    text = GOOD + "other = Hold(value = STAND) at posture;\nother.out -> relay[0].inp;\n"
    assert codes(text) == ["E304"]


def test_a_delayed_and_suppressed_edge_draws_no_w301_on_the_suppressor() -> None:
    text = GOOD.replace(
        "relay[*].out -> plant.targets[*];",
        "boss[6] = Relay() at joints;\nstand.out -> boss[*].inp;\n"
        "relay[*].out -> plant.targets[*] delayed suppressed by boss[*].out;",
    )
    assert codes(text) == ["E313"]


def test_a_doubly_starred_endpoint_draws_no_w301() -> None:
    text = GOOD + (
        "multi[2] = Multi() at joints;\nstand.out -> multi[*].inp;\n"
        "multi[*].outs[*] -> relay[0].inp;\n"
    )
    header = HEADER + (
        'behaviour Multi { impl "t.multi"; control in inp: vec3 (rad); '
        "control out outs[2]: vec3 (rad); }\n"
    )
    diags = compile_text(header + text, "t.beh").diagnostics
    assert [d.code for d in diags] == ["E316"]


GROUPED = """\
group Pair {
    a = Relay() at joints;
    b = Relay() at joints;
    c = Hold(value = STAND) at posture;
    export inp = a.inp, b.inp, EXTRA;
    export out = a.out;
    export out2 = b.out;
    export held = c.out;
}
stand = Hold(value = STAND) at posture;
pair = Pair();
stand.out -> pair.inp;
pair.out -> plant.targets[0];
pair.out2 -> plant.targets[1];
pair.held -> plant.targets[2];
relay[3] = Relay() at joints;
stand.out -> relay[*].inp;
relay[0].out -> plant.targets[3];
relay[1].out -> plant.targets[4];
relay[2].out -> plant.targets[5];
"""


def test_the_grouped_graph_is_clean() -> None:
    assert codes(GROUPED.replace(", EXTRA", "")) == []


def test_an_export_whose_targets_differ_in_type_gives_only_e201() -> None:
    assert codes(GROUPED.replace("EXTRA", "c.out")) == ["E201"]


def test_a_misspelt_export_gives_only_e103() -> None:
    """The inner inputs the export meant are not reported unconnected (E305) as well."""
    grouped = GROUPED.replace(", EXTRA", "")
    assert codes(grouped.replace("stand.out -> pair.inp;", "stand.out -> pair.ipn;")) == ["E103"]


def test_an_output_export_with_two_targets_draws_no_w301_on_its_targets() -> None:
    text = GOOD + "group Two { a = Hold(value = STAND) at posture; b = Hold(value = STAND) at " + (
        "posture;\n export out = a.out, b.out; }\ntwo = Two();\ntwo.out -> relay[0].inp;\n"
    )
    assert codes(text.replace("stand.out -> relay[*].inp;", "stand.out -> relay[1].inp;")) == [
        "E305",  # relay[2..5].inp really are unconnected
        "E320",
    ]


def test_a_misspelt_port_type_gives_only_e101() -> None:
    header = HEADER.replace(
        "control out out: vec3 (rad); }\nbehaviour Relay",
        "control out out: vec4 (rad); }\nbehaviour Relay",
    )
    diags = compile_text(header + GOOD, "t.beh").diagnostics
    assert [d.code for d in diags] == ["E101"]


def test_a_missing_levels_statement_gives_only_e307() -> None:
    header = HEADER.replace("levels joints, posture;\n", "")
    diags = compile_text(header + GOOD, "t.beh").diagnostics
    assert [d.code for d in diags] == ["E307"]


def test_a_number_where_none_fits_is_an_unexpected_token() -> None:
    (diag,) = compile_text("const K = 1 2;\n", "t.beh").diagnostics
    assert diag.code == "E001" and "`2`" in diag.message
    assert (diag.span.line, diag.span.col) == (1, 13)  # type: ignore[union-attr]


def test_an_operator_in_an_index_is_an_unexpected_token() -> None:
    diags = compile_text(HEADER + GOOD + "relay[3 + 0].out -> plant.targets[0];\n", "t.beh")
    assert [(d.code, d.message) for d in diags.diagnostics] == [("E001", "unexpected `+`")]


def test_a_stray_character_is_still_an_unexpected_character() -> None:
    (diag,) = compile_text("const K = 1 @;\n", "t.beh").diagnostics
    assert diag.code == "E002"


def test_the_end_of_a_behaviour_body_offers_only_what_fits_there() -> None:
    text = 'behaviour A { impl "x"; param p: float = 1;'
    (diag,) = compile_text(text, "t.beh").diagnostics
    assert diag.code == "E003"
    assert diag.hint is not None and "`param`" in diag.hint and "`}`" in diag.hint
    for misplaced in ("`export`", "`plant`", "`priority`", "a name"):
        assert misplaced not in diag.hint
