"""Cost of the authoring tools: `beh graph` on the LAURON controller, `beh fmt` against the parse.

    .venv/bin/python benchmarks/authoring.py                 # lauron.beh + 100/1000-instance graphs
    .venv/bin/python benchmarks/authoring.py --repeat 9

For graphs/lauron.beh: compiling, folding the Schedule into a Drawing, writing DOT, Graphviz
laying it out as SVG (when `dot` is installed), and the HTML page with its own Python layout.
For generated graphs of N instances: the bare lark parse of the text (plain parse tree),
`format_text` (parse keeping all tokens + comments, layout, re-parse to check the result), their
ratio, build+DOT of the drawing, and the HTML page. Medians, side by side.

Goals (issue 7): lauron.beh draws in under a second.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable
from pathlib import Path

from behgraph.authoring.draw_dot import to_dot
from behgraph.authoring.draw_html import to_html
from behgraph.authoring.drawing import build_drawing
from behgraph.authoring.formatter import format_text
from behgraph.authoring.graphviz import find_dot, render
from behgraph.compiler.parse import tree_parser
from behgraph.compiler.pipeline import compile_file, compile_text

ROOT = Path(__file__).resolve().parents[1]


def median_seconds(action: Callable[[], object], repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        action()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def generated_graph(instances: int) -> str:
    """A chain of `instances` behaviours over five levels, with comments, as people write them."""
    lines = [
        "// generated for benchmarks/authoring.py",
        "rate 100 Hz;",
        "levels l0, l1, l2, l3, l4;",
        "plant P {",
        '    impl "sim.p";',
        "    sensor out x: float (m);  // the measurement",
        "    control in u: float (N);",
        "}",
        "behaviour Stage {",
        '    impl "b.stage";',
        "    param gain: float = 1.0;",
        "    sensor in x: float (m);",
        "    sensor out y: float (m);",
        "    control out u: float (N);",
        "}",
        "plant = P();",
    ]
    per_level = max(1, instances // 5)
    for index in range(instances):
        level = min(index // per_level, 4)
        lines.append(f"s{index} = Stage(gain = {index % 7} * 0.5) at l{level};  // stage {index}")
    lines.append("plant.x -> s0.x;")
    for index in range(1, instances):
        lines.append(f"s{index - 1}.y -> s{index}.x;")
    lines.append("s0.u -> plant.u;")
    return "\n".join(lines) + "\n"


def lauron(repeat: int) -> None:
    path = str(ROOT / "graphs/lauron.beh")
    result = compile_file(path)
    assert result.schedule is not None, result.diagnostics
    schedule = result.schedule
    compile_s = median_seconds(lambda: compile_file(path), repeat)
    drawing_s = median_seconds(lambda: build_drawing(schedule), repeat)
    drawing = build_drawing(schedule)
    dot_s = median_seconds(lambda: to_dot(drawing), repeat)
    dot = to_dot(drawing)
    print(f"graphs/lauron.beh: {len(drawing.nodes)} nodes, {len(drawing.edges)} edges drawn")
    print(f"  compile          {compile_s * 1e3:8.2f} ms")
    print(f"  fold (Drawing)   {drawing_s * 1e3:8.2f} ms")
    print(f"  DOT text         {dot_s * 1e3:8.2f} ms")
    html_s = median_seconds(lambda: to_html(drawing), repeat)
    print(f"  HTML page        {html_s * 1e3:8.2f} ms   (own layout, no Graphviz)")
    if find_dot() is None:
        print("  SVG              (Graphviz `dot` not installed)")
        return
    svg_s = median_seconds(lambda: render(dot, "svg"), max(3, repeat // 2))
    total = compile_s + drawing_s + dot_s + svg_s
    print(f"  Graphviz SVG     {svg_s * 1e3:8.2f} ms")
    print(f"  total            {total * 1e3:8.2f} ms   (goal: < 1000 ms)")


def scaling(sizes: list[int], repeat: int) -> None:
    print("\nsize  bare-parse   format_text  ratio   build+DOT    HTML page")
    parser = tree_parser()
    for size in sizes:
        text = generated_graph(size)
        parse_s = median_seconds(lambda text=text: parser.parse(text), repeat)
        format_s = median_seconds(lambda text=text: format_text(text), repeat)
        schedule = compile_text(text, "generated.beh").schedule
        assert schedule is not None
        draw_s = median_seconds(lambda s=schedule: to_dot(build_drawing(s)), repeat)
        page_s = median_seconds(lambda s=schedule: to_html(build_drawing(s)), repeat)
        print(
            f"{size:5d} {parse_s * 1e3:9.2f} ms {format_s * 1e3:9.2f} ms "
            f"{format_s / parse_s:5.2f}x {draw_s * 1e3:9.2f} ms {page_s * 1e3:9.2f} ms"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--sizes", type=int, nargs="+", default=[100, 1000])
    options = parser.parse_args()
    lauron(options.repeat)
    scaling(options.sizes, options.repeat)


if __name__ == "__main__":
    main()
