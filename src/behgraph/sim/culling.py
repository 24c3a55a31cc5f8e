"""Terrain boxes far from the robot kept out of the physics collision group.

DART's detector tests every pair of objects of the constraint solver's collision group (its
filter drops ground–ground and robot–robot pairs, but only after enumerating them), so a field of
160 blocks makes collision detection cost more than the dynamics. Only the boxes whose horizontal
extent comes within `margin` of the robot's can be touched before the next update; the others are
taken out of the group, and put back when the robot approaches.

The group is rebuilt in the order DART had it (ground boxes in index order, then the robot's
shapes), so the contacts come out in the same order and the run is bit-identical to one without
culling (tests/test_sim_culling.py). A holder group keeps every collision object alive while it
is out of the solver's group, so the same DART objects come back (the contact reader caches them).
The IR sensors' ray casts are culled the same way (`RayCulling`): each ray casts against a group
of only the boxes its segment's horizontal bounding rectangle overlaps, which holds every box
the ray can hit, so the ranges are the same as against the whole terrain.
"""

from __future__ import annotations

import math

import dartpy as dart
import numpy as np
from numpy.typing import NDArray

from behgraph.sim.terrain import GroundGeometry, TerrainBox

FloatArray = NDArray[np.float64]

CULL_MIN_BOXES = 16  # fewer boxes than this: culling gains nothing, the group stays whole
UPDATE_PERIOD = 0.01  # s of simulated time between updates of the near set
MARGIN = 0.05  # m: covers 5 m/s of any robot point over UPDATE_PERIOD
RAY_MARGIN = 0.1  # m: how far a ray may move before its group is recomputed


def update_every(time_step: float) -> int:
    """Physics steps between updates of the near set: UPDATE_PERIOD at this time step."""
    return max(1, round(UPDATE_PERIOD / time_step))


class TerrainBoxes:
    """The ground's box shapes (in DART's order) and their horizontal extents."""

    def __init__(self, ground: dart.dynamics.Skeleton, geometry: GroundGeometry) -> None:
        body = ground.getBodyNode(0)
        self.shapes = [body.getShapeNode(i) for i in range(body.getNumShapeNodes())]
        extents = np.array([_horizontal_extent(box) for box in geometry.boxes])
        self._x_low, self._y_low = extents[:, 0, 0].copy(), extents[:, 0, 1].copy()
        self._x_high, self._y_high = extents[:, 1, 0].copy(), extents[:, 1, 1].copy()

    def overlapping(
        self, x_low: float, x_high: float, y_low: float, y_high: float
    ) -> NDArray[np.bool_]:
        """Which boxes' extents overlap the rectangle (borders included)."""
        near = (self._x_low <= x_high) & (self._x_high >= x_low)
        near &= (self._y_low <= y_high) & (self._y_high >= y_low)
        return near


def _refill(
    group: dart.collision.CollisionGroup,
    boxes: TerrainBoxes,
    near: NDArray[np.bool_],
    then: list[dart.dynamics.ShapeNode],
) -> None:
    """The near boxes in index order, then `then`: the order DART's own group had."""
    group.removeAllShapeFrames()
    for index in np.flatnonzero(near):
        group.addShapeFrame(boxes.shapes[index])
    for shape in then:
        group.addShapeFrame(shape)


class GroundCulling:
    """Keeps the solver's collision group to the ground boxes near the robot."""

    def __init__(
        self,
        world: dart.simulation.World,
        ground: dart.dynamics.Skeleton,
        robot: dart.dynamics.Skeleton,
        boxes: TerrainBoxes,
        margin: float = MARGIN,
    ) -> None:
        self._group = world.getConstraintSolver().getCollisionGroup()
        self._robot_shapes = _collision_shapes(robot)
        self._boxes = boxes
        self._holder = world.getCollisionDetector().createCollisionGroup()
        self._holder.addShapeFramesOf(ground)
        self._holder.addShapeFramesOf(robot)
        bodies, radii = _robot_bounds(robot)
        self._reaches = [(b, float(r) + margin) for b, r in zip(bodies, radii, strict=True)]
        self._near = np.ones(len(boxes.shapes), dtype=bool)

    @property
    def near_count(self) -> int:
        """How many ground boxes are in the collision group now."""
        return int(self._near.sum())

    @property
    def near_boxes(self) -> list[int]:
        """Indices (into the terrain geometry's boxes) of the boxes in the group now."""
        return [int(i) for i in np.flatnonzero(self._near)]

    def update(self) -> None:
        """Recompute the near set; rebuild the group if it changed."""
        near = self._boxes.overlapping(*self._robot_extent())
        if np.array_equal(near, self._near):
            return
        _refill(self._group, self._boxes, near, self._robot_shapes)
        self._near = near

    def _robot_extent(self) -> tuple[float, float, float, float]:
        """x low, x high, y low, y high of every robot collision shape, widened by the margin.

        Plain floats: numpy's per-call overhead dominates on thirteen 2-vectors.
        """
        x_low = y_low = math.inf
        x_high = y_high = -math.inf
        for body, reach in self._reaches:
            x, y, _ = body.getCOM().tolist()
            x_low, x_high = min(x_low, x - reach), max(x_high, x + reach)
            y_low, y_high = min(y_low, y - reach), max(y_high, y + reach)
        return x_low, x_high, y_low, y_high


