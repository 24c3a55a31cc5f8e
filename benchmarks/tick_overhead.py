"""Per-cycle cost of the executor against hand-called code and py_trees (issue 4, Performance).

For graphs of N trivial behaviours (N = 10, 60, 600) — a chain `b[k].out -> b[k+1].inp` in the
control pass where every 5th behaviour is fed by a two-slot priority module over the two
behaviours before it — measure the time of one cycle of:

  (a) the executor bound to the schedule (with output validation on, and with it off);
  (b) the same behaviour classes called by hand in the same order, with the same data passing:
      shared Port objects along edges, the priority modules evaluated inline, outputs cleared;
  (c) py_trees ticking a Sequence of N trivial behaviours passing the same value along
      (plain attributes, no blackboard: the cheapest data passing py_trees allows).

The candidates run interleaved, briefly, `--repeats` times each; reported are the median times
and the medians of the per-repeat ratios a/b (goal <= 1.5) and c/a (goal >= 10).

    .venv/bin/python benchmarks/tick_overhead.py [--repeats 41] [--sizes 10 60 600] [--lauron]

With --lauron it also times the shipped LAURON graph (graphs/lauron.beh): a 1 s DART run is
recorded, then the executor's cycles are timed fed from that recording (no physics), with and
without message checks, and the recorder's cost per cycle.
"""

from __future__ import annotations

import argparse
import gc
import statistics
import time
from collections.abc import Callable
from types import SimpleNamespace

import py_trees

from behgraph.compiler.schedule import (
    Arbiter,
    ArbitrateStep,
    ControlStep,
    CopyStep,
    Instance,
    Port,
    PortClass,
    PortType,
    Schedule,
)
from behgraph.runtime.behaviour import Behaviour, Clock
from behgraph.runtime.behaviour import Port as RuntimePort
from behgraph.runtime.executor import Executor
from behgraph.runtime.recorder import Recorder
from behgraph.runtime.registry import Registry

FLOAT = PortType(base="float")
PRIORITY_EVERY = 5


class Trivial(Behaviour):
    """out = inp + 1 (0 when nothing comes in)."""

    def control(self) -> None:
        value = self.i.inp.value
        self.o.out.value = 1.0 if value is None else value + 1.0


def fed_by_priority(k: int) -> bool:
    return k >= 2 and k % PRIORITY_EVERY == 0


def chain_schedule(n: int) -> Schedule:
    ports: list[Port] = []
    instances: list[Instance] = []
    arbiters: list[Arbiter] = []
    steps: list[object] = []

    def port(owner: str, name: str, cls: PortClass) -> int:
        ports.append(Port(id=len(ports), owner=owner, name=name, port_class=cls, type=FLOAT))
        return len(ports) - 1

    outs: list[int] = []
    for k in range(n):
        path = f"b[{k}]"
        inp = port(path, "inp", PortClass.CONTROL_IN)
        out = port(path, "out", PortClass.CONTROL_OUT)
        instances.append(
            Instance(
                path=path,
                type_name="Trivial",
                impl="bench.trivial",
                level="low",
                index=k,
                ports={"inp": inp, "out": out},
            )
        )
        if fed_by_priority(k):
            slots = [port(f"p[{k}]", f"slot{s}", PortClass.CONTROL_IN) for s in range(2)]
            prio_out = port(f"p[{k}]", "out", PortClass.CONTROL_OUT)
            arbiters.append(
                Arbiter(
                    path=f"p[{k}]",
                    kind="priority",
                    port_class="control",
                    level="low",
                    inputs=slots,
                    output=prio_out,
                )
            )
            steps.append(CopyStep(pass_="control", level="low", src=outs[k - 1], dst=slots[0]))
            steps.append(CopyStep(pass_="control", level="low", src=outs[k - 2], dst=slots[1]))
            steps.append(ArbitrateStep(pass_="control", level="low", arbiter=len(arbiters) - 1))
            steps.append(CopyStep(pass_="control", level="low", src=prio_out, dst=inp))
        elif k > 0:
            steps.append(CopyStep(pass_="control", level="low", src=outs[k - 1], dst=inp))
        steps.append(ControlStep(pass_="control", level="low", instance=k))
        outs.append(out)
    return Schedule(
        source="<benchmark>",
        base_rate_hz=100.0,
        levels=["plant", "low"],
        ports=ports,
        instances=instances,
        arbiters=arbiters,
        steps=steps,
    )


