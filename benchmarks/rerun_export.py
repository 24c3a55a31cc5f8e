"""What a Rerun export costs: a recorded LAURON run of `--seconds` written as an `.rrd`.

Records one run (the `beh run --record` pipeline, not timed), then writes it `--repeats` times
with behgraph.viewers.rerun_log, reporting the median wall time of each stage: loading the
recording (`load_recording`), converting and writing the `.rrd` (`save_rrd`), and the two
together as `beh view` does; with the sizes of both files and the recording's shape.

    .venv/bin/python benchmarks/rerun_export.py [--seconds 10] [--repeats 5]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from behgraph.runs.compile import compile_graph
from behgraph.runs.session import RunOptions, graph_overrides_of, run_session
from behgraph.runtime.recording import load_recording
from behgraph.viewers.rerun_log import save_rrd

GRAPH = Path(__file__).resolve().parents[1] / "graphs" / "lauron.beh"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=10.0)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as scratch:
        log, rrd = Path(scratch) / "recording.arrows", Path(scratch) / "run.rrd"
        options = RunOptions(seconds=args.seconds, record=log)
        run_session(compile_graph(str(GRAPH), graph_overrides_of(options)), options)
        loads, saves = [], []
        for _ in range(args.repeats):
            started = time.perf_counter()
            recording = load_recording(log)
            loaded = time.perf_counter()
            save_rrd(recording, rrd)
            loads.append(loaded - started)
            saves.append(time.perf_counter() - loaded)
        totals = [a + b for a, b in zip(loads, saves, strict=True)]
        print(
            f"{recording.cycles} cycles, {len(recording.ports)} ports, "
            f"{len(recording.header_model.arbiters)} arbiters; recording "
            f"{log.stat().st_size / 1e6:.1f} MB, rrd {rrd.stat().st_size / 1e6:.1f} MB"
        )
        print(f"load_recording  median {statistics.median(loads):.3f} s")
        print(f"save_rrd        median {statistics.median(saves):.3f} s")
        print(f"both (beh view) median {statistics.median(totals):.3f} s  ({args.repeats} repeats)")


if __name__ == "__main__":
    main()
