"""Authoring tools for .beh files: drawing graphs, formatting source, syntax highlighting."""
