"""Climbing a 20° ramp: the slope rising ahead of the downward ranger is no obstacle, so the
adaptation level levels and shifts the body but does not raise it (real dartpy, a few simulated
seconds; the whole climb, on both robot presets, is `beh experiment ramp`)."""

from __future__ import annotations

import numpy as np

import behgraph

OFFSET = "lower.adaptation.posture.offset"


START = 0.15  # the slope's foot (m): the front feet reach it in their first step


def test_on_a_20_degree_ramp_the_body_is_levelled_and_shifted_but_not_raised() -> None:
    run = behgraph.run(
        "graphs/lauron.beh",
        terrain="ramp",
        terrain_params={"angle_deg": 20.0, "start": START, "length": 1.0},
        seconds=9.0,
        probes=[OFFSET],
    )
    n = run.result.trace.count
    offset = np.array([np.asarray(o, dtype=float) for o in run.result.probes[OFFSET][:n]])
    assert not run.summary["fell"]
    # The whole trunk on the slope (its centre 0.2 m past the foot, as `beh experiment ramp`
    # counts a climb), levelled against the nose-up pitch and shifted forwards (uphill) ...
    climbing = run.result.trace.trunk[:n, 0] >= START + 0.2
    assert climbing.sum() > 100
    assert offset[climbing, 4].min() > 0.1
    assert offset[climbing, 0].min() > 0.05
    # ... but not raised as if the slope ahead were a box (before: 3-4 cm all the way up, the
    # body higher on legs already stretched downhill; the realistic preset's 20 deg climb fell)
    assert offset[climbing, 2].max() < 0.01
