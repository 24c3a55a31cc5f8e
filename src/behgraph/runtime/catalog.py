"""Implementations shipped with the runtime itself (registered as the `builtin` catalog)."""

IMPLEMENTATIONS: dict[str, str] = {
    "builtin.constant": "behgraph.runtime.builtins:Constant",
    "builtin.relay": "behgraph.runtime.builtins:Relay",
}
