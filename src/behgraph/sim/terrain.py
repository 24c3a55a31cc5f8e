"""Terrains: flat, rough (a seeded field of blocks), ramp, single obstacle.

A terrain is a pydantic model (so a run's options serialise and validate); `geometry(seed)` turns
it into a list of boxes and a height function, deterministic in the seed. `build_ground` puts all
boxes into one static DART body: shapes of one body are never tested against each other, which
keeps terrains of hundreds of blocks cheap (docs/simulation-notes.md).

The ground's top surface is z = 0 everywhere except where the terrain says otherwise; the robot
starts at the origin facing +x, so "distance" parameters are measured from its start along +x.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Annotated, Literal

import dartpy as dart
import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict, Field

FloatArray = NDArray[np.float64]

BASE_SIZE = 20.0  # m, the flat floor under every terrain
BASE_THICKNESS = 0.1
BLOCK_DEPTH = 0.1  # m, how far blocks reach below z = 0
RAMP_PLATEAU = 4.0  # m, the flat top after a ramp (40 s of climbing stay on it)


@dataclass(frozen=True)
class TerrainBox:
    """A box of the ground: centre (world), size, rotation about the world y axis (rad)."""

    center: tuple[float, float, float]
    size: tuple[float, float, float]
    pitch: float = 0.0


@dataclass
class GroundGeometry:
    boxes: list[TerrainBox] = field(default_factory=list)


class _Terrain(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    def geometry(self, seed: int) -> GroundGeometry:
        return GroundGeometry([_base_box()])

    def height_at(self, x: float, y: float, seed: int) -> float:
        """Height of the ground's top surface at (x, y)."""
        return 0.0

    def foot_rest_height(self, x: float, y: float, radius: float, seed: int) -> float:
        """Height of the centre of a sphere of `radius` resting on the ground above (x, y)."""
        return self.height_at(x, y, seed) + radius

    @property
    def preferred_detector(self) -> str:
        """The collision detector that is fastest here and supports ray casts."""
        return "dart"


class FlatTerrain(_Terrain):
    kind: Literal["flat"] = "flat"


class RoughTerrain(_Terrain):
    """A field of square blocks with seeded heights uniform in [0, height_range]."""

    kind: Literal["rough"] = "rough"
    height_range: float = Field(0.04, ge=0, le=0.3, description="m")
    cell_size: float = Field(0.15, ge=0.03, le=2.0, description="m")
    start_x: float = Field(-0.5, description="rear edge of the field (m)")
    length: float = Field(3.0, gt=0, description="extent along x (m)")
    width: float = Field(1.2, gt=0, description="extent along y, centred on y = 0 (m)")

    def _cells(self) -> tuple[int, int]:
        return (
            max(1, round(self.length / self.cell_size)),
            max(1, round(self.width / self.cell_size)),
        )

    def heights(self, seed: int) -> FloatArray:
        """(nx, ny) block heights, deterministic in the seed (read-only, cached)."""
        return _block_heights(self.height_range, self._cells(), seed)

    def geometry(self, seed: int) -> GroundGeometry:
        heights = self.heights(seed)
        boxes = [_base_box()]
        c = self.cell_size
        y0 = -self._cells()[1] * c / 2
        for (i, j), h in np.ndenumerate(heights):
            top = float(h)
            boxes.append(
                TerrainBox(
                    center=(
                        self.start_x + (i + 0.5) * c,
                        y0 + (j + 0.5) * c,
                        (top - BLOCK_DEPTH) / 2,
                    ),
                    size=(c, c, top + BLOCK_DEPTH),
                )
            )
        return GroundGeometry(boxes)

    def foot_rest_height(self, x: float, y: float, radius: float, seed: int) -> float:
        """Exact for block tops: the sphere may rest on the edge of a higher neighbour."""
        nx, ny = self._cells()
        c = self.cell_size
        heights = self.heights(seed)
        rest = radius  # the floor around the field
        i0 = math.floor((x - radius - self.start_x) / c)
        j0 = math.floor((y - radius + ny * c / 2) / c)
        for i in range(max(i0, 0), min(i0 + 2 + int(2 * radius / c), nx)):
            for j in range(max(j0, 0), min(j0 + 2 + int(2 * radius / c), ny)):
                x_low = self.start_x + i * c
                y_low = -ny * c / 2 + j * c
                dx = max(x_low - x, 0.0, x - x_low - c)
                dy = max(y_low - y, 0.0, y - y_low - c)
                d2 = dx * dx + dy * dy
                if d2 < radius * radius:
                    rest = max(rest, float(heights[i, j]) + math.sqrt(radius * radius - d2))
        return rest

    def height_at(self, x: float, y: float, seed: int) -> float:
        nx, ny = self._cells()
        i = math.floor((x - self.start_x) / self.cell_size)
        j = math.floor((y + ny * self.cell_size / 2) / self.cell_size)
        if 0 <= i < nx and 0 <= j < ny:
            return max(0.0, float(self.heights(seed)[i, j]))
        return 0.0

    @property
    def preferred_detector(self) -> str:
        # Bullet is ~30 % faster here but its contacts sit up to ~0.7 mm off the block tops
        # near edges, enough to unload most feet of a stiff robot (docs/robot.md).
        return "dart"


