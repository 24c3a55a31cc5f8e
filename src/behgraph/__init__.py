"""behgraph: a declarative language for robot behaviour graphs, its compiler and its runtime."""

__version__ = "0.1.0"
