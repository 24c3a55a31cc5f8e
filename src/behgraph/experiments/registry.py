"""The experiments `beh experiment` knows, by name, in report order."""

from __future__ import annotations

import importlib

from behgraph.experiments.base import Experiment

NAMES = ("rotation", "tripod", "terrain", "turn", "obstacle", "ramp", "compare")


def experiment(name: str) -> Experiment:
    """The experiment called `name` (KeyError if unknown)."""
    if name not in NAMES:
        raise KeyError(name)
    return importlib.import_module(f"behgraph.experiments.{name}").EXPERIMENT
