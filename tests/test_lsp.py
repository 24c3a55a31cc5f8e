"""`beh lsp` driven over stdio by a real LSP client (pytest-lsp): diagnostics as you type,
hover, definition across an import, completion, rename, formatting and quick fixes, on copies
of the shipped graphs (edits never touch the repository). Positions are found in the text, so
the tests do not depend on the graphs' line numbers."""

from __future__ import annotations

import asyncio
import shutil
import sys
from collections.abc import Sequence
from pathlib import Path

import pytest
import pytest_lsp
from lsprotocol import types
from pytest_lsp import ClientServerConfig, LanguageClient

REPO = Path(__file__).resolve().parent.parent
pytestmark = pytest.mark.asyncio(loop_scope="module")

SMALL = """\
rate 100 Hz;
levels low, high;
const GAIN = 2 * 0.5;
plant Robot { impl "sim.lauron"; control in target: float (rad); sensor out angle: float (rad); }
behaviour Follow {
    impl "walking.balance_dof";
    param gain: float = 1.0;
    // the measured angle
    sensor in angle: float (rad);
    control out target: float (rad);
}
plant = Robot();
follow = Follow(gain = GAIN) at low;
plant.angle -> follow.angle;
follow.target -> plant.target;
"""


@pytest.fixture(scope="module")
def workspace(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("ws")
    shutil.copytree(REPO / "graphs", root / "graphs")
    return root


@pytest_lsp.fixture(
    scope="module",
    config=ClientServerConfig(server_command=[sys.executable, "-m", "behgraph", "lsp"]),
)
async def client(lsp_client: LanguageClient) -> object:
    await lsp_client.initialize_session(
        types.InitializeParams(capabilities=types.ClientCapabilities())
    )
    yield
    await lsp_client.shutdown_session()


# ---- helpers ------------------------------------------------------------------------------
async def _published(client: LanguageClient, uri: str) -> Sequence[types.Diagnostic]:
    """The diagnostics published for `uri` after the caller forgot the previous ones."""
    for _ in range(1000):  # at most 10 s
        found = client.diagnostics.get(uri)
        if found is not None:
            return found
        await asyncio.sleep(0.01)
    raise AssertionError(f"no diagnostics published for {uri}")


async def open_file(
    client: LanguageClient, path: Path, text: str | None = None
) -> tuple[str, Sequence[types.Diagnostic]]:
    uri = path.as_uri()
    text = path.read_text() if text is None else text
    client.diagnostics.pop(uri, None)
    client.text_document_did_open(
        types.DidOpenTextDocumentParams(
            types.TextDocumentItem(uri=uri, language_id="beh", version=1, text=text)
        )
    )
    return uri, await _published(client, uri)


_versions: dict[str, int] = {}


async def replace_text(client: LanguageClient, uri: str, text: str) -> Sequence[types.Diagnostic]:
    client.diagnostics.pop(uri, None)
    _versions[uri] = _versions.get(uri, 1) + 1
    client.text_document_did_change(
        types.DidChangeTextDocumentParams(
            text_document=types.VersionedTextDocumentIdentifier(uri=uri, version=_versions[uri]),
            content_changes=[types.TextDocumentContentChangeWholeDocument(text=text)],
        )
    )
    return await _published(client, uri)


def position(text: str, needle: str, offset: int = 0) -> types.Position:
    """Where `needle` (its first occurrence, plus `offset` characters) is in `text`."""
    index = text.index(needle) + offset
    line = text.count("\n", 0, index)
    return types.Position(line=line, character=index - (text.rfind("\n", 0, index) + 1))


def apply_edits(text: str, edits: Sequence[types.TextEdit]) -> str:
    lines = text.split("\n")
    offsets = [0]
    for line in lines:
        offsets.append(offsets[-1] + len(line) + 1)

    def at(pos: types.Position) -> int:
        return offsets[pos.line] + pos.character

    for edit in sorted(edits, key=lambda e: at(e.range.start), reverse=True):
        text = text[: at(edit.range.start)] + edit.new_text + text[at(edit.range.end) :]
    return text


def doc(uri: str) -> types.TextDocumentIdentifier:
    return types.TextDocumentIdentifier(uri=uri)


# ---- tests --------------------------------------------------------------------------------
async def test_diagnostics_follow_the_edits(client: LanguageClient, workspace: Path) -> None:
    uri, clean = await open_file(client, workspace / "small.beh", SMALL)
    assert list(clean) == []
    broken = SMALL.replace("follow.target -> plant.target;", "follow.taget -> plant.target;")
    (diag,) = await replace_text(client, uri, broken)
    assert diag.code == "E103" and diag.source == "beh"
    assert "did you mean `target`?" in diag.message  # the hint comes with the message
    assert diag.range.start == position(broken, "follow.taget")
    assert list(await replace_text(client, uri, SMALL)) == []


async def test_a_syntax_error_is_shown_where_it_is(client: LanguageClient, workspace: Path) -> None:
    uri, _ = await open_file(client, workspace / "syntax.beh", SMALL)
    broken = SMALL.replace("levels low, high;", "levels low high;")
    diags = await replace_text(client, uri, broken)
    assert [d.code for d in diags] == ["E001"]
    assert diags[0].range.start == position(broken, "high;")


async def test_an_e304_relates_the_other_writer(client: LanguageClient, workspace: Path) -> None:
    text = (
        SMALL
        + "again = Follow() at low;\nplant.angle -> again.angle;\nagain.target -> plant.target;\n"
    )
    _, diags = await open_file(client, workspace / "writers.beh", text)
    (diag,) = [d for d in diags if d.code == "E304"]
    assert diag.related_information is not None
    (first,) = diag.related_information
    assert first.message == "first writer"
    assert first.location.range.start == position(text, "follow.target -> plant.target")


async def test_hover_shows_what_the_compiler_knows(client: LanguageClient, workspace: Path) -> None:
    uri, _ = await open_file(client, workspace / "hover.beh", SMALL)

    async def hover(needle: str, offset: int = 0) -> str:
        found = await client.text_document_hover_async(
            types.HoverParams(text_document=doc(uri), position=position(SMALL, needle, offset))
        )
        assert found is not None and isinstance(found.contents, types.MarkupContent)
        return found.contents.value

    port = await hover("follow.angle;", len("follow."))
    assert "sensor in" in port and "unit: rad" in port and "the measured angle" in port
    instance = await hover("follow = ")
    assert "level `low`" in instance and "100 Hz" in instance
    assert "| `gain` | `1` |" in instance  # GAIN = 2 * 0.5, evaluated
    assert "value: `1`" in await hover("GAIN)")


async def test_definition_and_references_cross_the_imports(
    client: LanguageClient, workspace: Path
) -> None:
    lauron = workspace / "graphs" / "lauron.beh"
    uri, diags = await open_file(client, lauron)
    assert [d.code for d in diags if d.severity == types.DiagnosticSeverity.Error] == []
    text = lauron.read_text()
    stmt = next(line for line in text.splitlines() if "= FourLevels(" in line)
    found = await client.text_document_definition_async(
        types.DefinitionParams(
            text_document=doc(uri), position=position(text, stmt, stmt.index("FourLevels"))
        )
    )
    assert isinstance(found, types.Location)
    target = Path(found.range and found.uri.removeprefix("file://"))
    assert target.name == "stacks.beh"
    line = target.read_text().splitlines()[found.range.start.line]
    assert line[found.range.start.character :].startswith("FourLevels")
    refs = await client.text_document_references_async(
        types.ReferenceParams(
            text_document=doc(uri),
            position=position(text, stmt, stmt.index("FourLevels")),
            context=types.ReferenceContext(include_declaration=True),
        )
    )
    files = {Path(r.uri.removeprefix("file://")) for r in refs}
    assert {"lauron.beh", "stacks.beh"} <= {f.name for f in files}
    # the other graphs of the workspace reading stacks.beh, open or not, that use the group too
    assert all("FourLevels" in f.read_text() for f in files)


async def test_completion_after_a_dot_offers_the_ports_of_that_side(
    client: LanguageClient, workspace: Path
) -> None:
    uri, _ = await open_file(client, workspace / "complete.beh", SMALL)
    typed = SMALL + "follow."
    await replace_text(client, uri, typed)
    end = types.Position(line=typed.count("\n"), character=len("follow."))
    items = await client.text_document_completion_async(
        types.CompletionParams(text_document=doc(uri), position=end)
    )
    assert isinstance(items, types.CompletionList)
    assert [i.label for i in items.items] == ["target"]  # before `->`: outputs only
    typed = SMALL + "plant.angle -> follow."
    await replace_text(client, uri, typed)
    end = types.Position(line=typed.count("\n"), character=len("plant.angle -> follow."))
    items = await client.text_document_completion_async(
        types.CompletionParams(text_document=doc(uri), position=end)
    )
    assert isinstance(items, types.CompletionList)
    assert [i.label for i in items.items] == ["angle"]  # after `->`: inputs


async def test_rename_changes_every_use_or_says_why_not(
    client: LanguageClient, workspace: Path
) -> None:
    uri, _ = await open_file(client, workspace / "rename.beh", SMALL)
    edit = await client.text_document_rename_async(
        types.RenameParams(
            text_document=doc(uri), position=position(SMALL, "follow ="), new_name="keeper"
        )
    )
    assert edit is not None and edit.changes is not None
    renamed = apply_edits(SMALL, edit.changes[uri])
    assert "follow" not in renamed and renamed.count("keeper") == 3
    with pytest.raises(Exception, match="implementation reads its ports by name"):
        await client.text_document_prepare_rename_async(
            types.PrepareRenameParams(
                text_document=doc(uri), position=position(SMALL, "follow.angle", 7)
            )
        )
    with pytest.raises(Exception, match="already declared"):
        await client.text_document_rename_async(
            types.RenameParams(
                text_document=doc(uri), position=position(SMALL, "Follow("), new_name="Robot"
            )
        )


async def test_formatting_is_beh_fmt(client: LanguageClient, workspace: Path) -> None:
    messy = SMALL.replace("follow.target -> plant.target;", "follow.target->plant.target ;")
    uri, _ = await open_file(client, workspace / "fmt.beh", messy)
    edits = await client.text_document_formatting_async(
        types.DocumentFormattingParams(
            text_document=doc(uri), options=types.FormattingOptions(tab_size=4, insert_spaces=True)
        )
    )
    assert edits is not None
    from behgraph.authoring.formatter import format_text

    assert apply_edits(messy, edits) == format_text(messy)


async def test_requests_on_a_document_never_opened_are_answered_empty(
    client: LanguageClient, tmp_path: Path
) -> None:
    # not on disk, or not text: nothing is read for it (pygls would read the disk and raise)
    (tmp_path / "binary.beh").write_bytes(b"\xff\xfe\x00")
    for name in ("missing.beh", "binary.beh"):
        doc = types.TextDocumentIdentifier(uri=(tmp_path / name).as_uri())
        options = types.FormattingOptions(tab_size=4, insert_spaces=True)
        assert (
            await client.text_document_formatting_async(
                types.DocumentFormattingParams(doc, options)
            )
            is None
        )
        tokens = await client.text_document_semantic_tokens_full_async(
            types.SemanticTokensParams(doc)
        )
        assert tokens is not None and list(tokens.data) == []
        everything = types.Range(types.Position(0, 0), types.Position(1, 0))
        actions = await client.text_document_code_action_async(
            types.CodeActionParams(doc, everything, types.CodeActionContext(diagnostics=[]))
        )
        assert not actions
        found = await client.text_document_completion_async(
            types.CompletionParams(doc, types.Position(0, 0))
        )
        assert found is not None and list(found.items) == []


async def test_a_cycle_offers_to_delay_an_edge(client: LanguageClient, workspace: Path) -> None:
    text = SMALL + (
        'behaviour Loop { impl "walking.balance_dof"; control in i: float; '
        "control out o: float; }\n"
        "a = Loop() at low;\nb = Loop() at low;\na.o -> b.i;\nb.o -> a.i;\n"
    )
    uri, diags = await open_file(client, workspace / "cycle.beh", text)
    (cycle,) = [d for d in diags if d.code == "E303"]
    assert cycle.related_information and len(cycle.related_information) >= 1
    actions = await _actions(client, uri, [cycle])
    assert actions and all("delayed" in a.title for a in actions)
    assert actions[0].edit is not None and actions[0].edit.changes is not None
    fixed = apply_edits(text, actions[0].edit.changes[uri])
    assert [d.code for d in await replace_text(client, uri, fixed) if d.code == "E303"] == []


async def test_an_unconnected_input_can_be_made_optional(
    client: LanguageClient, workspace: Path
) -> None:
    text = SMALL.replace("plant.angle -> follow.angle;\n", "")
    uri, diags = await open_file(client, workspace / "optional.beh", text)
    (missing,) = [d for d in diags if d.code == "E305"]
    (action,) = await _actions(client, uri, [missing])
    assert action.edit is not None and action.edit.changes is not None
    fixed = apply_edits(text, action.edit.changes[uri])
    assert "optional sensor in angle" in fixed
    assert [d.code for d in await replace_text(client, uri, fixed)] == []


async def _actions(
    client: LanguageClient, uri: str, diags: list[types.Diagnostic]
) -> list[types.CodeAction]:
    found = await client.text_document_code_action_async(
        types.CodeActionParams(
            text_document=doc(uri),
            range=diags[0].range,
            context=types.CodeActionContext(diagnostics=diags),
        )
    )
    return [a for a in found or [] if isinstance(a, types.CodeAction)]


async def test_a_misspelt_port_in_lauron_is_fixed_by_its_quick_fix(
    client: LanguageClient, workspace: Path
) -> None:
    """The acceptance: typing a misspelt port on an edge gives E103 with a "did you mean" quick
    fix that, applied, leaves the file clean."""
    lauron = workspace / "graphs" / "lauron.beh"
    uri, before = await open_file(client, lauron)
    text = lauron.read_text()
    edge = "plant.foot_force[*] -> lower.foot_force[*];"
    assert edge in text
    typo = text.replace(edge, "plant.foot_force[*] -> lower.foot_forse[*];")
    (diag,) = await replace_text(client, uri, typo)
    assert diag.code == "E103" and "did you mean `foot_force`?" in diag.message
    (action,) = await _actions(client, uri, [diag])
    assert action.edit is not None and action.edit.changes is not None
    fixed = apply_edits(typo, action.edit.changes[uri])
    assert fixed == text
    after = list(await replace_text(client, uri, fixed))
    assert after == list(before)
    assert [d for d in after if d.severity == types.DiagnosticSeverity.Error] == []


async def test_editing_an_import_rechecks_the_open_files_importing_it(
    client: LanguageClient, workspace: Path
) -> None:
    types_part, graph_part = SMALL.split("plant = Robot();\n")
    header = "rate 100 Hz;\nlevels low, high;\nconst GAIN = 2 * 0.5;\n"
    library = types_part.removeprefix(header)
    (workspace / "types.beh").write_text(library)
    main_text = 'import "types.beh";\n' + header + "plant = Robot();\n" + graph_part
    main_uri, clean = await open_file(client, workspace / "main.beh", main_text)
    assert list(clean) == []
    lib_uri, _ = await open_file(client, workspace / "types.beh", library)
    found = await client.text_document_definition_async(
        types.DefinitionParams(text_document=doc(main_uri), position=position(main_text, "types"))
    )
    assert isinstance(found, types.Location) and found.uri == lib_uri  # an import's file
    client.diagnostics.pop(main_uri, None)
    await replace_text(client, lib_uri, library.replace("control out target", "control out tagret"))
    diags = await _published(client, main_uri)  # unsaved: read from the editor's buffer
    (diag,) = diags
    assert diag.code == "E103" and diag.range.start == position(main_text, "follow.target")


# ---- the file-access policy ---------------------------------------------------------------
SECRET = "root:x:0:0:the-secret-first-line"


async def test_the_server_applies_the_file_access_policy_to_imports_and_path_parameters(
    client: LanguageClient, workspace: Path
) -> None:
    """As `beh lint`: an import or a `path` parameter leaving the graph's directory is refused
    (E120, E121) and nothing of the file is shown, even when the file is open in the editor."""
    (workspace / "secret.toml").write_text(SECRET + "\n")
    (workspace / "secret.beh").write_text(SECRET + "\n")
    await open_file(client, workspace / "secret.beh", f"const LEAK = 1; // {SECRET}\n")
    project = workspace / "policy"
    project.mkdir()
    importing = 'import "../secret.beh";\n' + SMALL
    _, diags = await open_file(client, project / "import.beh", importing)
    assert [(d.code, d.range.start) for d in diags] == [
        ("E120", position(importing, 'import "../secret.beh"'))
    ]
    table = 'param gain: float = 1.0;\n    param table: path = "";'
    reading = SMALL.replace("param gain: float = 1.0;", table) + (
        'other = Follow(table = "../secret.toml") at high;\nplant.angle -> other.angle;\n'
    )
    _, diags = await open_file(client, project / "path.beh", reading)
    errors = [d for d in diags if d.severity == types.DiagnosticSeverity.Error]
    assert [(d.code, d.range.start) for d in errors] == [
        ("E121", position(reading, '"../secret.toml"'))
    ]
    assert "secret.toml" in errors[0].message and "--allow-outside" in errors[0].message
    assert all(SECRET not in d.message for d in [*diags, *errors])


# ---- positions in UTF-16 code units ---------------------------------------------------------
EMOJI = "\N{GRINNING FACE}" * 4  # outside the BMP: 2 UTF-16 code units each, 1 code point


def position16(text: str, needle: str, offset: int = 0) -> types.Position:
    """As `position`, with the column in UTF-16 code units (LSP's default encoding)."""
    index = text.index(needle) + offset
    start = text.rfind("\n", 0, index) + 1
    units = len(text[start:index].encode("utf-16-le")) // 2
    return types.Position(line=text.count("\n", 0, index), character=units)


EMOJI_TEXT = (
    SMALL.replace("const GAIN =", f"/* {EMOJI} */ const GAIN =")
    .replace("follow = Follow(", f"/* {EMOJI} */ follow = Follow(")
    .replace("follow.target -> plant.target;", f"/* {EMOJI} */ follow.taget -> plant.target;")
)


async def test_diagnostic_ranges_count_utf16_code_units(
    client: LanguageClient, workspace: Path
) -> None:
    _, diags = await open_file(client, workspace / "emoji.beh", EMOJI_TEXT)
    (diag,) = diags
    assert diag.code == "E103"
    assert diag.range.start == position16(EMOJI_TEXT, "follow.taget")
    assert diag.range.end == position16(EMOJI_TEXT, " -> plant.target")
    assert diag.range.start != position(EMOJI_TEXT, "follow.taget")  # the emoji count twice


async def test_hover_and_definition_read_and_answer_utf16_positions(
    client: LanguageClient, workspace: Path
) -> None:
    uri, _ = await open_file(client, workspace / "emoji_query.beh", EMOJI_TEXT)
    at_last_letter = position16(EMOJI_TEXT, "GAIN) at low", len("GAI"))
    found = await client.text_document_hover_async(
        types.HoverParams(text_document=doc(uri), position=at_last_letter)
    )
    assert found is not None and isinstance(found.contents, types.MarkupContent)
    assert "value: `1`" in found.contents.value
    target = await client.text_document_definition_async(
        types.DefinitionParams(text_document=doc(uri), position=at_last_letter)
    )
    assert isinstance(target, types.Location) and target.uri == uri
    assert target.range.start == position16(EMOJI_TEXT, "GAIN = 2")
    assert target.range.end == position16(EMOJI_TEXT, " = 2 * 0.5")
