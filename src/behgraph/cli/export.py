"""`beh export LOG --to parquet|csv -o FILE`: a recording as a table, one row per cycle."""

from __future__ import annotations

from pathlib import Path

import click

from behgraph.cli.common import EXIT_USAGE, fail, output_file

FORMATS = ("parquet", "csv")


@click.command(
    "export",
    epilog="""\b
Columns: cycle, t, every port (vectors one column per element: plant.foot_force[0].x),
arbiter/<path>/winner and /hold, world/... (docs/runtime.md, "Recording").
Exit status: 0 written, 2 a bad recording or an unwritable FILE.
\b
Examples:
  beh run graphs/lauron.beh --seconds 5 --record --out results/walk
  beh export results/walk/recording.arrows --to parquet -o walk.parquet
  beh export results/walk/recording.arrows --to csv -o walk.csv""",
)
@click.argument("log", type=click.Path(path_type=Path))
@click.option("--to", "target", type=click.Choice(FORMATS), required=True, help="table format")
@click.option("-o", "--output", "output_name", required=True, metavar="FILE", help="write here")
def export_command(log: Path, target: str, output_name: str) -> None:
    """Write LOG (a recording of `beh run --record`) as a Parquet or CSV table, a row a cycle."""
    from behgraph import atomic
    from behgraph.runtime.recording import RecordingError, load_recording
    from behgraph.runtime.recording_table import recording_table

    output = output_file(output_name)
    try:
        table = recording_table(load_recording(log))
    except RecordingError as error:
        fail(f"error: {error}", EXIT_USAGE)
    try:
        with atomic.atomic_path(output) as temporary:
            _write(table, target, temporary)
    except OSError as error:
        fail(f"error: cannot write {output}: {error.strerror or error}", EXIT_USAGE)
    click.echo(f"wrote {output} ({table.num_rows} rows, {table.num_columns} columns)", err=True)


def _write(table: object, target: str, path: Path) -> None:
    import pyarrow as pa

    assert isinstance(table, pa.Table)
    if target == "parquet":
        import pyarrow.parquet as pq

        pq.write_table(table, path)
        return
    import pyarrow.csv as csv

    plain = table.cast(
        pa.schema(
            pa.field(f.name, pa.string()) if pa.types.is_dictionary(f.type) else f
            for f in table.schema
        )
    )
    csv.write_csv(plain, path)