class RampTerrain(_Terrain):
    """Flat until `start`, then a slope of `angle_deg` rising along +x, then a plateau.

    `descending`: the robot starts on a plateau as high as the slope's rise (it reaches back
    `RAMP_PLATEAU` behind `start`), and the slope goes down along +x to the floor.
    """

    kind: Literal["ramp"] = "ramp"
    angle_deg: float = Field(10.0, gt=0, lt=45)
    start: float = Field(0.6, description="x of the top (descending) or foot of the ramp (m)")
    length: float = Field(2.0, gt=0, description="horizontal length of the slope (m)")
    width: float = Field(2.0, gt=0, description="m")
    descending: bool = Field(False, description="down the slope along +x instead of up")

    @property
    def rise(self) -> float:
        return self.length * math.tan(math.radians(self.angle_deg))

    def geometry(self, seed: int) -> GroundGeometry:
        theta = math.radians(self.angle_deg)
        slope = self.length / math.cos(theta)
        thickness = 0.1
        rise = self.rise
        sign = -1.0 if self.descending else 1.0
        top_mid = np.array((self.start + self.length / 2, 0.0, rise / 2))
        normal = np.array((-sign * math.sin(theta), 0.0, math.cos(theta)))
        center = top_mid - thickness / 2 * normal
        plateau = RAMP_PLATEAU
        plateau_x = (
            self.start - plateau / 2 if self.descending else self.start + self.length + plateau / 2
        )
        return GroundGeometry(
            [
                _base_box(),
                TerrainBox(tuple(center), (slope, self.width, thickness), pitch=-sign * theta),
                TerrainBox(
                    (plateau_x, 0.0, (rise - BLOCK_DEPTH) / 2),
                    (plateau, self.width, rise + BLOCK_DEPTH),
                ),
            ]
        )

    def height_at(self, x: float, y: float, seed: int) -> float:
        if abs(y) > self.width / 2:
            return 0.0
        rise, tan = self.rise, math.tan(math.radians(self.angle_deg))
        if self.descending:
            if self.start - RAMP_PLATEAU <= x <= self.start:
                return rise
            if self.start < x < self.start + self.length:
                return rise - (x - self.start) * tan
            return 0.0
        if x <= self.start:
            return 0.0
        if x >= self.start + self.length:
            return rise if x <= self.start + self.length + RAMP_PLATEAU else 0.0
        return (x - self.start) * tan


class ObstacleTerrain(_Terrain):
    """Flat ground with one box across the path: near face at x = distance."""

    kind: Literal["obstacle"] = "obstacle"
    height: float = Field(0.06, gt=0, le=0.5, description="m")
    distance: float = Field(0.5, description="x of the near face (m)")
    depth: float = Field(0.2, gt=0, description="extent along x (m)")
    width: float = Field(1.0, gt=0, description="extent along y (m)")

    def geometry(self, seed: int) -> GroundGeometry:
        return GroundGeometry(
            [
                _base_box(),
                TerrainBox(
                    (self.distance + self.depth / 2, 0.0, (self.height - BLOCK_DEPTH) / 2),
                    (self.depth, self.width, self.height + BLOCK_DEPTH),
                ),
            ]
        )

    def height_at(self, x: float, y: float, seed: int) -> float:
        inside = self.distance <= x <= self.distance + self.depth and abs(y) <= self.width / 2
        return self.height if inside else 0.0


Terrain = Annotated[
    FlatTerrain | RoughTerrain | RampTerrain | ObstacleTerrain, Field(discriminator="kind")
]
TERRAIN_KINDS: dict[str, type[_Terrain]] = {
    "flat": FlatTerrain,
    "rough": RoughTerrain,
    "ramp": RampTerrain,
    "obstacle": ObstacleTerrain,
}


def make_terrain(kind: str, **parameters: float) -> Terrain:
    """A terrain by name, e.g. make_terrain("ramp", angle_deg=15); ValueError if unknown."""
    if kind not in TERRAIN_KINDS:
        raise ValueError(f"unknown terrain {kind!r}; choose one of {', '.join(TERRAIN_KINDS)}")
    return TERRAIN_KINDS[kind](**parameters)  # type: ignore[return-value]


@lru_cache(maxsize=16)
def _block_heights(height_range: float, cells: tuple[int, int], seed: int) -> FloatArray:
    heights = np.random.default_rng(seed).uniform(0.0, height_range, size=cells)
    heights.flags.writeable = False
    return heights


def _base_box() -> TerrainBox:
    return TerrainBox((0.0, 0.0, -BASE_THICKNESS / 2), (BASE_SIZE, BASE_SIZE, BASE_THICKNESS))


def _box_transform(box: TerrainBox) -> dart.math.Isometry3:
    transform = dart.math.Isometry3()
    c, s = math.cos(box.pitch), math.sin(box.pitch)
    transform.set_rotation(np.array(((c, 0.0, s), (0.0, 1.0, 0.0), (-s, 0.0, c))))
    transform.set_translation(np.array(box.center, dtype=float))
    return transform


def build_ground(
    geometry: GroundGeometry, friction: float, restitution: float = 0.0
) -> dart.dynamics.Skeleton:
    """One static (immobile) skeleton with one body holding every box of the terrain."""
    ground = dart.dynamics.Skeleton("ground")
    _, body = ground.createWeldJointAndBodyNodePair()
    body.setName("ground")
    ground.setMobile(False)  # welded to the world anyway; World.step then skips it
    for index, box in enumerate(geometry.boxes):
        node = body.createShapeNode(dart.dynamics.BoxShape(np.array(box.size, dtype=float)))
        node.setName(f"ground_box_{index}")
        node.setRelativeTransform(_box_transform(box))
        node.createVisualAspect()
        node.createCollisionAspect()
        dynamics = node.createDynamicsAspect()
        dynamics.setFrictionCoeff(friction)
        dynamics.setRestitutionCoeff(restitution)
    return ground
