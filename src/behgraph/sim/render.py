"""Headless pictures of a run: stick-figure robot on its terrain, from a sequence of poses.

    from behgraph.sim.render import pose_of, render_animation, render_still

    poses = [pose_of(s, robot) for s in snapshots]    # or RobotPose(...) from a recording
    render_animation(poses, sim.geometry, "run.gif", title="graphs/lauron.beh · flat · seed 0")
    render_still(poses[-1], sim.geometry, "end.png", trail=poses)

The renderer reads only `RobotPose`: time, trunk pose, the joint points of each leg, the feet
and which of them are loaded. `pose_of` makes one from a simulator GroundTruth; a recording
that holds the trunk pose and the joint points (or the joint angles, through the kinematics)
makes the same, so a GIF can be drawn after the fact.

Matplotlib with the Agg canvas only (no pyplot, no display). The view follows the trunk and is
sized to the robot (its widest leg span over the run). A legend names the legs (left blue, right
red), the trunk, loaded (filled green) and lifted (hollow orange) feet and the trunk's path.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.animation import PillowWriter
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator
from mpl_toolkits.mplot3d.art3d import Poly3DCollection
from numpy.typing import NDArray

from behgraph.robot.config import LEG_COUNT, RobotConfig
from behgraph.robot.description import RobotDescription, default_robot, describe_config
from behgraph.sim.terrain import BASE_SIZE, GroundGeometry, TerrainBox
from behgraph.sim.world import GroundTruth

FloatArray = NDArray[np.float64]

VIEW_MARGIN = 0.06  # m around the robot's widest leg span
LEG_COLOURS = ("tab:blue", "tab:blue", "tab:blue", "tab:red", "tab:red", "tab:red")
# Box edges by corner index (corners ordered by the bits of x, y, z).
_BOX_EDGES = [(0, 1), (2, 3), (4, 5), (6, 7), (0, 2), (1, 3), (4, 6), (5, 7),
              (0, 4), (1, 5), (2, 6), (3, 7)]  # fmt: skip


@dataclass(frozen=True)
class RobotPose:
    """What one frame draws: the robot's pose at `time` (world frame, metres)."""

    time: float
    trunk_position: FloatArray  # (3,)
    trunk_rotation: FloatArray  # (3, 3), trunk frame -> world
    joint_points: FloatArray  # (6, k, 3): each leg's joints from the trunk out to the foot
    loaded: NDArray[np.bool_]  # (6,) the foot carries load
    trunk_contact: bool = False  # the trunk touches something

    @property
    def feet(self) -> FloatArray:
        return self.joint_points[:, -1, :]


def pose_of(snapshot: GroundTruth, robot: RobotConfig | None = None) -> RobotPose:
    """A simulator snapshot as a pose; a foot is loaded above the contact threshold."""
    threshold = (robot or RobotConfig()).sensors.contact_threshold
    return RobotPose(
        time=snapshot.time,
        trunk_position=snapshot.trunk_position,
        trunk_rotation=snapshot.trunk_rotation,
        joint_points=snapshot.joint_points,
        loaded=snapshot.foot_forces[:, 2] > threshold,
        trunk_contact=snapshot.trunk_contact,
    )


def view_z_limits(
    pose: RobotPose, robot: RobotDescription, half_width: float
) -> tuple[float, float]:
    """The view's z range: from 5 cm under the ground the robot stands on (its trunk height
    less the description's stance height) up to room for the trunk and a raised leg."""
    ground = float(pose.trunk_position[2]) - robot.stance_height
    return ground - 0.05, ground - 0.05 + _view_height(robot, half_width)


def _view_height(robot: RobotDescription, half_width: float) -> float:
    return max(robot.stance_height + 0.12, 0.6 * half_width)


def _described(robot: RobotDescription | RobotConfig | None) -> RobotDescription:
    if robot is None:
        return default_robot()
    return describe_config(robot) if isinstance(robot, RobotConfig) else robot


def view_half_width(poses: Sequence[RobotPose]) -> float:
    """Half the side of the square the view shows: the robot's widest reach from its trunk."""
    reach = max(float(np.abs(p.joint_points[..., :2] - p.trunk_position[:2]).max()) for p in poses)
    return reach + VIEW_MARGIN


