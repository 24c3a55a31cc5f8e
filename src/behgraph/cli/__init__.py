"""The `beh` command. Verbs are loaded lazily so that `beh lint` never imports the simulator."""

from __future__ import annotations

import importlib

import click

# verb -> "module:attribute" of a click command. Each verb lives in its own module.
COMMANDS: dict[str, str] = {
    "check": "behgraph.cli.lint:lint",
    "compile": "behgraph.cli.compile:compile_command",
    "experiment": "behgraph.cli.experiment:experiment_command",
    "export": "behgraph.cli.export:export_command",
    "lint": "behgraph.cli.lint:lint",
    "lsp": "behgraph.cli.lsp:lsp",
    "plan": "behgraph.cli.plan:plan",
    "schema": "behgraph.cli.schema:schema",
    "fmt": "behgraph.cli.fmt:fmt",
    "graph": "behgraph.cli.graph:graph",
    "replay": "behgraph.cli.replay:replay_command",
    "run": "behgraph.cli.run:run",
    "view": "behgraph.cli.view:view_command",
    "sweep": "behgraph.cli.sweep:sweep_command",
}


class LazyGroup(click.Group):
    """A click group whose subcommands are imported only when used."""

    def list_commands(self, ctx: click.Context) -> list[str]:
        return sorted(COMMANDS)

    def get_command(self, ctx: click.Context, name: str) -> click.Command | None:
        target = COMMANDS.get(name)
        if target is None:
            return None
        module_name, attribute = target.split(":")
        return getattr(importlib.import_module(module_name), attribute)


@click.group(cls=LazyGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="behgraph")
def main() -> None:
    """behgraph: write, check, compile, draw and run robot behaviour graphs (.beh files)."""
