"""`python -m behgraph.cli`: the `beh` command."""

from behgraph.cli import main

main(prog_name="beh")
