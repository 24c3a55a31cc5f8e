"""`beh graph --replay`: the player's data from a real LAURON recording (`recording.arrows`,
runtime/recording.py), and the page itself in a real headless Chromium (Selenium with Debian's
chromium + chromium-driver; .ci/run installs them).

Fig. 5 per leg k: the priority module `lower.body.target[k]` (contact > balance), then the
suppressors `lower.body.standing.legs.kin[k].foot_target:suppress1` (the walk level's step
target suppresses it) and `:suppress2` (step-higher's raised target). A stepping leg shows as
its suppress1 node won by the suppressor.

The browser tests are skipped, naming what is missing, where Chromium, its driver or the
selenium package are not installed.
"""

from __future__ import annotations

import importlib.util
import json
import os
import re
import shutil
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from click.testing import CliRunner

from behgraph.authoring.replay_frames import HELD, changes, compact, replay_frames
from behgraph.cli import main
from behgraph.cli.recorded_run import RecordedRun
from behgraph.compiler.pipeline import compile_file
from behgraph.compiler.schedule import Arbiter, Port, Schedule
from behgraph.runtime.recorder import port_header
from behgraph.runtime.recording import (
    RECORDING_NAME,
    RECORDING_VERSION,
    Column,
    Header,
    Recording,
    load_recording,
    winner_column,
)

ROOT = Path(__file__).resolve().parents[1]
LEGS = 6


def _step_suppressor(leg: int) -> str:
    return f"lower.body.standing.legs.kin[{leg}].foot_target:suppress1"


def _step_target(leg: int) -> str:
    return f"lower.walk.step[{leg}].target"


def _beh(*args: str) -> Any:
    cwd = Path.cwd()
    os.chdir(ROOT)
    try:
        return CliRunner().invoke(main, list(args))
    finally:
        os.chdir(cwd)