class RayCulling:
    """A collision group for one ray sensor: the boxes near its segment's rectangle.

    The group holds the boxes overlapping the segment's horizontal bounding rectangle widened
    by RAY_MARGIN, and is kept while later segments stay inside that widened rectangle: it then
    still holds every box they can hit. The shapes stay alive in the environment group.
    """

    def __init__(self, detector: dart.collision.CollisionDetector, boxes: TerrainBoxes) -> None:
        self._group = detector.createCollisionGroup()
        self._boxes = boxes
        self._near = np.zeros(len(boxes.shapes), dtype=bool)
        self._rectangle = (math.inf, -math.inf, math.inf, -math.inf)  # x low/high, y low/high

    def group_for(self, start: list[float], end: list[float]) -> dart.collision.CollisionGroup:
        x_low, x_high = min(start[0], end[0]), max(start[0], end[0])
        y_low, y_high = min(start[1], end[1]), max(start[1], end[1])
        kept_x_low, kept_x_high, kept_y_low, kept_y_high = self._rectangle
        inside_x = kept_x_low <= x_low and x_high <= kept_x_high
        if inside_x and kept_y_low <= y_low and y_high <= kept_y_high:
            return self._group
        m = RAY_MARGIN
        self._rectangle = (x_low - m, x_high + m, y_low - m, y_high + m)
        near = self._boxes.overlapping(*self._rectangle)
        if not np.array_equal(near, self._near):
            _refill(self._group, self._boxes, near, [])
            self._near = near
        return self._group


def _collision_shapes(skeleton: dart.dynamics.Skeleton) -> list[dart.dynamics.ShapeNode]:
    """The skeleton's collision shapes, body by body, in DART's order."""
    shapes = []
    for index in range(skeleton.getNumBodyNodes()):
        body = skeleton.getBodyNode(index)
        for s in range(body.getNumShapeNodes()):
            node = body.getShapeNode(s)
            if node.hasCollisionAspect():
                shapes.append(node)
    return shapes


def _robot_bounds(
    robot: dart.dynamics.Skeleton,
) -> tuple[list[dart.dynamics.BodyNode], FloatArray]:
    """The bodies with collision shapes, and the radius of a sphere about each one's centre of
    mass that holds all its collision shapes (a centre of mass is the cheapest point to read)."""
    bodies, radii = [], []
    for index in range(robot.getNumBodyNodes()):
        body = robot.getBodyNode(index)
        corners = []
        for s in range(body.getNumShapeNodes()):
            node = body.getShapeNode(s)
            if not node.hasCollisionAspect():
                continue
            box = node.getShape().getBoundingBox()
            transform = node.getRelativeTransform().matrix()
            for corner in _corners(box.getMin(), box.getMax()):
                corners.append(transform[:3, :3] @ corner + transform[:3, 3])
        if not corners:
            continue
        points = np.array(corners)
        bodies.append(body)
        radii.append(float(np.linalg.norm(points - body.getLocalCOM(), axis=1).max()))
    return bodies, np.array(radii)


def _corners(low: FloatArray, high: FloatArray) -> list[FloatArray]:
    return [
        np.array((x, y, z))
        for x in (low[0], high[0])
        for y in (low[1], high[1])
        for z in (low[2], high[2])
    ]


def _horizontal_extent(box: TerrainBox) -> FloatArray:
    """(2, 2): low (x, y) and high (x, y) of a terrain box, its pitch included."""
    c, s = abs(np.cos(box.pitch)), abs(np.sin(box.pitch))
    half_x = (box.size[0] * c + box.size[2] * s) / 2
    half_y = box.size[1] / 2
    centre = np.array(box.center[:2])
    half = np.array((half_x, half_y))
    return np.array((centre - half, centre + half))
