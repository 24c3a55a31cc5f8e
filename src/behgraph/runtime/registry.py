"""Resolution of implementation names (`impl "walking.balance_dof";`) to behaviour classes.

Names come from the catalogs registered in the entry-point group `behgraph.behaviours`
(`behgraph.catalogs.implementation_targets()`), plus an optional explicit mapping given by the
caller (tests, notebooks). A class is imported only when it is resolved, i.e. when an executor
binds a schedule; a .beh file can only name entries of these catalogs, never Python code.
"""

from __future__ import annotations

import difflib
import importlib
from collections.abc import Mapping

from behgraph.catalogs import implementation_targets
from behgraph.runtime.behaviour import Behaviour

# An explicit entry is a class, or a "module:Class" target like the catalogs' entries.
ImplementationEntry = type[Behaviour] | str


class RegistryError(LookupError):
    """An implementation name that cannot be resolved to a behaviour class."""


class Registry:
    """Implementation name -> behaviour class.

    `extra` entries take precedence over the catalogs; `use_catalogs=False` gives a registry
    holding only `extra` (useful to prove that a test cannot reach product implementations).
    """

    def __init__(
        self,
        extra: Mapping[str, ImplementationEntry] | None = None,
        *,
        use_catalogs: bool = True,
    ) -> None:
        self._extra: dict[str, ImplementationEntry] = dict(extra or {})
        self._use_catalogs = use_catalogs
        self._resolved: dict[str, type[Behaviour]] = {}

    def names(self) -> frozenset[str]:
        """Every name this registry can resolve (without importing anything)."""
        return frozenset(self._targets())

    def __contains__(self, name: object) -> bool:
        return isinstance(name, str) and name in self._targets()

    def resolve(self, name: str) -> type[Behaviour]:
        """The behaviour class registered as `name`, imported on first use."""
        cached = self._resolved.get(name)
        if cached is not None:
            return cached
        entry = self._targets().get(name)
        if entry is None:
            raise RegistryError(self._unknown_message(name))
        cls = entry if isinstance(entry, type) else _import_target(name, entry)
        if not issubclass(cls, Behaviour):
            raise RegistryError(
                f"implementation {name!r} resolves to {cls.__module__}.{cls.__qualname__}, "
                "which is not a behgraph.runtime.behaviour.Behaviour subclass"
            )
        self._resolved[name] = cls
        return cls

    def _targets(self) -> dict[str, ImplementationEntry]:
        targets: dict[str, ImplementationEntry] = {}
        if self._use_catalogs:
            targets.update(implementation_targets())
        targets.update(self._extra)
        return targets

    def _unknown_message(self, name: str) -> str:
        close = difflib.get_close_matches(name, sorted(self._targets()), n=3)
        hint = f"; did you mean {', '.join(repr(c) for c in close)}?" if close else ""
        return (
            f"unknown implementation {name!r}: no catalog in the entry-point group "
            f"'behgraph.behaviours' registers it{hint}"
        )


def _import_target(name: str, target: str) -> type:
    module_name, _, attribute = target.partition(":")
    if not module_name or not attribute:
        raise RegistryError(
            f"implementation {name!r}: malformed target {target!r} (expected 'module:Class')"
        )
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        raise RegistryError(
            f"implementation {name!r}: cannot import module {module_name!r} ({exc})"
        ) from exc
    try:
        cls = getattr(module, attribute)
    except AttributeError as exc:
        raise RegistryError(
            f"implementation {name!r}: module {module_name!r} has no attribute {attribute!r}"
        ) from exc
    if not isinstance(cls, type):
        raise RegistryError(f"implementation {name!r}: {target!r} is not a class")
    return cls
