"""Running Graphviz's `dot` to turn DOT text into SVG or PNG.

DOT itself needs nothing; images need the `dot` program (Debian/Ubuntu: `apt install graphviz`,
macOS: `brew install graphviz`). Its absence is a clear GraphvizMissing error, never a traceback.
"""

from __future__ import annotations

import shutil
import subprocess

IMAGE_FORMATS = ("svg", "png")
TIMEOUT_SECONDS = 60


class GraphvizMissing(RuntimeError):
    """The `dot` program is not installed (or not on PATH)."""

    def __init__(self, output_format: str) -> None:
        super().__init__(
            f"rendering {output_format.upper()} needs Graphviz's `dot` program, which is not on "
            "PATH; install Graphviz (Debian/Ubuntu: `sudo apt install graphviz`, macOS: "
            "`brew install graphviz`), or write DOT (`-o graph.dot`) or the HTML page, which needs "
            "no Graphviz (`-o graph.html`)"
        )


class GraphvizFailed(RuntimeError):
    """`dot` ran but reported an error."""


def find_dot() -> str | None:
    return shutil.which("dot")


def render(dot_text: str, output_format: str) -> bytes:
    """DOT text -> image bytes in `output_format` ("svg" or "png")."""
    if output_format not in IMAGE_FORMATS:
        raise ValueError(f"unknown image format {output_format!r}")
    program = find_dot()
    if program is None:
        raise GraphvizMissing(output_format)
    try:
        completed = subprocess.run(
            [program, f"-T{output_format}"],
            input=dot_text.encode("utf-8"),
            capture_output=True,
            timeout=TIMEOUT_SECONDS,
            check=False,
        )
    except subprocess.TimeoutExpired:
        raise GraphvizFailed(f"`dot` took longer than {TIMEOUT_SECONDS} s") from None
    if completed.returncode != 0:
        message = completed.stderr.decode("utf-8", "replace").strip()
        raise GraphvizFailed(f"`dot` failed: {message}")
    return completed.stdout