def executor_cycle(n: int, validate: bool) -> Callable[[], None]:
    registry = Registry({"bench.trivial": Trivial}, use_catalogs=False)
    executor = Executor(chain_schedule(n), registry=registry, validate=validate)
    return executor.cycle


def hand_cycle(n: int) -> Callable[[], None]:
    """The same classes wired by hand: Port objects shared along edges, priorities inline."""
    clock = Clock(0.01)
    behaviours: list[Trivial] = []
    outputs: list[RuntimePort] = []
    prio_outputs: list[RuntimePort] = []
    plan: list[tuple[Trivial, tuple[RuntimePort, RuntimePort, RuntimePort] | None]] = []
    for k in range(n):
        behaviour = Trivial()
        out = RuntimePort(f"b[{k}].out")
        prio = None
        if fed_by_priority(k):
            inp = RuntimePort(f"p[{k}].out")
            prio = (outputs[k - 1], outputs[k - 2], inp)
            prio_outputs.append(inp)
        else:
            inp = outputs[k - 1] if k > 0 else RuntimePort(f"b[{k}].inp")
        behaviour.i = SimpleNamespace(inp=inp)
        behaviour.o = SimpleNamespace(out=out)
        behaviour.params = SimpleNamespace()
        behaviour.clock = clock
        behaviours.append(behaviour)
        outputs.append(out)
        plan.append((behaviour, prio))
    cleared = outputs + prio_outputs

    def cycle() -> None:
        for port in cleared:
            port.value = None
        for behaviour, prio in plan:
            if prio is not None:
                first, second, dst = prio
                value = first.value
                dst.value = value if value is not None else second.value
            behaviour.control()

    return cycle


class TrivialTreeBehaviour(py_trees.behaviour.Behaviour):
    def __init__(self, name: str, previous: TrivialTreeBehaviour | None) -> None:
        super().__init__(name)
        self.previous = previous
        self.value: float | None = None

    def update(self) -> py_trees.common.Status:
        before = self.previous.value if self.previous is not None else None
        self.value = 1.0 if before is None else before + 1.0
        return py_trees.common.Status.SUCCESS


def py_trees_cycle(n: int) -> Callable[[], None]:
    children: list[TrivialTreeBehaviour] = []
    for k in range(n):
        children.append(TrivialTreeBehaviour(f"b{k}", children[-1] if children else None))
    root = py_trees.composites.Sequence("root", memory=False, children=children)
    root.setup_with_descendants()
    return root.tick_once


def seconds_per_cycle(cycle: Callable[[], None], cycles: int) -> float:
    gc.disable()
    try:
        start = time.perf_counter()
        for _ in range(cycles):
            cycle()
        return (time.perf_counter() - start) / cycles
    finally:
        gc.enable()


