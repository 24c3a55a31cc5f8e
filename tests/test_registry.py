"""The registry: implementation names -> classes, only through catalogs or an explicit mapping."""

from __future__ import annotations

import subprocess
import sys

import pytest

from behgraph.catalogs import implementation_names
from behgraph.runtime.builtins import Constant
from behgraph.runtime.registry import Registry, RegistryError
from runtime_fixtures import TEST_IMPLEMENTATIONS, Probe


def test_catalog_names_resolve_to_their_classes() -> None:
    assert Registry().resolve("builtin.constant") is Constant


def test_every_registered_catalog_entry_resolves_to_a_behaviour() -> None:
    registry = Registry()
    for name in sorted(implementation_names()):
        registry.resolve(name)  # raises RegistryError on a broken catalog entry


def test_a_class_is_imported_only_when_resolved() -> None:
    probe = (
        "import sys\n"
        "from behgraph.runtime.registry import Registry\n"
        "registry = Registry()\n"
        "assert 'builtin.relay' in registry and registry.names()\n"
        "assert 'behgraph.runtime.builtins' not in sys.modules, 'imported too early'\n"
        "registry.resolve('builtin.relay')\n"
        "assert 'behgraph.runtime.builtins' in sys.modules\n"
    )
    result = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr


def test_explicit_entries_do_not_leak_into_other_registries() -> None:
    isolated = Registry(TEST_IMPLEMENTATIONS, use_catalogs=False)
    assert isolated.resolve("test.probe") is Probe
    assert "builtin.constant" not in isolated
    assert "test.probe" not in Registry()
    assert "test.probe" not in implementation_names()


def test_explicit_entries_may_be_module_targets() -> None:
    registry = Registry({"mine.hold": "behgraph.runtime.builtins:Constant"}, use_catalogs=False)
    assert registry.resolve("mine.hold") is Constant


def test_an_unknown_name_says_so_and_suggests_close_ones() -> None:
    with pytest.raises(
        RegistryError,
        match=r"unknown implementation 'builtin\.constnat'.*"
        r"did you mean 'builtin\.constant'",
    ):
        Registry().resolve("builtin.constnat")


@pytest.mark.parametrize(
    ("target", "message"),
    [
        ("no_such_module_xyz:Thing", "cannot import module 'no_such_module_xyz'"),
        ("behgraph.runtime.builtins:Nothing", "has no attribute 'Nothing'"),
        ("behgraph.runtime.builtins", "malformed target"),
        ("behgraph.runtime.builtins:np", "is not a class"),
        ("behgraph.runtime.registry:Registry", "not a behgraph.runtime.behaviour.Behaviour"),
    ],
)
def test_broken_targets_give_clear_errors(target: str, message: str) -> None:
    with pytest.raises(RegistryError, match=message.replace(".", r"\.").replace("(", r"\(")):
        Registry({"x.broken": target}, use_catalogs=False).resolve("x.broken")
