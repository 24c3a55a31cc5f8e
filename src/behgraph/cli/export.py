"""`beh export LOG --to parquet|csv|mcap|gif -o FILE`: a recording as a table, as an MCAP file
for Foxglove, or as the walk.gif animation."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import click

from behgraph.cli.common import EXIT_USAGE, GivenPath, fail, output_file

TABLES = ("parquet", "csv")
FORMATS = (*TABLES, "mcap", "gif")

if TYPE_CHECKING:
    from behgraph.runtime.recording import Recording


@click.command(
    "export",
    epilog="""\b
parquet, csv: one row per cycle; columns cycle, t, every port (vectors one column per
  element: plant.foot_force[0].x), arbiter/<path>/winner and /hold, world/...
mcap: JSON channels Foxglove opens: /ports/<instance> (that instance's ports per cycle),
  /arbiters (the winners), /tf (foxglove.FrameTransforms: trunk and leg segments),
  /scene (foxglove.SceneUpdate: terrain, trunk, legs, feet), /world; log time = simulated time
gif: the run's animation (walk.gif) drawn from the recorded world
(docs/runtime.md, "Recording" and "Exports").
Exit status: 0 written, 2 a bad recording or an unwritable FILE.
\b
Examples:
  beh run graphs/lauron.beh --seconds 5 --record --out results/walk
  beh export results/walk/recording.arrows --to parquet -o walk.parquet
  beh export results/walk/recording.arrows --to csv -o walk.csv
  beh export results/walk/recording.arrows --to mcap -o walk.mcap
  beh export results/walk/recording.arrows --to gif -o walk.gif""",
)
@click.argument("log", type=GivenPath(path_type=Path))
@click.option("--to", "target", type=click.Choice(FORMATS), required=True, help="output format")
@click.option("-o", "--output", "output_name", required=True, metavar="FILE", help="write here")
def export_command(log: Path, target: str, output_name: str) -> None:
    """Write LOG (a recording of `beh run --record`) as a Parquet or CSV table (a row a cycle),
    an MCAP file (Foxglove) or a GIF of the walk."""
    from behgraph import atomic
    from behgraph.runtime.recording import RecordingError, load_recording

    output = output_file(output_name)
    try:
        recording = load_recording(log)
        with atomic.atomic_path(output) as temporary:
            what = _write(recording, target, temporary)
    except RecordingError as error:
        fail(f"error: {error}", EXIT_USAGE)
    except OSError as error:
        fail(f"error: cannot write {output}: {error.strerror or error}", EXIT_USAGE)
    click.echo(f"wrote {output} ({what})", err=True)


def _write(recording: Recording, target: str, path: Path) -> str:
    """Write `recording` as `target` to `path`; what was written, in a few words."""
    if target == "mcap":
        from behgraph.runs.recording_mcap import write_mcap

        counts = write_mcap(recording, path)
        return f"{sum(counts.values())} messages on {len(counts)} topics"
    if target == "gif":
        from behgraph.runs.walk_gif import walk_gif

        walk_gif(recording, path)
        return f"{recording.cycles} cycles"
    return _write_table(recording, target, path)


def _write_table(recording: Recording, target: str, path: Path) -> str:
    import pyarrow as pa

    from behgraph.runtime.recording_table import recording_table

    table = recording_table(recording)
    if target == "parquet":
        import pyarrow.parquet as pq

        pq.write_table(table, path)
    else:
        import pyarrow.csv as csv

        plain = table.cast(
            pa.schema(
                pa.field(f.name, pa.string()) if pa.types.is_dictionary(f.type) else f
                for f in table.schema
            )
        )
        csv.write_csv(plain, path)
    return f"{table.num_rows} rows, {table.num_columns} columns"
