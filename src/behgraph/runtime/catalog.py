"""Implementations shipped with the runtime itself (registered as the `builtin` catalog)."""

IMPLEMENTATIONS: dict[str, str] = {}
