"""How the compiler scales: graphs of 100, 1,000 and 10,000 instances, about five edges each.

For each size: the bare lark parse of the text (the same grammar building a plain parse tree),
the whole pipeline (parse to AST + check + plan, `compile_text`), their ratio, and the growth
from one size to the next. Medians of several runs, measured side by side.

    .venv/bin/python benchmarks/compile_scale.py            # 100, 1000, 10000
    .venv/bin/python benchmarks/compile_scale.py --sizes 100 1000 --repeat 5

Goals (issue 2): pipeline <= 1.5x the bare parse; 10x the size <= 11x the time; 1,000
instances check in under 1 s.

Measured 2026-12-15 07:47 on the shared 2-core machine under a load of 6-7, `--repeat 3`,
CPU seconds, medians: before (main at 378a0c9) and after the tuned parser (parser branch:
compiler/lark_tuning.py drives lark's table and per-state lexers in one loop; fewer
reductions in the grammar; the bare parses are stock lark's in both):

    before  instances  edges  lark parse  no-GC parse  pipeline  ratio  no-GC ratio  growth
                  100    493       0.023        0.022     0.034   1.50         1.56       -
                 1000   4993       0.259        0.215     0.336   1.30         1.57    9.8x
                10000  49993       3.939        2.317     3.555   0.90         1.53   10.6x
    after         100    493       0.021        0.020     0.023   1.09         1.14       -
                 1000   4993       0.212        0.198     0.224   1.06         1.13    9.8x
                10000  49993       4.016        2.092     2.762   0.69         1.32   12.3x
    after,        100    493       0.021        0.020     0.021   1.00         1.04       -
    again        1000   4993       0.220        0.204     0.218   0.99        1.07   10.3x
    (07:56)     10000  49993       3.484        2.086     2.247   0.64        1.08   10.3x

The whole pipeline (parse, check, plan) now costs about what lark's bare parse of the same
text does (1.0-1.1x at 100 and 1,000 instances, was 1.5x); 1,000 instances compile in 0.22 s
(was 0.34 s); the 10,000-instance growth of the first "after" run (12.3x) was that run's
noise (10.3x in the second; the same texts timed alone, `compile_text` once each: 0.21 s and
2.15 s, before 0.33 s and 3.47 s). "lark parse" is lark's own tree parse, as normally run (its
collector slows large texts); "no-GC parse" the same with the cyclic collector off, the
strictest baseline. The pipeline runs with the collector off (pipeline.py says why).
"""

from __future__ import annotations

import argparse
import gc
import statistics
import time

from behgraph.compiler.parse import tree_parser
from behgraph.compiler.pipeline import compile_text

LEVELS = 5

HEADER = """\
rate 100 Hz;
levels l0, l1, l2, l3, l4 every 2;

plant Rig {
    impl "bench.rig";
    sensor out reading: float (m);
    control in command: float (m);
}

behaviour Unit {
    impl "bench.unit";
    param gain: float = 1.0;
    param index: int = 0;
    optional sensor in s0: float (m);
    optional sensor in s1: float (m);
    optional sensor in s2: float (m);
    sensor out estimate: float (m);
    optional control in c0: float (m);
    optional control in c1: float (m);
    control out command: float (m);
}

plant = Rig();
"""


def generate(n: int) -> str:
    """n instances on five levels; sensor edges rise from earlier instances, control edges
    descend from later ones, so the graph is valid and acyclic in both passes."""
    lines = [HEADER]
    for i in range(n):
        level = i * LEVELS // n
        lines.append(f"u{i} = Unit(gain = {1 + i % 7}.5, index = {i}) at l{level};\n")
    lines.append("plant.reading -> u0.s0;\n")
    for i in range(n):
        for k, j in enumerate((i - 1, i - 2, i - 3)):
            if j >= 0:
                lines.append(f"u{j}.estimate -> u{i}.s{k};\n")
        for k, j in enumerate((i + 1, i + 2)):
            if j < n:
                lines.append(f"u{j}.command -> u{i}.c{k};\n")
    lines.append("u0.command -> plant.command;\n")
    return "".join(lines)


def side_by_side(first, second, repeat: int) -> tuple[float, float]:
    """Median CPU seconds of two actions, run alternately so that load on the shared machine
    affects both alike. CPU time of this process, not wall time: other processes' work on
    the same cores does not count."""
    a: list[float] = []
    b: list[float] = []
    for _ in range(repeat):
        for action, times in ((first, a), (second, b)):
            gc.collect()  # each run starts from the same heap
            start = time.process_time()
            action()
            times.append(time.process_time() - start)
    return statistics.median(a), statistics.median(b)


def _without_gc(action, argument):
    """The bare parse with the cyclic garbage collector off, as compile_text runs: the
    strictest baseline (lark's own parse of a large text is slowed by the collector)."""
    gc.disable()
    try:
        return action(argument)
    finally:
        gc.enable()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[100, 1000, 10000])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    lark_parser = tree_parser()
    compile_text(generate(10), "<warm-up>")
    print(f"{'instances':>9} {'edges':>7} {'bytes':>9} {'lark parse s':>12} "
          f"{'no-GC parse':>11} {'pipeline s':>11} {'ratio':>6} {'no-GC ratio':>11} "
          f"{'growth':>7}")
    previous: float | None = None
    for n in args.sizes:
        text = generate(n)
        result = compile_text(text, f"<bench-{n}>")
        assert result.ok, [d.message for d in result.diagnostics[:5]]
        edges = text.count("->")
        repeat = args.repeat * 4 if n <= 100 else args.repeat if n <= 1000 else min(args.repeat, 3)
        gc.collect()
        parse, pipeline = side_by_side(lambda t=text: lark_parser.parse(t),
                                       lambda t=text, n=n: compile_text(t, f"<bench-{n}>"), repeat)
        bare, _ = side_by_side(lambda t=text: _without_gc(lark_parser.parse, t), lambda: None,
                               repeat)
        growth = f"{pipeline / previous:6.1f}x" if previous else "      -"
        print(f"{n:>9} {edges:>7} {len(text):>9} {parse:>12.3f} {bare:>11.3f} "
              f"{pipeline:>11.3f} {pipeline / parse:>6.2f} {pipeline / bare:>11.2f} {growth:>7}")
        previous = pipeline


if __name__ == "__main__":
    main()
