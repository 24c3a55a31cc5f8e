"""Every arbitration rule of docs/language.md, pinned cycle by cycle, for sensor and control data.

Each test builds: scripted sources -> arbiter slots -> arbiter -> probe, runs a few cycles and
compares what the probe saw each cycle. Scripts (runtime_fixtures.SCRIPTS), by cycle c:
always = 1000 + c; cycle = c; even = c on even cycles; never = nothing;
at3 = 103 in cycle 3 only; at3or4 = 100 + c in cycles 3 and 4; at2and8 = 100 + c in 2 and 8.
"""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from behgraph.compiler.schedule import PortType, Timeout
from behgraph.runtime.arbiters import timeout_cycles
from behgraph.runtime.executor import Executor
from behgraph.runtime.runner import run
from runtime_fixtures import (
    BOOL,
    CI,
    CO,
    FLOAT,
    SI,
    SO,
    ScheduleBuilder,
    make_registry,
)

PASSES = ["sense", "control"]
N = None  # "no message", to keep the expected rows readable


def arbitrated(
    kind: str,
    scripts: list[str],
    pass_: str,
    cycles: int = 10,
    *,
    timeout: tuple[float, str] | None = None,
    ptype: PortType = FLOAT,
    rate: float = 100.0,
) -> list[object]:
    """What the consumer of an arbiter over `scripts` (slot order) sees, cycle by cycle."""
    sources = [("test.script", {"script": script, "pass_": pass_}) for script in scripts]
    return probed(kind, sources, pass_, cycles, timeout=timeout, ptype=ptype, rate=rate)


def probed(
    kind: str,
    sources: list[tuple[str, dict[str, object]]],
    pass_: str,
    cycles: int,
    *,
    timeout: tuple[float, str] | None = None,
    ptype: PortType = FLOAT,
    rate: float = 100.0,
) -> list[object]:
    """Sources (impl, params; slot order) -> arbiter -> probe, run `cycles`; what the probe saw."""
    out_cls, in_cls = (SO, SI) if pass_ == "sense" else (CO, CI)
    b = ScheduleBuilder(base_rate_hz=rate)
    for k, (impl, params) in enumerate(sources):
        b.instance(f"src{k}", impl, {"out": (out_cls, ptype)}, params=params)
    data = "sensor" if pass_ == "sense" else "control"
    b.arbiter("arb", kind, data, len(sources), ptype=ptype, timeout=timeout)
    b.instance(
        "probe", "test.probe", {"inp": (in_cls, ptype)}, params={"pass_": pass_}, level="high"
    )
    step = b.sense if pass_ == "sense" else b.control
    for k in range(len(sources)):
        step(f"src{k}")
    for k in range(len(sources)):
        b.copy(f"src{k}.out", f"arb.in[{k}]")
    b.arbitrate("arb").copy("arb.out", "probe.inp")
    step("probe")
    executor = Executor(b.build(), registry=make_registry())
    run(executor, None, cycles)
    return executor.behaviours["probe"].seen


# ---- priority modules ---------------------------------------------------------------------


@pytest.mark.parametrize("pass_", PASSES)
def test_priority_first_slot_with_a_message_wins(pass_: str) -> None:
    seen = arbitrated("priority", ["even", "always"], pass_, 4)
    assert seen == [0.0, 1001.0, 2.0, 1003.0]


@pytest.mark.parametrize("pass_", PASSES)
def test_priority_later_slots_pass_only_when_all_earlier_are_silent(pass_: str) -> None:
    seen = arbitrated("priority", ["at3", "even", "always"], pass_, 6)
    assert seen == [0.0, 1001.0, 2.0, 103.0, 4.0, 1005.0]


@pytest.mark.parametrize("pass_", PASSES)
def test_priority_nothing_in_nothing_out(pass_: str) -> None:
    assert arbitrated("priority", ["never", "never"], pass_, 3) == [N, N, N]


@pytest.mark.parametrize("pass_", PASSES)
def test_priority_has_no_memory_between_cycles(pass_: str) -> None:
    assert arbitrated("priority", ["at3", "never"], pass_, 6) == [N, N, N, 103.0, N, N]