def _box_corners(center: FloatArray, size: FloatArray, rotation: FloatArray) -> FloatArray:
    signs = np.array([[(i >> 0) & 1, (i >> 1) & 1, (i >> 2) & 1] for i in range(8)]) - 0.5
    return center + (signs * size) @ rotation.T


def _pitch_rotation(pitch: float) -> FloatArray:
    c, s = np.cos(pitch), np.sin(pitch)
    return np.array(((c, 0.0, s), (0.0, 1.0, 0.0), (-s, 0.0, c)))


Window = tuple[float, float, float, float]  # x0, x1, y0, y1


def _clipped_box(box: TerrainBox, window: Window) -> FloatArray | None:
    """Corners of the part of `box` inside the window (in x and y), or None if none is."""
    x0, x1, y0, y1 = window
    cos_pitch = np.cos(box.pitch)
    half = np.array(box.size) / 2
    center = np.array(box.center)
    low_x = max(-half[0], (x0 - center[0]) / cos_pitch)
    high_x = min(half[0], (x1 - center[0]) / cos_pitch)
    low_y, high_y = max(-half[1], y0 - center[1]), min(half[1], y1 - center[1])
    if low_x >= high_x or low_y >= high_y:
        return None
    rotation = _pitch_rotation(box.pitch)
    local_center = np.array(((low_x + high_x) / 2, (low_y + high_y) / 2, 0.0))
    size = np.array((high_x - low_x, high_y - low_y, box.size[2]))
    return _box_corners(center + rotation @ local_center, size, rotation)


def _terrain_faces(geometry: GroundGeometry, window: Window) -> list[FloatArray]:
    """The floor of the window and the top and side faces of every block inside it."""
    x0, x1, y0, y1 = window
    faces = [np.array(((x0, y0, 0.0), (x1, y0, 0.0), (x1, y1, 0.0), (x0, y1, 0.0)))]
    for box in geometry.boxes:
        if box.size[0] >= BASE_SIZE:
            continue
        corners = _clipped_box(box, window)
        if corners is None:
            continue
        for quad in ((0, 1, 5, 4), (2, 3, 7, 6), (0, 2, 6, 4), (1, 3, 7, 5), (4, 5, 7, 6)):
            faces.append(corners[list(quad)])
    return faces


