"""`beh replay LOG [GRAPH]`: feed a recording's plant outputs through a graph and compare.

Exit status: 0 when the replayed messages equal the recorded ones, 1 at the first difference
(or when the replay itself faults), 2 for a bad log or graph.
"""

from __future__ import annotations

import json
import sys
from dataclasses import asdict
from pathlib import Path

import click

from behgraph.cli.common import GivenPath, Number, message_of, override_options, text_or_json_option
from behgraph.compiler.errors import CompileError
from behgraph.compiler.overrides import Overrides
from behgraph.compiler.schedule import Schedule
from behgraph.runtime.executor import BindError
from behgraph.runtime.faults import BehaviourFault
from behgraph.runtime.recording import RecordingError, load_recording
from behgraph.runtime.replay import ReplayError, ReplayReport, replay

EXIT_IDENTICAL, EXIT_DIFFERENT, EXIT_BAD_INPUT = 0, 1, 2


class ReplayInputError(Exception):
    """GRAPH or the options for it cannot be used (not a file, not a schedule); the message is
    ready to print. A GRAPH that does not compile raises the one CompileError."""


@click.command(
    "replay",
    epilog="""\b
Exit status: 0 identical, 1 a difference (or the replay faulted), 2 a bad log or graph.
\b
Examples:
  beh run graphs/lauron.beh --seconds 5 --record --out results/walk
  beh replay results/walk/recording.arrows                     # the recorded schedule again
  beh replay results/walk/recording.arrows graphs/lauron.beh   # the graph as it is now
  beh replay --all --format json results/walk/recording.arrows graphs/lauron.beh""",
)
@click.argument("log", type=GivenPath(path_type=Path))
@click.argument("graph", type=GivenPath(path_type=Path), required=False)
@click.option(
    "--all",
    "all_ports",
    is_flag=True,
    help="Compare every recorded port, not only the plant's commands.",
)
@click.option(
    "--tolerance",
    type=Number(0.0),
    default=0.0,
    show_default=True,
    help="Largest absolute difference of float data that still counts as equal (finite, >= 0).",
)
@text_or_json_option("output_format")
@override_options
def replay_command(
    log: Path,
    graph: Path | None,
    all_ports: bool,
    tolerance: float,
    output_format: str,
    overrides: Overrides,
) -> None:
    """Replay LOG (a recording of `beh run --record`) through GRAPH (.beh or compiled .json).

    The recorded plant outputs are fed to the graph cycle by cycle; the graph's commands to the
    plant (with --all: every port) are compared with the recording. Reports the first cycle and
    the ports that differ, and how GRAPH differs from the schedule that was recorded. Without
    GRAPH, the recorded schedule itself is replayed (a determinism check).

    -D, --set and --rate compile a .beh GRAPH as `beh run` did with them for the log (a run
    with `--rate 50` is replayed with `--rate 50`).
    """
    try:
        if not overrides.empty and (graph is None or graph.suffix == ".json"):
            raise ReplayInputError(
                "-D, --set and --rate compile a .beh GRAPH; a compiled schedule already has "
                "them compiled in (give the .beh graph)"
            )
        recording = load_recording(log)
        schedule = load_schedule(graph, overrides) if graph is not None else recording.schedule()
        if schedule is None:
            raise ReplayInputError(f"{log}: the recording holds no schedule; give GRAPH")
        report = replay(
            recording, schedule, scope="all" if all_ports else "commands", tolerance=tolerance
        )
    except (RecordingError, ReplayError, ReplayInputError, CompileError, BindError) as exc:
        click.echo(f"error: {exc}", err=True)
        sys.exit(EXIT_BAD_INPUT)
    except BehaviourFault as fault:  # in setup(): the graph cannot even start
        click.echo(f"error: {fault}", err=True)
        sys.exit(EXIT_BAD_INPUT)
    if output_format == "json":
        shown = str(graph) if graph is not None else None
        click.echo(json.dumps({"log": str(log), "graph": shown, **asdict(report)}, indent=2))
    else:
        click.echo(render_report(log, graph, report))
    sys.exit(EXIT_IDENTICAL if report.identical else EXIT_DIFFERENT)


def load_schedule(graph: Path, overrides: Overrides | None = None) -> Schedule:
    """A compiled schedule (.json from `beh compile`) or a .beh graph compiled now."""
    if not graph.exists():
        raise ReplayInputError(f"{graph}: no such file")
    if graph.suffix == ".json":
        try:
            return Schedule.from_json(graph.read_text(encoding="utf-8"))
        except UnicodeDecodeError as exc:
            raise ReplayInputError(f"{graph}: not a compiled schedule: {message_of(exc)}") from exc
        except ValueError as exc:
            raise ReplayInputError(f"{graph}: not a compiled schedule: {_first_line(exc)}") from exc
    from behgraph.runs.compile import compile_graph

    return compile_graph(graph, overrides)


def _first_line(exc: Exception) -> str:
    return str(exc).splitlines()[0] if str(exc) else type(exc).__name__


def render_report(log: Path, graph: Path | None, report: ReplayReport) -> str:
    compared = f"{len(report.compared)} port(s)"
    where = graph if graph is not None else "the recorded schedule"
    lines = []
    if report.graph_changes:
        lines.append(f"note: {graph} differs from the recorded schedule:")
        lines += [f"  {change}" for change in report.graph_changes]
    if report.recording_status == "interrupted" and report.recording_fault is not None:
        lines.append(f"note: the recorded run was {report.recording_fault['message']}")
    elif report.recording_fault is not None:
        lines.append(
            f"note: the recorded run stopped on a fault: {report.recording_fault['message']}"
        )
    elif report.recording_status == "cut short":
        lines.append(
            "note: the recording was cut short (the run was killed or the disk filled); "
            "its complete chunks are replayed"
        )
    if not report.compared:
        lines.append(
            "warning: no port of the recording was compared (the graph shares none "
            "with it, or has no plant commands; try --all)"
        )
    if report.fault is not None:
        lines.append(
            f"{log}: the replay through {where} faulted at cycle {report.first_cycle}: "
            f"{report.fault}"
        )
    elif report.identical:
        lines.append(
            f"{log}: identical — {report.cycles} cycle(s) replayed through {where}, "
            f"{compared} compared each cycle"
        )
    else:
        lines.append(
            f"{log}: first difference at cycle {report.first_cycle} "
            f"(t = {report.t:.6g} s) in {len(report.differences)} of {compared}:"
        )
        for diff in report.differences:
            largest = f" (largest difference {diff.largest:.3g})" if diff.largest else ""
            lines.append(
                f"  {diff.port}: recorded {diff.recorded}, replayed {diff.replayed}{largest}"
            )
    return "\n".join(lines)