def measure(n: int, repeats: int) -> tuple[dict[str, float], dict[str, float]]:
    """Median seconds per cycle of each candidate, and the median of the per-repeat ratios.

    Each repeat runs every candidate briefly, one right after the other, so that the ratios
    compare runs made under the same load (the machine is shared); the medians of the ratios
    are steadier than ratios of medians.
    """
    candidates = {
        "a": executor_cycle(n, validate=True),
        "a_nv": executor_cycle(n, validate=False),
        "b": hand_cycle(n),
        "c": py_trees_cycle(n),
    }
    cycles = max(5, 2_000 // n)
    samples: dict[str, list[float]] = {name: [] for name in candidates}
    for cycle in candidates.values():
        seconds_per_cycle(cycle, cycles)  # warm up
    for _ in range(repeats):
        for name, cycle in candidates.items():
            samples[name].append(seconds_per_cycle(cycle, cycles))
    ratios = {
        "a/b": [a / b for a, b in zip(samples["a"], samples["b"], strict=True)],
        "a_nv/b": [a / b for a, b in zip(samples["a_nv"], samples["b"], strict=True)],
        "c/a": [c / a for c, a in zip(samples["c"], samples["a"], strict=True)],
    }
    medians = {name: statistics.median(values) for name, values in samples.items()}
    return medians, {name: statistics.median(values) for name, values in ratios.items()}


def lauron_figures(repeats: int) -> None:
    import tempfile
    from pathlib import Path

    from behgraph.runs.compile import compile_graph
    from behgraph.runs.session import RunOptions, run_session
    from behgraph.runtime.recording import load_recording
    from behgraph.runtime.replay import LogPlant

    graph = Path(__file__).resolve().parents[1] / "graphs" / "lauron.beh"
    schedule = compile_graph(graph)
    timings: dict[str, list[float]] = {"checks on": [], "checks off": [], "record()": []}
    with tempfile.TemporaryDirectory() as tmp:
        log = Path(tmp) / "recording.arrows"
        run_session(schedule, RunOptions(seconds=1.0, record=log))
        recording = load_recording(log)
        gc.collect()
        for _ in range(repeats):
            for validate, name in ((True, "checks on"), (False, "checks off")):
                replayed = Executor(schedule, LogPlant(recording), validate=validate)
                timings[name].append(seconds_per_replayed_cycle(replayed, recording.cycles))
            replayed = Executor(schedule, LogPlant(recording))
            with Recorder(Path(tmp) / "again.arrows", replayed) as again:
                spent = seconds_per_recorded_cycle(replayed, again, recording.cycles)
                timings["record()"].append(spent)
    print(
        f"\nLAURON graph: {len(schedule.instances)} instances, {len(schedule.arbiters)} "
        f"arbiters, {len(schedule.ports)} ports, {len(schedule.steps)} steps; executor fed "
        f"from a recording (no physics), median of {repeats}:"
    )
    for name, values in timings.items():
        print(f"  {name:<11} {statistics.median(values) * 1e6:7.1f} µs per cycle")


def seconds_per_replayed_cycle(executor: Executor, cycles: int) -> float:
    start = time.perf_counter()
    for _ in range(cycles):
        executor.cycle()
        executor.clock.advance()
    return (time.perf_counter() - start) / cycles


def seconds_per_recorded_cycle(executor: Executor, recorder: Recorder, cycles: int) -> float:
    spent = 0.0
    for _ in range(cycles):
        executor.cycle()
        start = time.perf_counter()
        recorder.record()
        spent += time.perf_counter() - start
        executor.clock.advance()
    return spent / cycles


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=41)
    parser.add_argument("--sizes", type=int, nargs="+", default=[10, 60, 600])
    parser.add_argument("--lauron", action="store_true", help="also time the LAURON graph")
    args = parser.parse_args()
    print(
        f"median per-cycle time over {args.repeats} interleaved repeats (µs), per behaviour "
        "in brackets; ratios are medians of per-repeat ratios"
    )
    print(
        f"{'N':>5} {'(a) executor':>20} {'a, no validation':>20} {'(b) by hand':>20} "
        f"{'(c) py_trees':>20} {'a/b':>6} {'a_nv/b':>7} {'c/a':>6} {'(a-b)/N':>9}"
    )
    for n in args.sizes:
        m, r = measure(n, args.repeats)
        cells = [f"{m[k] * 1e6:9.1f} [{m[k] * 1e9 / n:5.0f} ns]" for k in ("a", "a_nv", "b", "c")]
        print(
            f"{n:>5} {cells[0]:>20} {cells[1]:>20} {cells[2]:>20} {cells[3]:>20} "
            f"{r['a/b']:6.2f} {r['a_nv/b']:7.2f} {r['c/a']:6.1f} "
            f"{(m['a'] - m['b']) * 1e9 / n:7.0f}ns"
        )
    if args.lauron:
        lauron_figures(15)


if __name__ == "__main__":
    main()
