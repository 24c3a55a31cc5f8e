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
loaded machine) and the peak RSS.

Measured 2026-12-15 on the shared 2-core machine under a load of 10-12 (wall-clock times were
3-5x the CPU times), `--repeat 1`, side by side: before (main at 38fb776) and after the token
limit and the cheaper suggestions, CPU seconds:

    family          case                                before   after
    deep_nesting    100-level parens, ~1 MB (987k tokens)  6.09    0.23  E006 (was: parsed, clean)
    long_lines      a list of 300k numbers (600k tokens)   5.99    0.20  E006 (was: E220, parsed)
    many_names      11000 unknown types, 666 KB            9.29    3.05  E101 x 11000, same hints
                    3000 unknown types                     1.59    0.74
                    3000 unknown constants                 0.68    0.30
    one_mb_graphs   a legit 10000-instance graph, 1 MB     4.22    3.89
                    ~1 MB of edges to nowhere (E102)       3.19    3.20

and after, the other families' worst: 2^63 literals ~1 MB 1.35 s, ~1 MB of big port types
1.90 s, 30000 groups deep 1.72 s, 3000-file import chain 0.06 s; peak RSS at most 385 MB
(a 1 MB string), every file. (Wall-clock before, in an earlier run under a load of 8-10:
27.5 s parens, 16.7 s unknown types, 11.8 s the list, 4.1 s the legit graph.)

Where the time went (cProfile): the parens and the list were all lark's LALR parse, some
microseconds a token, linear; a file of more than 600,000 tokens (parse.py MAX_FILE_TOKENS) is
now refused before parsing, at the first token past the limit, by one regex pass (~0.2 s for a
million tokens). The unknown types copied and hashed the whole candidate set once per unknown
name (quadratic; now one index per compilation, `expressions.Suggestions`) and ran ~20 exact
difflib ratios per name (now one: a bit-parallel LCS bounds the ratio from above, the answers
are the same). What is left above 2 s is parsing legit-looking text: the limit of 600,000
tokens is set to admit the largest legit graph measured (benchmarks/compile_scale.py, 10,000
instances and 50,000 edges, 1.8 MB, 550,000 tokens), so a 1 MB file of up to 600,000 tokens is
parsed, at lark's speed.

Where a compile's CPU goes (2026-12-15, load ~1, the collector off as `compile_file` runs it,
medians of 3; lark's parse measured with the same grammar and no-op callbacks):

    file                          compile   lark lex+LALR   AstBuilder   load/check/plan
    10000-instance graph, 1 MB     3.93        1.72            1.18           1.02
    11000 unknown types, 666 KB    2.36        0.81            0.05           1.50

So the 1 MB graph is 44% lark, 30% building the AST (about 18 trusted models, spans included,
per instance-and-edge pair; one pydantic validation left, BinOp's, is ~0.04 s of it) and 26%
checking; the unknown types are mostly checking (E101 and its suggestions), not parsing. Even
an AST built for free would leave the graph at ~2.7 s: lark's lex and LALR alone take ~1.7 s.
Meeting < 2 s for every 1 MB file needs a parser several times faster than lark's Python LALR
(lark-cython gains only 1.4x with our transformer) or a token limit near 250,000, which would
refuse those legit graphs: the limit is one constant, the choice is the project's.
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
    rows: list[tuple[Case, float, float, list[str]]] = []
    with tempfile.TemporaryDirectory() as folder:
        for case in cases(Path(folder), args.family):
            runs = [measure(case) for _ in range(args.repeat)]
            seconds = statistics.median(r[0] for r in runs)
            rss = statistics.median(r[1] for r in runs)
            cpu = statistics.median(r[3] for r in runs)
            rows.append((case, seconds, rss, runs[0][2]))
            print(
                f"{case.family:15} {case.name:28} {case.size / 1024:8.0f} KB "
                f"{seconds:7.2f} s {cpu:7.2f} s CPU {rss:7.0f} MB  {' '.join(runs[0][2][:4])}",
                flush=True,
            )
    print("\nper family: slowest and largest")
    for family in dict.fromkeys(case.family for case, *_ in rows):
        mine = [row for row in rows if row[0].family == family]
        slow = max(mine, key=lambda row: row[1])
        big = max(mine, key=lambda row: row[2])
        print(
            f"{family:15} slowest {slow[1]:6.2f} s ({slow[0].name}); "
            f"largest {big[2]:5.0f} MB ({big[0].name})"
        )
    under = [row for row in rows if row[0].size < MB]
    worst_time = max(under, key=lambda row: row[1])
    worst_rss = max(under, key=lambda row: row[2])
    print(
        f"\nfiles under 1 MB: worst {worst_time[1]:.2f} s ({worst_time[0].name}), "
        f"{worst_rss[2]:.0f} MB ({worst_rss[0].name}); goal < 2 s and < 500 MB"
    )


if __name__ == "__main__":
    main()
