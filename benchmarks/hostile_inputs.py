"""Adversarial .beh inputs: how long and how much memory the compiler takes on the worst files.

Families (each a few sizes, the largest near 1 MB): deep nesting, huge constants, many unknown
names, long lines, big port types, deep imports, deep groups, and ~1 MB files of each kind. Every
file is compiled (`compile_file`, as `beh lint` does) in a fresh child process; the time is the
compile call's, the memory the child's peak RSS (interpreter and imports included, ~40 MB).
Reported per family: the slowest and the largest input. Goal (issue 16): any file under 1 MB in
< 2 s and < 500 MB.

    .venv/bin/python benchmarks/hostile_inputs.py              # every family, once
    .venv/bin/python benchmarks/hostile_inputs.py --repeat 3   # medians of 3
    .venv/bin/python benchmarks/hostile_inputs.py --family many_names

Each row prints the wall-clock seconds, the compile's CPU seconds (the steadier figure on a
loaded machine: the goal is read on it) and the peak RSS.

Measured 2026-12-15 07:45 on the shared 2-core machine under a load of 7-8, `--repeat 3`
(medians), CPU seconds, both runs at once side by side: before (main at 378a0c9) and after
the tuned parser (compiler/lark_tuning.py, grammar with fewer reductions) and the cheaper
checking of unknown names (parser branch):

    family          case                             before  after  after/before
    one_mb_graphs   a legit 10000-instance graph       3.05   1.96     0.64
                    ~1 MB of edges to nowhere (E102)   2.82   1.71     0.61
    many_names      11000 unknown types (E101)         2.75   1.62     0.59
                    3000 unknown types                 0.59   0.39     0.66
    big_port_types  ~1 MB of big types (E220)          1.76   1.26     0.72
    deep_groups     30000 groups deep (E005)           1.68   1.06     0.63
    huge_constants  2^63 literals, ~1 MB (E220)        1.27   0.82     0.65
    long_lines      1 MB string                        0.38   0.39      -
    deep_nesting    100-level parens, ~1 MB (E006)     0.29   0.21      -

Every file under 1 MB now compiles in < 2 s CPU (worst: the legit graph, 1.96 s, with the
"before" run on the other core; 1.92 s alone at a load of 5-6) and < 500 MB
(worst: the 1 MB string, 385 MB). Wall-clock times were 1.5-2x the CPU times at this load
(2.9 s for the graph). The same run's diagnostics are identical before and after (the codes
printed per row; all diagnostics, spans and ASTs compared on 3,113 files and mutants).

Where the 1 MB graph's CPU goes now (in-process, the same load): parse 1.26 s (lark's lex and
LALR with no-op callbacks: 1.58 s by lark's own loop, 0.79 s by the tuned one; the AST builder
~0.3 s, half of it creating ~330,000 trusted models, one Span each; the token pre-count and
the parser's construction ~0.08 s each), elaboration 0.37 s, planning 0.18 s, passes 0.05 s.
The 11000 unknown types: parse 0.51 s, elaboration 1.16 s (nearly all "did you mean": 24
bit-parallel LCS bounds and one difflib ratio per name). The edges to nowhere: parse 1.02 s,
elaboration 0.45 s (97,000 E102), sorting and deduplicating them 0.18 s. Left: the graph is
within a tenth of a second of the goal on a loaded machine; the next gains would be fewer
models per statement (a Span is a pydantic model: ~0.6 us to create even trusted) or a
faster suggestion bound.

History: the token limit (parse.py MAX_FILE_TOKENS: a file of more than 600,000 tokens is
refused, E006, by one regex pass before parsing; 1 MB of parentheses took 6.1 s of LALR) and
the suggestion index (expressions.Suggestions; 11000 unknown types took 9.3 s, quadratic)
came first; the measurements above start from them.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

MB = 1 << 20
HEADER = 'rate 100 Hz;\nlevels low;\nplant P { impl "t.rig"; }\nplant = P();\n'
DRIVER = """
import json, sys, time
from behgraph.compiler.pipeline import compile_file
start, cpu = time.perf_counter(), time.process_time()
result = compile_file(sys.argv[1])
seconds, cpu = time.perf_counter() - start, time.process_time() - cpu
codes = sorted({d.code for d in result.diagnostics})
print(json.dumps({"seconds": seconds, "cpu": cpu, "codes": codes}))
"""


@dataclass
class Case:
    family: str
    name: str
    root: Path  # the file compiled
    size: int  # bytes of every file of the case together


Writer = Callable[[Path], Path]  # writes a case into an empty directory, returns its root file


def _file(text: str) -> Writer:
    def write(folder: Path) -> Path:
        path = folder / "main.beh"
        path.write_text(text)
        return path

    return write


def _fill(line: Callable[[int], str], budget: int = MB - 4096, head: str = "") -> str:
    parts, size, k = [head], len(head), 0
    while True:
        piece = line(k)
        if size + len(piece) > budget:
            return "".join(parts)
        parts.append(piece)
        size += len(piece)
        k += 1


def _import_chain(depth: int) -> Writer:
    def write(folder: Path) -> Path:
        for k in range(depth):
            text = f'import "f{k + 1}.beh";\nconst C{k} = {k};\n' if k + 1 < depth else ""
            (folder / f"f{k}.beh").write_text(text)
        return folder / "f0.beh"

    return write


def _groups(depth: int) -> str:
    body = "".join(f"group G{k} {{ g = G{k + 1}(); }}\n" for k in range(depth))
    return HEADER + body + f"group G{depth} {{ }}\ntop = G0();\n"


def families() -> dict[str, list[tuple[str, Writer]]]:
    nest = "const A = " + "(" * 99 + "1" + ")" * 99 + ";\n"
    squares = "const A0 = 3;\n" + "".join(
        f"const A{k} = A{k - 1} * A{k - 1};\n" for k in range(1, 27)
    )
    unknown = lambda n: _file(  # noqa: E731
        HEADER
        + "".join(f'behaviour Type{k} {{ impl "t.x"; }}\n' for k in range(n))
        + "".join(f"x{k} = Tpye{k}() at low;\n" for k in range(n))
    )
    return {
        "deep_nesting": [
            ("100 levels x 1 line", _file(nest)),
            ("101 levels", _file("const A = " + "(" * 101 + "1" + ")" * 101 + ";\n")),
            ("100 levels, ~1 MB", _file(_fill(lambda k: nest.replace("A", f"A{k}", 1)))),
            ("[[[...]]] 5000 deep", _file("const A = " + "[" * 5000 + "]" * 5000 + ";\n")),
            ("{{{...}}} ~1 MB", _file("group G " + "{" * (MB // 2 - 16) + "\n")),
        ],
        "huge_constants": [
            ("A(k) = A(k-1)^2, 27 lines", _file(squares)),
            ("10^10000 as digits", _file("const X = 1" + "0" * 10000 + ";\n")),
            ("1 MB of digits", _file("const X = " + "9" * (MB - 64) + ";\n")),
            (
                "list doubling x 40",
                _file(
                    "const L0 = [1, 1];\n"
                    + "".join(f"const L{k} = [L{k - 1}, L{k - 1}];\n" for k in range(1, 40))
                ),
            ),
            (
                "2^63 literals, ~1 MB",
                _file(_fill(lambda k: f"const X{k} = 9223372036854775808;\n")),
            ),
        ],
        "many_names": [
            ("750 unknown types", unknown(750)),
            ("3000 unknown types", unknown(3000)),
            ("~1 MB unknown types", unknown(11000)),
            (
                "3000 unknown constants",
                _file("".join(f"const C{k} = U{k}x;\n" for k in range(3000))),
            ),
        ],
        "long_lines": [
            ("1 MB comment line", _file("// " + "x" * (MB - 64) + "\n")),
            ("1 MB name", _file("const " + "a" * (MB - 64) + " = 1;\n")),
            ("list of 300k numbers", _file("const L = [" + ", ".join(["1"] * 300_000) + "];\n")),
            ("1 MB string", _file('const S = "' + "s" * (MB - 64) + '";\n')),
        ],
        "big_port_types": [
            (
                "float[100000]^4",
                _file(
                    'behaviour B { impl "t.x"; '
                    "sensor in a: float[100000][100000][100000][100000]; }\n"
                ),
            ),
            (
                "~1 MB of big types",
                _file(
                    _fill(
                        lambda k: (
                            f'behaviour B{k} {{ impl "t.x"; sensor in a: pose[100000][100000]; }}\n'
                        )
                    )
                ),
            ),
        ],
        "deep_imports": [
            ("100-file chain", _import_chain(100)),
            ("3000-file chain", _import_chain(3000)),
        ],
        "deep_groups": [
            ("100 groups deep", _file(_groups(100))),
            ("3000 groups deep", _file(_groups(3000))),
            ("~1 MB: 30000 groups deep", _file(_groups(30000))),
        ],
        "one_mb_graphs": [
            (
                "10000-instance graph",
                _file(
                    _fill(
                        lambda k: f"f{k} = F(a = {k} * 2) at low;\nplant.r -> f{k}.x;\n",
                        head=HEADER.replace(
                            'plant P { impl "t.rig"; }',
                            'plant P { impl "t.rig"; sensor out r: float; }',
                        )
                        + 'behaviour F { impl "t.x"; param a: float = 0; sensor in x: float; }\n',
                    )
                ),
            ),
            ("~1 MB of syntax errors", _file(_fill(lambda k: f"const X{k} = ;\n"))),
            (
                "~1 MB of edges to nowhere",
                _file(_fill(lambda k: f"a{k}.p -> b{k}.q;\n", head=HEADER)),
            ),
        ],
    }


def cases(folder: Path, only: str | None) -> Iterator[Case]:
    for family, writers in families().items():
        if only and family != only:
            continue
        for k, (name, write) in enumerate(writers):
            target = folder / f"{family}-{k}"
            target.mkdir()
            root = write(target)
            size = sum(p.stat().st_size for p in target.iterdir())
            yield Case(family, name, root, size)


def measure(case: Case) -> tuple[float, float, list[str], float]:
    """(compile seconds, peak RSS in MB, the diagnostic codes, compile CPU seconds) of one
    fresh child; on a loaded machine the CPU seconds are the steadier figure."""
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parent.parent / "src")}
    child = subprocess.Popen(
        [sys.executable, "-c", DRIVER, str(case.root)], stdout=subprocess.PIPE, env=env
    )
    assert child.stdout is not None
    output = child.stdout.read()
    _, status, usage = os.wait4(child.pid, 0)
    if status != 0:
        return float("nan"), usage.ru_maxrss / 1024, [f"exit {status}"], float("nan")
    result = json.loads(output)
    return result["seconds"], usage.ru_maxrss / 1024, result["codes"], result["cpu"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeat", type=int, default=1)
    parser.add_argument("--family")
    args = parser.parse_args()
    rows: list[tuple[Case, float, float, list[str], float]] = []
    with tempfile.TemporaryDirectory() as folder:
        for case in cases(Path(folder), args.family):
            runs = [measure(case) for _ in range(args.repeat)]
            seconds = statistics.median(r[0] for r in runs)
            rss = statistics.median(r[1] for r in runs)
            cpu = statistics.median(r[3] for r in runs)
            rows.append((case, seconds, rss, runs[0][2], cpu))
            print(
                f"{case.family:15} {case.name:28} {case.size / 1024:8.0f} KB "
                f"{seconds:7.2f} s {cpu:7.2f} s CPU {rss:7.0f} MB  {' '.join(runs[0][2][:4])}",
                flush=True,
            )
    print("\nper family: slowest (CPU seconds) and largest")
    for family in dict.fromkeys(case.family for case, *_ in rows):
        mine = [row for row in rows if row[0].family == family]
        slow = max(mine, key=lambda row: row[4])
        big = max(mine, key=lambda row: row[2])
        print(
            f"{family:15} slowest {slow[4]:6.2f} s CPU, {slow[1]:6.2f} s wall ({slow[0].name}); "
            f"largest {big[2]:5.0f} MB ({big[0].name})"
        )
    under = [row for row in rows if row[0].size < MB]
    worst_cpu = max(under, key=lambda row: row[4])
    worst_wall = max(under, key=lambda row: row[1])
    worst_rss = max(under, key=lambda row: row[2])
    print(
        f"\nfiles under 1 MB: worst {worst_cpu[4]:.2f} s CPU ({worst_cpu[0].name}), "
        f"{worst_wall[1]:.2f} s wall ({worst_wall[0].name}), {worst_rss[2]:.0f} MB "
        f"({worst_rss[0].name}); goal < 2 s and < 500 MB"
    )


if __name__ == "__main__":
    main()
