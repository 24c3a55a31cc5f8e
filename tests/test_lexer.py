"""Highlighting: the Pygments lexer (and its entry point), highlight_beh, the TextMate grammar."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from pygments.lexers import find_lexer_class_for_filename, get_lexer_by_name
from pygments.token import Error, Keyword, Name, Number, String, Token

from behgraph.authoring.lexer import KEYWORDS, BehLexer, highlight_beh

ROOT = Path(__file__).resolve().parents[1]
GRAMMAR = ROOT / "src/behgraph/grammar/beh.lark"
TEXTMATE = ROOT / "editors/vscode/syntaxes/beh.tmLanguage.json"
SHIPPED = sorted(p for g in ("graphs/**/*.beh", "examples/**/*.beh") for p in ROOT.glob(g))


def _doc_examples() -> str:
    text = (ROOT / "docs/language.md").read_text(encoding="utf-8")
    return "\n".join(re.findall(r"```beh\n(.*?)```", text, re.DOTALL))


def _tokens(source: str) -> list[tuple[object, str]]:
    return [(t, v) for t, v in BehLexer().get_tokens(source) if v.strip()]


def test_pygments_finds_the_lexer_through_its_entry_point() -> None:
    assert isinstance(get_lexer_by_name("beh"), BehLexer)
    assert find_lexer_class_for_filename("graphs/lauron.beh") is BehLexer


@pytest.mark.parametrize("path", SHIPPED, ids=[p.name for p in SHIPPED])
def test_shipped_files_lex_without_errors(path: Path) -> None:
    text = path.read_text(encoding="utf-8")
    assert not [v for t, v in BehLexer().get_tokens(text) if t in Error]


def test_documented_examples_lex_without_errors() -> None:
    assert not [v for t, v in BehLexer().get_tokens(_doc_examples()) if t in Error]


def test_keywords_cover_every_word_the_grammar_reserves() -> None:
    grammar = GRAMMAR.read_text(encoding="utf-8")
    literals = set(re.findall(r'"([A-Za-z_]+)"', grammar))
    alternatives = {
        word for group in re.findall(r"/\(([a-z|]+)\)\\b/", grammar) for word in group.split("|")
    }
    assert literals | alternatives
    assert (literals | alternatives) - set(KEYWORDS) == set()


def test_tokens_of_a_declaration() -> None:
    tokens = _tokens(
        'behaviour Step {\n    impl "walking.step";\n    sensor in force: vec3 (N);\n}'
    )
    assert (Keyword.Declaration, "behaviour") in tokens
    assert (Name.Class, "Step") in tokens
    assert (Keyword.Type, "sensor") in tokens and (Keyword.Type, "in") in tokens
    assert (Keyword.Type, "vec3") in tokens
    assert (Name.Label, "N") in tokens
    assert any(t in String for t, v in tokens if "walking.step" in v)


def test_a_port_named_like_a_keyword_is_a_port() -> None:
    tokens = _tokens("target[*].out -> plant.foot_targets[*];")
    assert (Name.Attribute, "out") in tokens
    assert (Name.Attribute, "foot_targets") in tokens


def test_numbers_with_time_units_and_comments() -> None:
    tokens = _tokens(
        "a.x -> b.y suppressed by c.z for 3 cycles; // why\n/* block\n */ rate 1e2 Hz;"
    )
    assert (Number, "3") in tokens and (Keyword.Constant, "cycles") in tokens
    assert (Keyword, "suppressed") in tokens and (Keyword, "by") in tokens
    assert (Token.Comment.Single, "// why") in tokens
    assert any(t is Token.Comment.Multiline for t, _ in tokens)
    assert (Number, "1e2") in tokens and (Keyword.Constant, "Hz") in tokens


def test_highlight_beh_keeps_the_characters_and_colours_them() -> None:
    line = '    gc[6] = GroundContact(index = $i) at compliance;  // "x"'
    text = highlight_beh(line)
    assert text.plain == line
    styled = {line[span.start : span.end] for span in text.spans}
    assert "GroundContact" in styled and "at" in styled and "$i" in styled
    assert '// "x"' in styled


def test_highlight_beh_of_an_unterminated_string_does_not_fail() -> None:
    assert highlight_beh('impl "walking.').plain == 'impl "walking.'


# ---- the TextMate grammar ---------------------------------------------------------------------


def _textmate() -> dict:
    return json.loads(TEXTMATE.read_text(encoding="utf-8"))


def _rules(grammar: dict) -> list[dict]:
    """The top-level patterns with their includes resolved, in order."""
    flat: list[dict] = []

    def add(rule: dict) -> None:
        if "include" in rule:
            add(grammar["repository"][rule["include"].lstrip("#")])
        elif "patterns" in rule and "match" not in rule and "begin" not in rule:
            for inner in rule["patterns"]:
                add(inner)
        else:
            flat.append(rule)

    for rule in grammar["patterns"]:
        add(rule)
    return flat


def _scopes(line: str) -> dict[str, str]:
    """A tiny TextMate engine for one line: the earliest match wins, ties go to the first rule."""
    rules = _rules(_textmate())
    found: dict[str, str] = {}
    position = 0
    while position < len(line):
        best = None
        for rule in rules:
            pattern = rule.get("match") or rule["begin"]
            match = re.compile(pattern).search(line, position)
            if (
                match
                and match.end() > match.start()
                and (best is None or match.start() < best[0].start())
            ):
                best = (match, rule)
        if best is None:
            break
        match, rule = best
        if "begin" in rule:
            stop = _end_of_region(line, match.end(), rule)
            found[line[match.start() : stop]] = rule["name"]
            position = stop
            continue
        if "name" in rule:
            found[match.group(0)] = rule["name"]
        for group, capture in rule.get("captures", {}).items():
            if match.group(int(group)):
                found[match.group(int(group))] = capture["name"].replace("$1", match.group(1))
        position = match.end()
    return found


def _end_of_region(line: str, position: int, rule: dict) -> int:
    """Where a begin/end region closes: inner patterns that match earlier than `end` go first."""
    inner = [re.compile(p["match"]) for p in rule.get("patterns", [])]
    end = re.compile(rule["end"])
    while position <= len(line):
        closing = end.search(line, position)
        skips = [m for m in (p.search(line, position) for p in inner) if m]
        skip = min(skips, key=lambda m: m.start(), default=None)
        if skip is not None and (closing is None or skip.start() < closing.start()):
            position = skip.end()
            continue
        return closing.end() if closing else len(line)
    return len(line)


def test_textmate_grammar_is_a_vscode_grammar_for_beh_files() -> None:
    grammar = _textmate()
    assert grammar["scopeName"] == "source.beh"
    manifest = json.loads((TEXTMATE.parents[1] / "package.json").read_text(encoding="utf-8"))
    contributed = manifest["contributes"]["grammars"][0]
    assert contributed["scopeName"] == "source.beh"
    assert (TEXTMATE.parents[1] / contributed["path"]).resolve() == TEXTMATE.resolve()
    assert ".beh" in manifest["contributes"]["languages"][0]["extensions"]


def test_textmate_patterns_compile() -> None:
    for rule in _rules(_textmate()):
        for key in ("match", "begin", "end"):
            if key in rule:
                re.compile(rule[key])


def test_textmate_scopes_of_typical_lines() -> None:
    scopes = _scopes("behaviour Step {  // the step")
    assert scopes["behaviour"] == "storage.type.behaviour.beh"
    assert scopes["Step"] == "entity.name.type.beh"
    assert scopes["// the step"] == "comment.line.double-slash.beh"

    scopes = _scopes("    optional sensor in force[6]: vec3 (N);")
    assert scopes["sensor"] == "storage.type.port-class.beh"
    assert scopes["vec3"] == "support.type.primitive.beh"
    assert scopes["N"] == "entity.other.unit.beh"

    scopes = _scopes("target[*].out -> kin[*].foot_target suppressed by gc[*].x for 3 cycles;")
    assert scopes["out"] == "variable.other.member.port.beh"
    assert scopes["->"] == "keyword.operator.arrow.beh"
    assert scopes["suppressed"] == "keyword.other.beh"
    assert scopes["cycles"] == "keyword.other.unit.beh"

    scopes = _scopes('gc[6] = GroundContact(index = $i, name = "a\\"b") at compliance;')
    assert scopes["GroundContact"] == "entity.name.type.instance.beh"
    assert scopes["$i"] == "variable.language.index.beh"
    assert scopes['"a\\"b"'] == "string.quoted.double.beh"
