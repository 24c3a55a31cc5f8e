"""`beh graph --replay`: the player's data from a real LAURON recording, and the page itself in a
real headless Chromium (Selenium with Debian's chromium + chromium-driver; .ci/run installs them).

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

from behgraph.authoring.replay_frames import changes, compact, replay_frames
from behgraph.cli import main
from behgraph.cli.recorded_run import NpzRunRecording
from behgraph.compiler.pipeline import compile_file
from behgraph.runtime.recorder import Recording, load_recording, port_header

ROOT = Path(__file__).resolve().parents[1]
LEGS = 6


def _beh(*args: str) -> Any:
    cwd = Path.cwd()
    os.chdir(ROOT)
    try:
        return CliRunner().invoke(main, list(args))
    finally:
        os.chdir(cwd)


@pytest.fixture(scope="module")
def recording_path(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """1.5 s of LAURON walking on flat ground, recorded (every leg steps at least once)."""
    out = tmp_path_factory.mktemp("walk")
    result = _beh(
        "run", "graphs/lauron.beh", "--seconds", "1.5", "--record", "--no-animation",
        "--out", str(out),
    )  # fmt: skip
    assert result.exit_code == 0, result.output
    return out / "ports.npz"


@pytest.fixture(scope="module")
def recording(recording_path: Path) -> Recording:
    return load_recording(recording_path)


def _stepping_cycle(recording: Recording, leg: int) -> int:
    """A cycle where the leg's step behaviour commands its foot (its priority slot 1 holds a
    message), read from the recording."""
    present = recording.present(f"foot_target[{leg}].step")
    assert present.any(), f"leg {leg} never steps in the recording"
    return int(np.flatnonzero(present)[len(np.flatnonzero(present)) // 2])


def test_changes_keep_only_the_cycles_where_a_value_changes() -> None:
    assert changes(["a", "a", None, None, "a"]) == [[0, "a"], [2, None], [4, "a"]]
    assert changes([]) == []
    assert compact(np.array([0.123456, 2.0])) == [0.1235, 2.0]
    assert compact(np.bool_(True)) is True and compact(None) is None


def test_winners_are_the_slots_whose_message_the_output_carries(recording: Recording) -> None:
    schedule = recording.schedule()
    assert schedule is not None
    view = NpzRunRecording(recording, schedule)
    for arbiter in schedule.arbiters:
        won = view.winner(arbiter.path)
        assert won is not None and len(won) == recording.cycles
        output = recording.messages(schedule.ports[arbiter.output].path)
        slots = {schedule.ports[i].name: schedule.ports[i].path for i in arbiter.inputs}
        for cycle, name in enumerate(won):
            if name is None:
                assert output[cycle] is None
            else:
                carried = recording.messages(slots[name])[cycle]
                assert np.array_equal(np.asarray(output[cycle]), np.asarray(carried))
    assert view.winner("no.such.arbiter") is None and view.port("no.such.port") is None


def test_frames_hold_every_recorded_port_and_replay_its_values(recording: Recording) -> None:
    schedule = recording.schedule()
    assert schedule is not None
    frames = replay_frames(schedule, NpzRunRecording(recording, schedule))
    assert frames["cycles"] == recording.cycles and len(frames["ports"]) == len(schedule.ports)
    angles = frames["ports"]["plant.joint_angles[0]"]
    cycle = recording.cycles - 1
    last = next(value for start, value in reversed(angles) if start <= cycle)
    assert np.allclose(last, recording.values("plant.joint_angles[0]")[cycle], rtol=1e-3)
    assert len(frames["winners"]) == LEGS
    json.dumps(frames)  # the page embeds it as JSON


def test_replay_needs_an_html_output_and_a_readable_recording(tmp_path: Path) -> None:
    result = _beh("graph", "graphs/lauron.beh", "--replay", "x.npz", "-o", str(tmp_path / "g.svg"))
    assert result.exit_code == 2 and "HTML" in result.stderr
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"not a zip")
    result = _beh(
        "graph", "graphs/lauron.beh", "--replay", str(junk), "-o", str(tmp_path / "g.html")
    )
    assert result.exit_code == 2 and "junk.npz" in result.stderr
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
    return browser.execute_script(
        "const g = document.querySelector('#' + arguments[0] + ' g.slot[data-slot=\"'"
        " + arguments[1] + '\"]'); return g && g.classList.contains('won') ? g.dataset.won : null;",
        node_id,
        str(slot),
    )


def _node_id(page: Path, label: str) -> str:
    data = json.loads(re.search(r'id="behgraph-data">(.*?)</script>', page.read_text(), re.S)[1])
    return next(node for node, info in data["nodes"].items() if info["label"] == label)


def test_the_player_shows_a_stepping_leg_winning_its_priority_module(
    browser: Any, recording_path: Path, recording: Recording, tmp_path: Path
) -> None:
    from selenium.webdriver.common.action_chains import ActionChains

    page = tmp_path / "g.html"
    result = _beh("graph", "graphs/lauron.beh", "--replay", str(recording_path), "-o", str(page))
    assert result.exit_code == 0, result.output
    assert _open(browser, page, tmp_path / "loaded.png") == []
    priority = _node_id(page, "foot_target[6]")
    for leg in (0, 1):
        cycle = _stepping_cycle(recording, leg)
        _slide_to(browser, cycle)
        assert browser.find_element("css selector", "#player .clock").text.startswith(
            f"cycle {cycle} "
        )
        won = _won(browser, priority, 1)
        assert won is not None and str(leg) in won.split(","), (cycle, won)
        ActionChains(browser).move_to_element(
            browser.find_element("css selector", f"#{priority} rect.frame")
        ).perform()  # hovering the module lists who won each element in this cycle
        assert f"foot_target[{leg}] won by step" in browser.find_element("id", "panel").text
        browser.save_screenshot(str(tmp_path / f"leg{leg}-steps-cycle{cycle}.png"))
    step = browser.find_element("css selector", f"#{_node_id(page, 'step[6]')} rect.frame")
    ActionChains(browser).move_to_element(step).perform()
    panel = browser.find_element("id", "panel").text  # in leg 1's step; leg 0 stepped before
    target = recording.present("step[0].target")[: cycle + 1]
    assert not target[-1] and target.any()
    latest = int(np.flatnonzero(target)[-1])
    assert re.search(r"step\[1\]\.target = \[", panel)
    assert re.search(rf"step\[0\]\.target = no message \(latest \[.*\] in cycle {latest}\)", panel)
    idle = next(c for c in range(recording.cycles) if not any(
        recording.present(f"foot_target[{k}].step")[c] for k in range(LEGS)))  # fmt: skip
    _slide_to(browser, idle)
    assert _won(browser, priority, 1) is None  # no leg steps: slot 1 is not lit
    carried = browser.execute_script("return document.querySelectorAll('g.edge.carried').length")
    assert 0 < carried <= len(browser.find_elements("css selector", "g.edge"))
    assert [e for e in browser.get_log("browser") if e["level"] == "SEVERE"] == []


def test_the_expanded_player_lights_the_step_slot_of_that_legs_module(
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
    assert _won(browser, _node_id(page, "foot_target[2]"), 1) == "0"
    assert _won(browser, _node_id(page, "foot_target[2]"), 2) is None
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
    nodes = browser.find_elements("css selector", "g.node")
    assert len(nodes) == 12 and browser.find_element("id", "player").get_attribute("hidden")


def test_suppressor_winners_read_the_hold_off_the_recorded_output(tmp_path: Path) -> None:
    """Controlling input present: it won; absent, output present: the subsumed input won;
    subsumed input present but not passed on: held by the timeout; nothing: none."""
    cwd = Path.cwd()
    os.chdir(ROOT)
    try:
        schedule = compile_file("examples/suppression.beh").schedule
    finally:
        os.chdir(cwd)
    assert schedule is not None
    arbiter = schedule.arbiters[0]
    assert arbiter.kind == "suppress"
    suppressor, subsumed = (schedule.ports[i] for i in arbiter.inputs)
    output = schedule.ports[arbiter.output]
    present = {
        suppressor.path: [True, False, False, False, False],
        subsumed.path: [True, True, True, True, False],
        output.path: [True, False, False, True, False],
    }
    recording = Recording(
        tmp_path / "synthetic.npz",
        {"ports": [port_header(p) for p in (suppressor, subsumed, output)]},
        np.arange(5),
        np.arange(5) / 100,
        {path: np.zeros((5, 3)) for path in present},
        {path: np.array(flags) for path, flags in present.items()},
    )
    won = NpzRunRecording(recording, schedule).winner(arbiter.path)
    assert won == ["suppressor", "held", "held", "subsumed", None]
