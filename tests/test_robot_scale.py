"""Robots of other sizes than LAURON III (docs/controller.md, "Other robots"): the scaled-URDF
writer the measurements use, and a LAURON scaled x0.8 (legs with room for LAURON's stride, so
LAURON's gait lengths) walking in real dartpy physics with the graphs' LAURON figures."""

from __future__ import annotations

from pathlib import Path

from behgraph.robot.description import default_robot, load_robot
from behgraph.robot.scaled_urdf import scaled_urdf_text, write_scaled_urdf
from behgraph.runs.compile import compile_graph
from behgraph.runs.session import RunOptions, graph_overrides_of, run_session

ROOT = Path(__file__).parent.parent
LAURON_URDF = ROOT / "robots" / "lauron" / "lauron.urdf"


def test_a_scaled_urdf_scales_origins_and_shapes_and_nothing_else() -> None:
    text = '<origin xyz="0.1 -0.2 3" rpy="0.5 0 0"/><box size="1 2 4"/><mass value="2"/>'
    assert scaled_urdf_text(text, 0.5) == (
        '<origin xyz="0.05 -0.1 1.5" rpy="0.5 0 0"/><box size="0.5 1.0 2.0"/><mass value="2"/>'
    )
    assert scaled_urdf_text('<cylinder radius="0.02" length="0.1"/>', 2.0) == (
        '<cylinder radius="0.04" length="0.2"/>'
    )


def test_a_scaled_lauron_is_lauron_in_another_size(tmp_path: Path) -> None:
    lauron = default_robot()
    scaled = load_robot(write_scaled_urdf(LAURON_URDF, 0.8, tmp_path))
    assert abs(scaled.stance_height - 0.8 * lauron.stance_height) < 0.002
    assert abs(scaled.body_length - 0.8 * lauron.body_length) < 1e-9
    assert scaled.gait_scale == 1.0  # its feet have room for LAURON's stride (0.21 m of 0.23)


def test_a_lauron_scaled_by_0_8_walks_a_tripod_with_lauron_s_figures(tmp_path: Path) -> None:
    robot = write_scaled_urdf(LAURON_URDF, 0.8, tmp_path)
    options = RunOptions(robot=robot, seconds=6.0, snapshots=False)
    summary = run_session(
        compile_graph(ROOT / "graphs" / "lauron.beh", graph_overrides_of(options)), options
    ).summary
    # main e16fa7e, 20 s flat: 1.89 m, tripod 1.00, slip 6.6 mm, min margin 38 mm
    assert not summary["fell"]
    assert summary["tripod_fraction"] > 0.95
    assert summary["max_stance_slip_m"] < 0.012
    assert summary["min_stability_margin_m"] > 0.02
    assert summary["distance_m"] > 0.3