class _Scene:
    """One figure, the terrain drawn once, robot artists updated per frame."""

    def __init__(
        self,
        geometry: GroundGeometry,
        robot: RobotDescription,
        size: tuple[float, float],
        half_width: float,
        title: str,
    ) -> None:
        self.robot = robot
        self.half_width = half_width
        self.height = _view_height(robot, half_width)
        self.figure = Figure(figsize=size)
        FigureCanvasAgg(self.figure)
        self.figure.subplots_adjust(left=0.0, right=1.0, bottom=0.02, top=0.9)
        self.geometry = geometry
        self.axes = self.figure.add_subplot(projection="3d", computed_zorder=False)
        self.axes.view_init(elev=24, azim=-62)
        self.terrain: Poly3DCollection | None = None
        self.axes.set_box_aspect((1.0, 1.0, self.height / (2 * half_width)), zoom=1.25)
        self.axes.set_xlabel("x (m)", labelpad=-6, fontsize=8)
        self.axes.set_ylabel("y (m)", labelpad=-6, fontsize=8)
        self.axes.set_zlabel("z (m)", labelpad=-6, fontsize=8)
        for axis in (self.axes.xaxis, self.axes.yaxis, self.axes.zaxis):
            axis.set_major_locator(MaxNLocator(3))  # tick labels are half the drawing time
            axis.set_tick_params(labelsize=7, pad=-2)
            axis.set_pane_color((1.0, 1.0, 1.0, 0.0))
        self.legs = [
            self.axes.plot([], [], [], "-o", color=colour, markersize=2, linewidth=2, zorder=3)[0]
            for colour in LEG_COLOURS
        ]
        self.trunk = [
            self.axes.plot([], [], [], color="k", linewidth=1.5, zorder=3)[0] for _ in _BOX_EDGES
        ]
        self.loaded = self.axes.plot([], [], [], "o", color="tab:green", markersize=6, zorder=4)[0]
        self.lifted = self.axes.plot([], [], [], "o", mfc="none", color="tab:orange", zorder=4)[0]
        self.trail = self.axes.plot([], [], [], color="tab:purple", linewidth=1, zorder=2)[0]
        if title:
            self.figure.suptitle(title, fontsize=11, fontweight="bold", y=0.985)
        self.title = self.figure.text(0.5, 0.905, "", ha="center", fontsize=9)
        self._legend()

    def _legend(self) -> None:
        handles = [
            self.legs[0],
            self.legs[LEG_COUNT - 1],
            self.trunk[0],
            self.loaded,
            self.lifted,
            self.trail,
        ]
        labels = ["left legs", "right legs", "trunk", "foot loaded", "foot lifted", "trunk path"]
        self.figure.legend(
            handles, labels, loc="upper left", fontsize=7, frameon=False,
            bbox_to_anchor=(0.0, 0.93),
        )  # fmt: skip

    def _draw_terrain(self, window: Window) -> None:
        if self.terrain is not None:
            self.terrain.remove()
        self.terrain = Poly3DCollection(
            _terrain_faces(self.geometry, window),
            facecolor="0.85",
            edgecolor="0.55",
            linewidth=0.3,
            zorder=1,
        )
        self.axes.add_collection3d(self.terrain)

    def draw(self, pose: RobotPose, trail: Sequence[RobotPose]) -> None:
        x, y, _ = pose.trunk_position
        w = self.half_width
        self._draw_terrain((x - w, x + w, y - w, y + w))
        for leg in range(LEG_COUNT):
            points = pose.joint_points[leg]
            self.legs[leg].set_data_3d(points[:, 0], points[:, 1], points[:, 2])
        corners = _box_corners(
            pose.trunk_position, np.array(self.robot.trunk_size), pose.trunk_rotation
        )
        for line, (a, b) in zip(self.trunk, _BOX_EDGES, strict=True):
            line.set_data_3d(*corners[[a, b]].T)
        loaded = pose.loaded
        feet = pose.feet
        self.loaded.set_data_3d(*feet[loaded].T)
        self.lifted.set_data_3d(*feet[~loaded].T)
        path = np.array([s.trunk_position for s in trail]) if trail else np.zeros((0, 3))
        inside = (np.abs(path[:, 0] - x) < w) & (np.abs(path[:, 1] - y) < w)
        self.trail.set_data_3d(path[inside, 0], path[inside, 1], np.full(inside.sum(), 0.001))
        self.axes.set_xlim(x - w, x + w)
        self.axes.set_ylim(y - w, y + w)
        self.axes.set_zlim(*view_z_limits(pose, self.robot, self.half_width))
        flags = "   TRUNK CONTACT" if pose.trunk_contact else ""
        self.title.set_text(f"t = {pose.time:5.2f} s{flags}")


def _frame_indices(count: int, max_frames: int) -> list[int]:
    if count <= max_frames:
        return list(range(count))
    return sorted({round(i) for i in np.linspace(0, count - 1, max_frames)})


def render_animation(
    poses: Sequence[RobotPose],
    geometry: GroundGeometry,
    path: str | Path,
    *,
    robot: RobotDescription | RobotConfig | None = None,
    title: str = "",
    fps: int = 10,
    max_frames: int = 80,
    size: tuple[float, float] = (6.0, 4.5),
    dpi: int = 100,
) -> Path:
    """Write a GIF of the poses (evenly subsampled to at most `max_frames`); its path.
    `title` heads every frame (e.g. the graph, terrain and seed)."""
    if not poses:
        raise ValueError("render_animation: no poses to draw")
    path = Path(path)
    scene = _Scene(geometry, _described(robot), size, view_half_width(poses), title)
    writer = PillowWriter(fps=fps)
    with writer.saving(scene.figure, str(path), dpi):
        for index in _frame_indices(len(poses), max_frames):
            scene.draw(poses[index], poses[: index + 1])
            writer.grab_frame()
    return path


def render_still(
    pose: RobotPose,
    geometry: GroundGeometry,
    path: str | Path,
    *,
    trail: Sequence[RobotPose] = (),
    robot: RobotDescription | RobotConfig | None = None,
    title: str = "",
    size: tuple[float, float] = (6.0, 4.5),
    dpi: int = 100,
) -> Path:
    """Write one PNG frame of `pose` (with the trunk's path from `trail`); its path."""
    path = Path(path)
    scene = _Scene(geometry, _described(robot), size, view_half_width([pose]), title)
    scene.draw(pose, trail)
    scene.figure.savefig(path, dpi=dpi)
    return path
