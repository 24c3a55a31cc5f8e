"""behgraph: a declarative language for robot behaviour graphs, its compiler and its runtime."""

__version__ = "0.1.0"


def __getattr__(name: str) -> object:
    """Lazy exports: `import behgraph` stays cheap."""
    if name == "load_recording":  # a recording as a pandas DataFrame
        from behgraph.runtime.recording_table import load_frame

        return load_frame
    raise AttributeError(f"module 'behgraph' has no attribute {name!r}")