# ---- suppression --------------------------------------------------------------------------


@pytest.mark.parametrize("pass_", PASSES)
def test_suppression_without_timeout_replaces_only_in_the_message_cycle(pass_: str) -> None:
    seen = arbitrated("suppress", ["at3", "always"], pass_, 6)
    assert seen == [1000.0, 1001.0, 1002.0, 103.0, 1004.0, 1005.0]


@pytest.mark.parametrize("pass_", PASSES)
def test_suppression_holds_for_t_cycles_after_the_last_message(pass_: str) -> None:
    seen = arbitrated("suppress", ["at3", "always"], pass_, 8, timeout=(2, "cycles"))
    # message in cycle 3; subsumed blocked in 4 and 5 (c+1 .. c+T); passes again from 6
    assert seen == [1000.0, 1001.0, 1002.0, 103.0, N, N, 1006.0, 1007.0]


@pytest.mark.parametrize("pass_", PASSES)
def test_suppression_restarts_its_hold_on_every_message(pass_: str) -> None:
    seen = arbitrated("suppress", ["at3or4", "always"], pass_, 8, timeout=(2, "cycles"))
    assert seen == [1000.0, 1001.0, 1002.0, 103.0, 104.0, N, N, 1007.0]


@pytest.mark.parametrize("pass_", PASSES)
def test_suppression_holds_expire_independently(pass_: str) -> None:
    seen = arbitrated("suppress", ["at2and8", "cycle"], pass_, 12, timeout=(3, "cycles"))
    assert seen == [0.0, 1.0, 102.0, N, N, N, 6.0, 7.0, 108.0, N, N, N]


@pytest.mark.parametrize("pass_", PASSES)
def test_suppression_in_seconds_counts_base_cycles(pass_: str) -> None:
    # 0.02 s at 100 Hz = 2 cycles, as "for 2 cycles"
    assert arbitrated("suppress", ["at3", "always"], pass_, 8, timeout=(0.02, "s")) == (
        arbitrated("suppress", ["at3", "always"], pass_, 8, timeout=(2, "cycles"))
    )
    # at 50 Hz the same 0.02 s is one cycle
    seen = arbitrated("suppress", ["at3", "always"], pass_, 6, timeout=(0.02, "s"), rate=50.0)
    assert seen == [1000.0, 1001.0, 1002.0, 103.0, N, 1005.0]


@pytest.mark.parametrize("pass_", PASSES)
def test_suppression_with_both_inputs_silent_gives_nothing(pass_: str) -> None:
    assert arbitrated("suppress", ["never", "never"], pass_, 3, timeout=(1, "cycles")) == [N] * 3


@pytest.mark.parametrize("pass_", PASSES)
def test_suppression_passes_a_silent_subsumed_input_as_nothing(pass_: str) -> None:
    assert arbitrated("suppress", ["never", "even"], pass_, 4) == [0.0, N, 2.0, N]


# ---- inhibition ---------------------------------------------------------------------------


@pytest.mark.parametrize("pass_", PASSES)
def test_inhibition_blocks_the_subsumed_message_and_never_passes_its_own(pass_: str) -> None:
    seen = arbitrated("inhibit", ["at3", "always"], pass_, 6)
    assert seen == [1000.0, 1001.0, 1002.0, N, 1004.0, 1005.0]


@pytest.mark.parametrize("pass_", PASSES)
def test_inhibition_holds_for_t_cycles_after_the_last_message(pass_: str) -> None:
    seen = arbitrated("inhibit", ["at3or4", "always"], pass_, 9, timeout=(2, "cycles"))
    assert seen == [1000.0, 1001.0, 1002.0, N, N, N, N, 1007.0, 1008.0]


@pytest.mark.parametrize("pass_", PASSES)
def test_inhibition_in_seconds(pass_: str) -> None:
    # 0.025 s at 100 Hz: ceil(2.5) = 3 cycles of hold after the message's own cycle
    seen = arbitrated("inhibit", ["at3", "always"], pass_, 9, timeout=(0.025, "s"))
    assert seen == [1000.0, 1001.0, 1002.0, N, N, N, N, 1007.0, 1008.0]


