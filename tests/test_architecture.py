"""Data flows one way: each package imports only the stages below it (docs/architecture.md)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "src" / "behgraph"

# package -> the behgraph packages it may import (besides itself), as in docs/architecture.md
ALLOWED: dict[str, set[str]] = {
    "compiler": {"grammar"},
    "catalogs": set(),
    "atomic": set(),
    "runtime": {"compiler", "catalogs"},
    "robot": {"compiler"},  # the file-access policy only (robot files are read like imports)
    "sim": {"runtime", "robot", "compiler"},
    "walking": {"runtime", "robot", "compiler"},
    "centralised": {"runtime", "robot", "walking", "compiler"},
    "runs": {"compiler", "catalogs", "runtime", "robot", "sim", "walking", "atomic"},
    "authoring": {"compiler", "grammar", "catalogs"},
    "api": {"compiler", "catalogs", "runtime", "robot", "sim", "walking", "runs"},
    "lsp": {"compiler", "authoring", "catalogs"},
    "viewers": {"compiler", "runtime", "robot"},  # recordings read, robots drawn; no run
    "sweeps": {"compiler", "catalogs", "runtime", "robot", "sim", "walking", "runs", "atomic"},
}
# runtime, sim, walking, centralised and robot may use only the compiler's data models and its
# file-access policy (a leaf module: it imports nothing of behgraph)
COMPILER_MODELS = {
    "behgraph.compiler.schedule",
    "behgraph.compiler.span",
    "behgraph.compiler.file_access",
}


def _behgraph_imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
    return {name for name in names if name.startswith("behgraph.")}


def _package_of(path: Path) -> str:
    relative = path.relative_to(PACKAGE)
    return relative.parts[0].removesuffix(".py")


@pytest.mark.parametrize("package", sorted(ALLOWED))
def test_package_imports_only_the_stages_below_it(package: str) -> None:
    files = sorted((PACKAGE / package).rglob("*.py")) or [PACKAGE / f"{package}.py"]
    offending: list[str] = []
    for path in files:
        for module in sorted(_behgraph_imports(path)):
            target = module.split(".")[1]
            if target == package:
                continue
            allowed = target in ALLOWED[package]
            # may use the compiler's internals
            trusted = {"runs", "authoring", "api", "lsp", "sweeps"}
            if allowed and target == "compiler" and package not in trusted:
                allowed = module in COMPILER_MODELS
            if not allowed:
                offending.append(f"{path.relative_to(PACKAGE)} imports {module}")
    assert not offending, "\n".join(offending)


def test_the_table_covers_every_stage_package() -> None:
    stages = {p.name for p in PACKAGE.iterdir() if p.is_dir() and (p / "__init__.py").exists()}
    stages |= {"catalogs"}
    assert stages - {"cli", "experiments", "grammar"} <= set(ALLOWED)
