"""The examples a new user copies from `beh VERB --help` work as written: every example of the
verbs that only compile (lint, compile, plan, graph, fmt --check, schema) runs on the shipped
graphs and exits 0 (`beh compile --help` showed `--set 'drive.gain=2'`, a parameter no shipped
graph has), and every `--set` a help text or docs/python.md shows names a parameter of
graphs/lauron.beh."""

from __future__ import annotations

import os
import re
import shlex
from glob import glob
from pathlib import Path
from shutil import which

import pytest
from click.testing import CliRunner

from behgraph.cli import main

REPO = Path(__file__).resolve().parent.parent
COMPILING_VERBS = ("lint", "compile", "plan", "graph", "fmt", "schema")
NEEDS_INPUT = re.compile(r"(^|\s)-(\s|$)|[<|>]|draft\.beh|results/")  # stdin, pipes, a run's log


def _help(verb: str) -> str:
    result = CliRunner().invoke(main, [verb, "--help"], terminal_width=200)
    assert result.exit_code == 0, result.output
    return result.output


def _examples(verb: str) -> list[list[str]]:
    """The example commands of `beh VERB --help`, each without its trailing comment."""
    _, _, tail = _help(verb).partition("Examples:")
    commands = []
    for line in tail.splitlines():
        text = re.split(r"\s{2,}\(|\s+#", line.strip())[0]
        if text.startswith(f"beh {verb}") and not NEEDS_INPUT.search(text):
            commands.append(shlex.split(text)[1:])
    return commands


@pytest.mark.parametrize(
    "command", [c for verb in COMPILING_VERBS for c in _examples(verb)], ids=" ".join
)
def test_each_help_example_of_a_compiling_verb_runs_as_written(
    command: list[str], tmp_path: Path
) -> None:
    if command[0] == "graph" and command[-1].endswith((".svg", ".png")) and not which("dot"):
        pytest.skip("SVG and PNG need Graphviz's dot, as the help says")
    for shipped in ("graphs", "examples", "robots"):
        (tmp_path / shipped).symlink_to(REPO / shipped)
    if command[:2] == ["fmt", "graphs"]:  # rewrites in place: say --check instead
        command = ["fmt", "--check", *command[1:]]
    here = os.getcwd()
    os.chdir(tmp_path)
    try:  # the shell expands `graphs/*.beh`
        words = [w for a in command for w in (sorted(glob(a)) if a.endswith("*.beh") else [a])]
        result = CliRunner().invoke(main, words)
    finally:
        os.chdir(here)
    # --strict fails on the shipped graphs' warnings (W301: outputs kept for probes), as it should
    assert result.exit_code in ({0, 1} if "--strict" in command else {0}), result.output
    assert "error[" not in result.output and "Traceback" not in result.output


def test_there_are_examples_to_check() -> None:
    assert len(_examples("compile")) >= 2 and _examples("plan") and _examples("graph")


SHOWN_SETS = re.compile(r"""(?:--set '?|sets=\{")([a-z][\w.\[\]*]*)[=":]""")


def _shown_sets() -> set[str]:
    texts = [_help(verb) for verb in ("compile", "run", "plan")]
    texts.append((REPO / "docs" / "python.md").read_text())
    found = {m.group(1) for text in texts for m in SHOWN_SETS.finditer(text)}
    # click wraps the option's help: also the paths named in the --set option's own text
    found |= set(re.findall(r"(\w+\.\w+)=\d", _help("compile").replace("\n", " ")))
    return found


@pytest.mark.parametrize("path", sorted(_shown_sets()))
def test_each_set_a_help_text_or_the_python_page_shows_names_a_parameter(path: str) -> None:
    if path.startswith("step[") or path.startswith("walk."):
        pytest.skip("the option text's generic forms, relative to a group")
    result = CliRunner().invoke(main, ["lint", "graphs/lauron.beh", "--set", f"{path}=0.1"])
    assert "E114" not in result.output and "E115" not in result.output, result.output
