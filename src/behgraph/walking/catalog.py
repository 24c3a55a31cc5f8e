"""Implementations of the walk controller's behaviours (registered as the `walking` catalog)."""

IMPLEMENTATIONS: dict[str, str] = {}
