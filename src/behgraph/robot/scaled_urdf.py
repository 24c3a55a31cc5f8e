"""A robot of another size from a URDF file: every origin, box size and cylinder/sphere
radius/length multiplied by one factor (masses and inertias kept). The controller's "other
robots" measurements and tests walk LAURON III scaled this way (docs/controller.md)."""

from __future__ import annotations

import re
from pathlib import Path

SCALED_ATTRIBUTES = (r"<origin xyz=", r"<box size=", r"(?:radius|length)=")


def scaled_urdf_text(text: str, factor: float) -> str:
    """`text` (a URDF document) with every scaled attribute's numbers multiplied by `factor`."""

    def scale(match: re.Match[str]) -> str:
        numbers = re.sub(r"[-+0-9.eE]+", lambda n: repr(float(n.group(0)) * factor), match[2])
        return f'{match[1]}{numbers}"'

    for attribute in SCALED_ATTRIBUTES:
        text = re.sub(rf'({attribute}")([^"]*)"', scale, text)
    return text


def write_scaled_urdf(source: Path, factor: float, directory: Path) -> Path:
    """`source` scaled by `factor`, written to `directory` as `<stem>_x<factor>.urdf`."""
    path = directory / f"{source.stem}_x{factor:g}.urdf"
    path.write_text(scaled_urdf_text(source.read_text(), factor))
    return path
