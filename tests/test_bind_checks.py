"""Binding refuses a corrupted schedule with a BindError, never another exception."""

from __future__ import annotations

from pathlib import Path
from typing import Any, ClassVar

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from behgraph.compiler import compile_file
from behgraph.compiler.schedule import Schedule
from behgraph.runtime.behaviour import Behaviour, ExpectedPort, declare_ports
from behgraph.runtime.bind_checks import check_expected_ports
from behgraph.runtime.executor import BindError, Executor
from behgraph.runtime.registry import Registry
from behgraph.sim.plant import LauronPlant
from runtime_fixtures import (
    CI,
    CO,
    FLOAT,
    SI,
    SO,
    VEC3,
    AddOne,
    ScheduleBuilder,
    ScriptedPlant,
    make_registry,
)


def every_kind_of_step() -> dict[str, Any]:
    """A valid schedule with plant, sense, control, copy, delayed copy and arbitrate steps."""
    b = ScheduleBuilder()
    b.scripted_plant()
    b.instance("up", "test.sense_add_one", {"inp": (SI, FLOAT), "out": (SO, FLOAT)})
    b.script("a", "cycle")
    b.instance("b", "test.add_one", {"inp": (CI, FLOAT), "out": (CO, FLOAT)}, divisor=2)
    b.arbiter("prio", "priority", "control", 2)
    b.plant_read().copy("plant.position", "up.inp").sense("up")
    b.control("a").copy("a.out", "b.inp", delayed=True).control("b")
    b.copy("a.out", "prio.in[0]").copy("b.out", "prio.in[1]").arbitrate("prio")
    b.copy("prio.out", "plant.command").plant_write()
    return b.build().model_dump(by_alias=True)


VALID = every_kind_of_step()
ROOT = Path(__file__).parent.parent


def bind(data: dict[str, Any]) -> Executor:
    return Executor(Schedule.model_validate(data), ScriptedPlant(), registry=make_registry())


def index_fields(data: dict[str, Any]) -> list[tuple[list[Any], int, str]]:
    """Every index in the schedule as (path into the data, count of valid values, what)."""
    n_ports, n_inst, n_arb = len(data["ports"]), len(data["instances"]), len(data["arbiters"])
    fields: list[tuple[list[Any], int, str]] = []
    for k, step in enumerate(data["steps"]):
        for key, count in (("instance", n_inst), ("arbiter", n_arb)):
            if key in step:
                fields.append((["steps", k, key], count, key))
        for key in ("src", "dst"):
            if key in step:
                fields.append((["steps", k, key], n_ports, "port"))
    for k in range(n_arb):
        fields += [(["arbiters", k, "inputs", j], n_ports, "port") for j in range(2)]
        fields.append((["arbiters", k, "output"], n_ports, "port"))
    for k, inst in enumerate(data["instances"]):
        fields += [(["instances", k, "ports", name], n_ports, "port") for name in inst["ports"]]
    fields += [(["ports", k, "id"], n_ports, "port id") for k in range(n_ports)]
    return fields


FIELDS = index_fields(VALID)


def corrupted(path: list[Any], value: object) -> dict[str, Any]:
    data = Schedule.model_validate(VALID).model_dump(by_alias=True)  # a deep copy
    target = data
    for key in path[:-1]:
        target = target[key]
    target[path[-1]] = value
    return data


def test_the_uncorrupted_schedule_binds_and_runs() -> None:
    executor = bind(VALID)
    for _ in range(4):
        executor.cycle()
        executor.clock.advance()


@settings(max_examples=150, deadline=None)
@given(field=st.sampled_from(FIELDS), offset=st.integers(0, 10_000), negative=st.booleans())
def test_an_out_of_range_index_is_a_bind_error(
    field: tuple[list[Any], int, str], offset: int, negative: bool
) -> None:
    path, count, _ = field
    value = -1 - offset if negative else count + offset
    with pytest.raises(BindError):
        bind(corrupted(path, value))


@settings(max_examples=150, deadline=None)
@given(field=st.sampled_from(FIELDS), value=st.integers(-3, 20))
def test_any_index_binds_or_is_a_bind_error(field: tuple[list[Any], int, str], value: int) -> None:
    path, _, _ = field
    try:
        executor = bind(corrupted(path, value))
    except BindError:
        return
    executor.cycle()  # it bound, so it must run a cycle (or raise a BehaviourFault)


@pytest.mark.parametrize(
    ("path", "value", "message"),
    [
        (["steps", 2, "instance"], 9999, r"steps\[2\] \(sense\): instance 9999 is out of range"),
        (["steps", 0, "instance"], 1, r"steps\[0\] \(plant_read\): instance 1 \(up\) is not"),
        (["steps", 2, "instance"], 0, r"steps\[2\] \(sense\): instance 0 is the plant"),
        (["steps", 3, "divisor"], 0, r"steps\[3\] \(control\): divisor 0"),
        (["instances", 3, "divisor"], -2, r"instance b: divisor -2"),
        (["arbiters", 0, "inputs"], [], r"arbiter prio has no inputs"),
        (["arbiters", 0, "output"], -1, r"arbiter prio: port id -1 is out of range"),
        (["instances", 1, "path"], "plant", r"instance path plant appears twice"),
    ],
)
def test_bind_errors_name_the_bad_entry(path: list[Any], value: object, message: str) -> None:
    with pytest.raises(BindError, match=message):
        bind(corrupted(path, value))


def test_the_hand_edited_qa_schedule_gives_a_bind_error() -> None:
    data = corrupted(["steps", 2, "instance"], 9999)
    with pytest.raises(BindError, match="instance 9999 is out of range"):
        bind(data)


