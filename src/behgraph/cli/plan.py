"""`beh plan FILE`: print the schedule readably, one step a line."""

from __future__ import annotations

import click

from behgraph.cli.common import GivenPath, compile_or_exit, file_access_options, override_options
from behgraph.compiler import schedule as s
from behgraph.compiler.file_access import FileAccess
from behgraph.compiler.overrides import Overrides


def step_line(schedule: s.Schedule, number: int, step: s.Step) -> str:
    """`  12  sense    compliance  sense      leg[3].gc  (every 2)`"""
    ports = schedule.ports
    if isinstance(step, s.CopyStep):
        what = f"{ports[step.src].path} -> {ports[step.dst].path}"
        if step.delayed:
            what += "  (previous cycle)"
    elif isinstance(step, s.ArbitrateStep):
        arbiter = schedule.arbiters[step.arbiter]
        slots = ", ".join(ports[i].name for i in arbiter.inputs)
        what = f"{arbiter.path}  {arbiter.kind}({slots})"
        if arbiter.timeout is not None:
            what += f" for {arbiter.timeout.value:g} {arbiter.timeout.unit}"
    else:
        what = schedule.instances[step.instance].path
    rate = f"  (every {step.divisor})" if step.divisor != 1 else ""
    return f"{number:>5}  {step.pass_:<8} {step.level:<12} {step.kind:<11} {what}{rate}"


def plan_text(schedule: s.Schedule) -> str:
    head = (
        f"# {schedule.source}: {len(schedule.steps)} steps, {len(schedule.instances)} "
        f"instances, {len(schedule.arbiters)} arbiters, {len(schedule.ports)} ports, "
        f"base rate {schedule.base_rate_hz:g} Hz\n"
        f"# levels (bottom to top): {', '.join(schedule.levels)}\n"
        f"{_overrides_line(schedule)}"
        f"{'step':>5}  {'pass':<8} {'level':<12} {'kind':<11} what\n"
    )
    lines = [step_line(schedule, n, step) for n, step in enumerate(schedule.steps)]
    return head + "\n".join(lines) + "\n"


def _overrides_line(schedule: s.Schedule) -> str:
    if not schedule.overrides:
        return ""
    return f"# overrides: {' '.join(o.as_option() for o in schedule.overrides)}\n"


@click.command(
    "plan",
    epilog="""\b
Examples:
  beh plan examples/hello.beh
  beh plan examples/multirate.beh --rate 200
  beh plan - < draft.beh                (stdin, shown as <stdin>)""",
)
@click.argument("file", type=GivenPath(dir_okay=False, allow_dash=True))
@override_options
@file_access_options
def plan(file: str, overrides: Overrides, access: FileAccess) -> None:
    """Print the schedule of FILE (`-`: stdin): one step a line with its pass, level and path.
    The header names the overrides applied (-D, --set, --rate).

    Exit status: 0 printed, 1 errors, 2 usage error or unreadable file.
    """
    schedule = compile_or_exit(file, overrides=overrides, access=access).schedule
    assert schedule is not None
    click.echo(plan_text(schedule), nl=False)
