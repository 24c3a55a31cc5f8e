"""Discovery of behaviour implementation names, without importing any behaviour module.

Implementations are registered in catalogs: dicts from implementation name to "module:Class",
published through the entry-point group `behgraph.behaviours` (see pyproject.toml). The checker
uses the names to report unknown implementations; the runtime registry imports a class only
when an executor binds it. A .beh file can therefore never cause arbitrary code to be imported.
"""

from __future__ import annotations

from functools import cache
from importlib.metadata import entry_points

ENTRY_POINT_GROUP = "behgraph.behaviours"


@cache
def implementation_targets() -> dict[str, str]:
    """Every registered implementation name -> "module:Class", over all catalogs."""
    targets: dict[str, str] = {}
    for entry in sorted(entry_points(group=ENTRY_POINT_GROUP), key=lambda e: e.name):
        catalog = entry.load()
        for name, target in catalog.items():
            targets.setdefault(name, target)
    return targets


def implementation_names() -> frozenset[str]:
    return frozenset(implementation_targets())
