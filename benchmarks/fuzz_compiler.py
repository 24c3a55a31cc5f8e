"""Coverage-guided fuzzing of the compiler with atheris (`pip install -e .[fuzz]`).

    python benchmarks/fuzz_compiler.py [CORPUS_DIR ...] [-atheris_runs=N] [-max_total_time=S]
    python benchmarks/fuzz_compiler.py -help=1     # libFuzzer's own flags

Each input is raw bytes given to `compile_bytes` (decode, parse, load, check, plan) as a file
in a scratch directory holding a few importable files; a crash is any exception escaping it or
an internal error (E999). Seeds: the shipped examples and the bad-input corpus, when no corpus
directory is given. libFuzzer's `-timeout=10 -rss_limit_mb=1024` (the defaults below) turn a
hang or a blow-up into a reported crash, the same budget as tests/test_fuzz_compiler.py.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

if __name__ == "__main__" and {"-h", "--help"} & set(sys.argv[1:]):
    print(__doc__)  # libFuzzer takes `--help` for a corpus directory and fuzzes forever
    sys.exit(0)

import atheris

with atheris.instrument_imports():
    from behgraph.compiler.pipeline import compile_bytes
    from behgraph.compiler.render import render_plain

ROOT = Path(__file__).resolve().parent.parent
SCRATCH = Path(tempfile.mkdtemp(prefix="beh-fuzz-"))
(SCRATCH / "lib.beh").write_text('behaviour L { impl "t.x"; sensor in a: float; }\nconst K = 2;\n')
(SCRATCH / "cycle.beh").write_text('import "main.beh";\n')


def one_input(data: bytes) -> None:
    result = compile_bytes(data, str(SCRATCH / "main.beh"))
    for diag in result.diagnostics:
        if diag.code == "E999":
            raise RuntimeError(f"internal compiler error: {diag.message}")
        render_plain(diag, result.sources)


def _seed_corpus() -> str:
    seeds = Path(tempfile.mkdtemp(prefix="beh-fuzz-seeds-"))
    paths = sorted([*ROOT.glob("examples/*.beh"), *ROOT.glob("tests/bad/*.beh")])
    for k, path in enumerate(p for p in paths if p.is_file()):  # not the symlink loop
        (seeds / f"seed{k}").write_bytes(path.read_bytes())
    return str(seeds)


def main() -> None:
    args = sys.argv[:]
    if not any(not a.startswith("-") for a in args[1:]):
        args.append(_seed_corpus())
    for flag in ("-timeout=10", "-rss_limit_mb=1024"):
        if not any(a.startswith(flag.split("=")[0] + "=") for a in args):
            args.append(flag)
    atheris.Setup(args, one_input)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