# ---- declared ports -------------------------------------------------------------------------


class Declared(AddOne):
    expected_ports: ClassVar[dict[str, ExpectedPort]] = {
        "inp": ExpectedPort("control_in", "float"),
        "out": ExpectedPort("control_out", "float"),
        "gain": ExpectedPort("control_in", "float", required=False),
    }


class Undeclared(Behaviour):
    pass


def declared(ports: dict[str, Any], impl: str = "test.declared") -> Executor:
    b = ScheduleBuilder()
    b.instance("x", impl, ports)
    registry = Registry({"test.declared": Declared, "test.free": Undeclared}, use_catalogs=False)
    return Executor(b.build(), registry=registry)


def test_declared_ports_that_match_bind_and_optional_ones_may_be_left_out() -> None:
    executor = declared({"inp": (CI, FLOAT), "out": (CO, FLOAT)})
    assert executor.behaviours["x"].o.out is executor.port("x.out")


def test_missing_extra_and_mistyped_ports_are_listed_in_one_bind_error() -> None:
    with pytest.raises(BindError) as error:
        declared({"inp": (SI, FLOAT), "extra[0]": (CO, FLOAT), "extra[1]": (CO, FLOAT)})
    message = str(error.value)
    assert "x (test.declared): its ports do not match the implementation" in message
    assert "inp is sensor in inp: float, the implementation expects control in inp" in message
    assert "missing control out out: float" in message
    assert "not declared by the implementation: extra (control out extra[2]: float)" in message
    assert "gain" not in message


@pytest.mark.parametrize(
    ("ports", "problem"),
    [
        ({"inp": (CI, FLOAT)}, "missing control out out: float"),
        (
            {"inp": (CI, FLOAT), "out": (CO, FLOAT), "more": (SO, FLOAT)},
            "not declared by the implementation: more (sensor out more: float)",
        ),
        (
            {"inp": (SI, FLOAT), "out": (CO, FLOAT)},
            "inp is sensor in inp: float, the implementation expects control in inp: float",
        ),
        (
            {"inp": (CI, FLOAT), "out": (CI, FLOAT)},
            "out is control in out: float, the implementation expects control out out: float",
        ),
        (
            {"inp": (CI, VEC3), "out": (CO, FLOAT)},
            "inp is control in inp: vec3, the implementation expects control in inp: float",
        ),
        (
            {"inp[0]": (CI, FLOAT), "inp[1]": (CI, FLOAT), "out": (CO, FLOAT)},
            "inp is control in inp[2]: float, the implementation expects control in inp: float",
        ),
    ],
    ids=["missing", "extra", "class", "direction", "type", "array-length"],
)
def test_each_kind_of_port_mismatch_is_a_bind_error(ports: dict[str, Any], problem: str) -> None:
    with pytest.raises(BindError) as error:
        declared(ports)
    assert str(error.value).endswith(problem)


def test_a_generic_declaration_takes_either_class_and_any_type() -> None:
    relay = Registry(use_catalogs=True).resolve("builtin.relay")
    assert relay.expected_ports == declare_ports("any in inp: any", "any out out: any")
    b = ScheduleBuilder()
    b.instance("r", "builtin.relay", {"inp": (SI, VEC3), "out": (SO, VEC3)})
    b.instance("q", "builtin.relay", {"inp": (CI, FLOAT), "out": (CO, FLOAT)})
    executor = Executor(b.build(), registry=Registry(use_catalogs=True))
    assert set(executor.behaviours) == {"r", "q"}
    b = ScheduleBuilder()
    b.instance("r", "builtin.relay", {"inp": (SO, FLOAT), "out": (SO, FLOAT)})
    with pytest.raises(BindError, match="the implementation expects in inp: any"):
        Executor(b.build(), registry=Registry(use_catalogs=True))


def test_declare_ports_reads_beh_style_declarations() -> None:
    assert declare_ports("sensor out foot_force[6]: vec3", "control in aep?: float[2]") == {
        "foot_force": ExpectedPort("sensor_out", "vec3", count=6),
        "aep": ExpectedPort("control_in", "float[2]", required=False),
    }
    with pytest.raises(ValueError, match=r"expected `sensor\|control\|any"):
        declare_ports("sensor inside x: float")
    with pytest.raises(ValueError, match="declared twice"):
        declare_ports("sensor in x: float", "control in x: float")


SHIPPED = sorted(
    str(path.relative_to(ROOT))
    for path in [*ROOT.glob("graphs/*.beh"), *ROOT.glob("examples/*.beh")]
)


def test_every_catalog_implementation_declares_its_ports() -> None:
    registry = Registry(use_catalogs=True)
    undeclared = sorted(n for n in registry.names() if registry.resolve(n).expected_ports is None)
    assert undeclared == []


@pytest.mark.parametrize("source", SHIPPED)
def test_every_shipped_graph_matches_its_implementations(source: str) -> None:
    result = compile_file(str(ROOT / source))
    if result.schedule is None:  # a graph that is only a part (e.g. graphs/plant.beh)
        assert all(d.code == "E120" for d in result.diagnostics if d.severity == "error")
        return
    registry = Registry(use_catalogs=True)
    schedule = result.schedule
    for inst in schedule.instances:
        cls = LauronPlant if inst.is_plant else registry.resolve(inst.impl)
        check_expected_ports(inst, schedule, cls.expected_ports)


def test_an_implementation_without_a_declaration_is_not_checked() -> None:
    executor = declared({"whatever": (CO, FLOAT)}, impl="test.free")
    assert executor.behaviours["x"].o.whatever is executor.port("x.whatever")