@pytest.mark.parametrize("pass_", PASSES)
def test_any_message_inhibits_even_false(pass_: str) -> None:
    seen = arbitrated("inhibit", ["false_at3", "true"], pass_, 5, ptype=BOOL)
    assert seen == [True, True, True, N, True]


# ---- timeouts -----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("value", "unit", "rate", "cycles"),
    [
        (0, "cycles", 100.0, 0),
        (3, "cycles", 100.0, 3),
        (0.01, "s", 100.0, 1),  # exactly one period: float noise must not make it 2
        (0.03, "s", 100.0, 3),
        (0.015, "s", 100.0, 2),
        (0.001, "s", 100.0, 1),  # shorter than a cycle (the checker warns W302)
        (0.1, "s", 1000.0, 100),
    ],
)
def test_timeout_in_base_cycles(value: float, unit: str, rate: float, cycles: int) -> None:
    # the compiler's conversion (Timeout.at_rate), and the runtime takes its result as it is
    compiled = Timeout.at_rate(value, unit, rate)  # type: ignore[arg-type]
    assert compiled.cycles == cycles
    assert timeout_cycles(compiled) == cycles


def test_the_runtime_never_converts_seconds_itself() -> None:
    # the Schedule is the single truth: compiled cycles are used as they are (a rate change is
    # a compiler input, `--rate`), and seconds without compiled cycles are refused
    assert timeout_cycles(Timeout(value=0.02, unit="s", cycles=7)) == 7
    assert timeout_cycles(Timeout(value=4, unit="cycles")) == 4
    with pytest.raises(ValueError, match="compile the graph again"):
        timeout_cycles(Timeout(value=0.02, unit="s"))


# ---- properties: the executor against the rules written out directly -----------------------

SILENT = -1.0
messages = st.lists(st.sampled_from([SILENT, SILENT, 0.0, 1.0, 2.5]), min_size=1, max_size=14)


def played(kind: str, rows: list[list[float]], pass_: str, timeout: int = 0) -> list[object]:
    """Run sequences `rows` (one per slot) through an arbiter; what its consumer saw."""
    sources = [("test.sequence", {"values": row, "pass_": pass_}) for row in rows]
    cycles = max(len(r) for r in rows)
    return probed(kind, sources, pass_, cycles, timeout=(timeout, "cycles") if timeout else None)


def message(row: list[float], cycle: int) -> float | None:
    value = row[cycle] if cycle < len(row) else SILENT
    return None if value < 0 else value


def rule_priority(rows: list[list[float]], cycle: int) -> float | None:
    return next((m for m in (message(r, cycle) for r in rows) if m is not None), None)


def rule_hold(kind: str, rows: list[list[float]], cycles: int, timeout: int) -> list[object]:
    """docs/language.md, "Suppression and inhibition", steps 1-3, literally."""
    controlling, subsumed = rows
    hold, seen = 0, []
    for cycle in range(cycles):
        if message(controlling, cycle) is not None:
            seen.append(message(controlling, cycle) if kind == "suppress" else None)
            hold = timeout
        elif hold > 0:
            seen.append(None)
            hold -= 1
        else:
            seen.append(message(subsumed, cycle))
    return seen


@settings(max_examples=40, deadline=None)
@given(rows=st.lists(messages, min_size=1, max_size=4), pass_=st.sampled_from(PASSES))
def test_priority_matches_its_rule_for_any_messages(rows: list[list[float]], pass_: str) -> None:
    cycles = max(len(r) for r in rows)
    assert played("priority", rows, pass_) == [rule_priority(rows, c) for c in range(cycles)]


@settings(max_examples=60, deadline=None)
@given(
    controlling=messages,
    subsumed=messages,
    kind=st.sampled_from(["suppress", "inhibit"]),
    timeout=st.integers(0, 4),
    pass_=st.sampled_from(PASSES),
)
def test_suppression_and_inhibition_match_their_rules_for_any_messages(
    controlling: list[float], subsumed: list[float], kind: str, timeout: int, pass_: str
) -> None:
    rows = [controlling, subsumed]
    cycles = max(len(r) for r in rows)
    assert played(kind, rows, pass_, timeout) == rule_hold(kind, rows, cycles, timeout)