@pytest.fixture(scope="module")
def recording_path(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """1.5 s of LAURON walking on flat ground, recorded (legs step in it)."""
    out = tmp_path_factory.mktemp("walk")
    result = _beh(
        "run", "graphs/lauron.beh", "--seconds", "1.5", "--record", "--no-animation",
        "--out", str(out),
    )  # fmt: skip
    assert result.exit_code == 0, result.output
    return out / RECORDING_NAME


@pytest.fixture(scope="module")
def recording(recording_path: Path) -> Recording:
    return load_recording(recording_path)


def _schedule(recording: Recording) -> Schedule:
    schedule = recording.schedule()
    assert schedule is not None
    return schedule


def _stepping_cycle(recording: Recording, leg: int) -> int:
    """A cycle where the leg's step behaviour commands its foot (the step target, the
    suppressor of the leg's foot target, holds a message), read from the recording."""
    present = recording.present(_step_target(leg))
    assert present.any(), f"leg {leg} never steps in the recording"
    return int(np.flatnonzero(present)[len(np.flatnonzero(present)) // 2])


def test_changes_keep_only_the_cycles_where_a_value_changes() -> None:
    assert changes(["a", "a", None, None, "a"]) == [[0, "a"], [2, None], [4, "a"]]
    assert changes([]) == []
    assert compact(np.array([0.123456, 2.0])) == [0.1235, 2.0]
    assert compact(np.bool_(True)) is True and compact(None) is None


def test_winners_are_the_inputs_whose_message_the_output_carries(recording: Recording) -> None:
    """A priority slot or a suppressor / subsumed input that won: the output carries its
    message; an inhibitor that won, a hold, or none: the output carries nothing."""
    schedule = _schedule(recording)
    view = RecordedRun(recording, schedule)
    kinds = set()
    for arbiter in schedule.arbiters:
        won = view.winner(arbiter.path)
        assert won is not None and len(won) == recording.cycles
        output = recording.messages(schedule.ports[arbiter.output].path)
        inputs = {schedule.ports[i].name: schedule.ports[i].path for i in arbiter.inputs}
        controlling = schedule.ports[arbiter.inputs[0]].name
        for cycle, name in enumerate(won):
            if name is None or name == HELD or (arbiter.kind == "inhibit" and name == controlling):
                assert output[cycle] is None, (arbiter.path, cycle, name)
            else:
                carried = recording.messages(inputs[name])[cycle]
                assert np.array_equal(np.asarray(output[cycle]), np.asarray(carried))
                kinds.add((arbiter.kind, name))
    assert {("priority", "contact"), ("suppress", "suppressor"), ("suppress", "subsumed")} <= kinds
    assert view.winner("no.such.arbiter") is None and view.port("no.such.port") is None


def test_a_stepping_leg_is_its_step_suppressor_winning(recording: Recording) -> None:
    view = RecordedRun(recording, _schedule(recording))
    for leg in range(LEGS):
        won = view.winner(_step_suppressor(leg))
        assert won is not None
        stepping = recording.present(_step_target(leg))
        assert [name == "suppressor" for name in won] == stepping.tolist()


def test_frames_hold_every_recorded_port_and_replay_its_values(recording: Recording) -> None:
    schedule = _schedule(recording)
    frames = replay_frames(schedule, RecordedRun(recording, schedule))
    assert frames["cycles"] == recording.cycles and len(frames["ports"]) == len(schedule.ports)
    angles = frames["ports"]["plant.joint_angles[0]"]
    cycle = recording.cycles - 1
    last = next(value for start, value in reversed(angles) if start <= cycle)
    assert np.allclose(last, recording.values("plant.joint_angles[0]")[cycle], rtol=1e-3)
    assert set(frames["winners"]) == {arbiter.path for arbiter in schedule.arbiters}
    assert {_step_suppressor(leg) for leg in range(LEGS)} <= set(frames["winners"])
    json.dumps(frames)  # the page embeds it as JSON


def test_replay_needs_an_html_output_and_a_readable_recording(tmp_path: Path) -> None:
    result = _beh(
        "graph", "graphs/lauron.beh", "--replay", "x.arrows", "-o", str(tmp_path / "g.svg")
    )
    assert result.exit_code == 2 and "HTML" in result.stderr
    junk = tmp_path / "junk.arrows"
    junk.write_bytes(b"not an arrow stream")
    result = _beh(
        "graph", "graphs/lauron.beh", "--replay", str(junk), "-o", str(tmp_path / "g.html")
    )
    assert result.exit_code == 2 and "junk.arrows" in result.stderr
    assert "Traceback" not in result.output


def test_a_recording_of_another_graph_is_drawn_with_a_warning(
    recording_path: Path, tmp_path: Path
) -> None:
    page = tmp_path / "other.html"
    result = _beh(
        "graph", "examples/suppression.beh", "--replay", str(recording_path), "-o", str(page)
    )
    assert result.exit_code == 0, result.output
    assert "are not in the recording" in result.stderr and page.stat().st_size > 1000


# --- in a real browser -----------------------------------------------------------------------

CHROMIUM = next(
    (p for p in map(shutil.which, ("chromium", "chromium-browser", "google-chrome")) if p), None
)
DRIVER = shutil.which("chromedriver")


def _missing() -> str:
    missing = []
    if importlib.util.find_spec("selenium") is None:
        missing.append("the selenium package (pip install -e '.[dev]')")
    if CHROMIUM is None:
        missing.append("Chromium (apt-get install chromium)")
    if DRIVER is None:
        missing.append("chromedriver (apt-get install chromium-driver)")
    return ", ".join(missing)


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    missing = _missing()
    if missing:
        pytest.skip(f"browser test needs {missing}")
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = str(CHROMIUM)
    for argument in ("--headless=new", "--no-sandbox", "--disable-gpu", "--window-size=1600,1100"):
        options.add_argument(argument)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(options=options, service=Service(str(DRIVER)))
    try:
        yield driver
    finally:
        driver.quit()


def _open(browser: Any, page: Path, screenshot: Path) -> list[dict[str, Any]]:
    """Load the page; its console's errors."""
    browser.get(page.as_uri())
    browser.save_screenshot(str(screenshot))
    return [e for e in browser.get_log("browser") if e["level"] == "SEVERE"]


def _slide_to(browser: Any, cycle: int) -> None:
    """Move the slider as a user does: set its value and fire its input event."""
    browser.execute_script(
        "const s = document.getElementById('cycle'); s.value = arguments[0];"
        "s.dispatchEvent(new Event('input'));",
        str(cycle),
    )


def _won(browser: Any, node_id: str, slot: int) -> str | None:
    """The elements (comma-separated) whose arbiter the slot won this cycle; None: not lit."""
    return browser.execute_script(
        "const g = document.querySelector('#' + arguments[0] + ' g.slot[data-slot=\"'"
        " + arguments[1] + '\"]'); return g && g.classList.contains('won') ? g.dataset.won : null;",
        node_id,
        str(slot),
    )


def _winners(browser: Any, node_id: str) -> list[str]:
    """Each element's winner of an S / I node this cycle, as the page states it."""
    text = browser.execute_script(
        "return document.getElementById(arguments[0]).dataset.winners;", node_id
    )
    return str(text).split(",")


def _node_id(page: Path, label: str) -> str:
    data = json.loads(re.search(r'id="behgraph-data">(.*?)</script>', page.read_text(), re.S)[1])
    return next(node for node, info in data["nodes"].items() if info["label"] == label)


def test_the_player_shows_a_stepping_leg_as_its_step_suppressor_winning(
    browser: Any, recording_path: Path, recording: Recording, tmp_path: Path
) -> None:
    from selenium.webdriver.common.action_chains import ActionChains

    page = tmp_path / "g.html"
    result = _beh("graph", "graphs/lauron.beh", "--replay", str(recording_path), "-o", str(page))
    assert result.exit_code == 0, result.output
    assert _open(browser, page, tmp_path / "loaded.png") == []
    suppressor = _node_id(page, "lower.body.standing.legs.kin[6].foot_target:suppress1")
    priority = _node_id(page, "lower.body.target[6]")
    for leg in (0, 1):
        cycle = _stepping_cycle(recording, leg)
        _slide_to(browser, cycle)
        assert browser.find_element("css selector", "#player .clock").text.startswith(
            f"cycle {cycle} "
        )
        won = _won(browser, suppressor, 1)  # slot 1: the suppressor, the step's target
        assert won is not None and str(leg) in won.split(","), (cycle, won)
        assert _winners(browser, suppressor)[leg] == "suppressor"
        node = browser.find_element("id", suppressor)
        assert "won" in node.get_attribute("class").split()
        assert f"suppressor {won}" in node.find_element("css selector", "text.winner").text
        assert _won(browser, priority, 1) or _won(browser, priority, 2)  # contact / balance
        ActionChains(browser).move_to_element(
            node.find_element("css selector", "circle.frame")
        ).perform()  # hovering the S lists who won each leg's suppressor in this cycle
        assert (
            f"{_step_suppressor(leg)} won by suppressor" in browser.find_element("id", "panel").text
        )
        browser.save_screenshot(str(tmp_path / f"leg{leg}-steps-cycle{cycle}.png"))
    step = browser.find_element(
        "css selector", f"#{_node_id(page, 'lower.walk.step[6]')} rect.frame"
    )
    ActionChains(browser).move_to_element(step).perform()
    panel = browser.find_element("id", "panel").text  # in leg 1's step; leg 0 stepped before
    target = recording.present(_step_target(0))[: cycle + 1]
    assert not target[-1] and target.any()
    latest = int(np.flatnonzero(target)[-1])
    assert re.search(r"step\[1\]\.target = \[", panel)
    assert re.search(rf"step\[0\]\.target = no message \(latest \[.*\] in cycle {latest}\)", panel)
    idle = next(c for c in range(recording.cycles) if c > 0 and not any(
        recording.present(_step_target(k))[c] for k in range(LEGS)))  # fmt: skip
    _slide_to(browser, idle)
    assert _won(browser, suppressor, 1) is None  # no leg steps: the suppressor slot is not lit
    assert "won" not in browser.find_element("id", suppressor).get_attribute("class").split()
    assert set(_winners(browser, suppressor)) <= {"subsumed", "none"}
    carried = browser.execute_script("return document.querySelectorAll('g.edge.carried').length")
    assert 0 < carried <= len(browser.find_elements("css selector", "g.edge"))
    assert [e for e in browser.get_log("browser") if e["level"] == "SEVERE"] == []


def test_the_expanded_player_lights_the_step_suppressor_of_that_leg(
    browser: Any, recording_path: Path, recording: Recording, tmp_path: Path
) -> None:
    page = tmp_path / "expanded.html"
    result = _beh(
        "graph", "graphs/lauron.beh", "--expand", "--replay", str(recording_path), "-o", str(page)
    )
    assert result.exit_code == 0, result.output
    assert _open(browser, page, tmp_path / "expanded.png") == []
    cycle = _stepping_cycle(recording, 2)
    _slide_to(browser, cycle)
    node = _node_id(page, _step_suppressor(2))
    assert _won(browser, node, 1) == "0"
    assert _won(browser, node, 2) is None
    assert _winners(browser, node) == ["suppressor"]
    assert browser.find_element("css selector", f"#{node} text.winner").text == "suppressor"
    browser.save_screenshot(str(tmp_path / f"expanded-cycle{cycle}.png"))


def test_the_page_without_graphviz_loads_cleanly(
    browser: Any, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("PATH", str(tmp_path))  # no `dot` on this PATH
    page = tmp_path / "g.html"
    result = _beh("graph", "graphs/lauron.beh", "-o", str(page))
    assert result.exit_code == 0, result.output
    monkeypatch.undo()
    assert _open(browser, page, tmp_path / "static.png") == []
    data = json.loads(re.search(r'id="behgraph-data">(.*?)</script>', page.read_text(), re.S)[1])
    nodes = browser.find_elements("css selector", "g.node")
    assert len(nodes) == len(data["nodes"]) > 10
    assert browser.find_element("id", "player").get_attribute("hidden")


def _synthetic(path: Path, ports: list[Port], arbiter: Arbiter, won: list[int | None]) -> Recording:
    """A loaded Recording built in memory: the given ports' presence, the recorded winners."""
    header = Header.model_validate_json(json.dumps({
        "format": "behgraph-recording", "version": RECORDING_VERSION, "source": None,
        "base_rate_hz": 100.0, "dt": 0.01, "plant": None, "meta": {},
        "ports": [port_header(p) for p in ports],
        "arbiters": [{"path": arbiter.path, "kind": arbiter.kind,
                      "inputs": [p.name for p in ports[:2]]}],
        "columns": [], "sources": {},
    }))  # fmt: skip
    n = len(won)
    columns = {"cycle": Column(np.arange(n), np.ones(n, bool)),
               "t": Column(np.arange(n) / 100, np.ones(n, bool))}  # fmt: skip
    for port, flags in zip(ports, PRESENT, strict=True):
        columns[port.path] = Column(np.zeros((n, 3)), np.array(flags))
    columns[winner_column(arbiter.path)] = Column(
        np.array([w or 0 for w in won], np.int8), np.array([w is not None for w in won])
    )
    return Recording(path, header, None, columns, None, None)


# suppressor, subsumed, output: present per cycle
PRESENT = [
    [True, False, False, False, False],
    [True, True, True, True, False],
    [True, False, False, True, False],
]


def test_suppressor_winners_read_the_hold_off_the_recorded_winner(tmp_path: Path) -> None:
    """Controlling input present: it won; recorded as won by the controlling input while it
    is absent: held by the timeout; subsumed passed: subsumed; nothing: none."""
    cwd = Path.cwd()
    os.chdir(ROOT)
    try:
        schedule = compile_file("examples/suppression.beh").schedule
    finally:
        os.chdir(cwd)
    assert schedule is not None
    arbiter = schedule.arbiters[0]
    assert arbiter.kind == "suppress"
    ports = [schedule.ports[i] for i in (*arbiter.inputs, arbiter.output)]
    recording = _synthetic(tmp_path / "synthetic.arrows", ports, arbiter, [0, 0, 0, 1, None])
    won = RecordedRun(recording, schedule).winner(arbiter.path)
    assert won == ["suppressor", "held", "held", "subsumed", None]
