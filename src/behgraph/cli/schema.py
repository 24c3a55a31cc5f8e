"""`beh schema`: the JSON Schema of the compiled form (or of the AST)."""

from __future__ import annotations

import json

import click


@click.command(
    "schema",
    epilog="""\b
Examples:
  beh schema > schedule.schema.json
  beh schema --ast""",
)
@click.option(
    "--ast",
    "of_ast",
    is_flag=True,
    help="The schema of a parsed file (the AST) instead of the compiled schedule.",
)
def schema(of_ast: bool) -> None:
    """Print the JSON Schema of the compiled Schedule (what `beh compile` writes)."""
    if of_ast:
        from behgraph.compiler.ast import Module

        document = Module.model_json_schema()
    else:
        from behgraph.compiler.schedule import Schedule

        document = Schedule.model_json_schema(by_alias=True)
    click.echo(json.dumps(document, indent=2, sort_keys=True))
