"""The six legs of a URDF model: found from the base outwards, checked, ordered, read.

The base is the root link together with every link fixed to it. A leg starts at each movable
joint whose parent is in the base and follows the chain outwards: each joint moves its child
link and the links fixed to that child (one *segment*); the chain ends at a segment without a
movable child joint. The foot is a named link (the robot TOML's `[feet] links`) or the chain's
leaf; the foot point is the centre of the foot link's sphere collision, or the link's origin
with a sphere of `[feet] radius`.

Refused, with a message naming what was found: a count of legs other than six, a leg with a
number of revolute joints other than three, a prismatic, planar or floating joint in a leg, a
branching leg, a foot that is not at the end of a leg, six legs that are not three left (+y)
and three right. Legs are ordered L1 L2 L3 (left, front to back) then R1 R2 R3 by the position
of their first joint (its y, then x). `LEGS_PER_SIDE` and the checks are the only places that
say "six": other leg counts need those and the port arrays (a later issue).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from behgraph.robot.config import JOINTS_PER_LEG, LEG_COUNT, LEG_NAMES
from behgraph.robot.description import LegLinks
from behgraph.robot.leg_chain import LegChain
from behgraph.robot.urdf import Joint, UrdfError, UrdfModel, collision_spheres

FloatArray = NDArray[np.float64]

LEGS_PER_SIDE = LEG_COUNT // 2
REVOLUTE = ("revolute", "continuous")


@dataclass(frozen=True)
class FoundLegs:
    chains: tuple[LegChain, ...]
    links: tuple[LegLinks, ...]
    base_links: tuple[str, ...]
    packages: dict[str, Path]
    foot_radius: float
    trunk_size: tuple[float, float, float]
    trunk_mass: float


@dataclass
class _RawLeg:
    joints: list[Joint]
    segments: list[list[str]]  # links of each segment
    placements: list[dict[str, FloatArray]]  # per segment: link -> frame in the segment's frame
    mount: FloatArray  # first joint's origin in the base frame


def _rigid_group(model: UrdfModel, link: str) -> dict[str, FloatArray]:
    """`link` and every link fixed to it (downwards), each with its frame in `link`'s frame."""
    group = {link: np.eye(4)}
    pending = [link]
    while pending:
        parent = pending.pop()
        for joint in model.child_joints(parent):
            if joint.kind == "fixed":
                group[joint.child] = group[parent] @ joint.origin
                pending.append(joint.child)
    return group


def _movable_children(model: UrdfModel, group: dict[str, FloatArray]) -> list[Joint]:
    return [j for link in group for j in model.child_joints(link) if j.kind != "fixed"]


def find_legs(
    model: UrdfModel, foot_links: tuple[str, ...] | None, foot_radius: float | None
) -> FoundLegs:
    base = _rigid_group(model, model.root)
    starts = _movable_children(model, base)
    where = f"{model.path}"
    if len(starts) != LEG_COUNT:
        names = ", ".join(repr(j.name) for j in starts) or "none"
        raise UrdfError(
            f"{where}: found {len(starts)} legs (movable joints on the base link "
            f"{model.root!r}: {names}); a hexapod has {LEG_COUNT}"
        )
    raw = [_follow(model, base, joint, number, where) for number, joint in enumerate(starts, 1)]
    _check_masses(model, base, raw, where)
    feet = _feet(model, raw, foot_links, foot_radius, where)
    order = _order(raw, where)
    chains, links = [], []
    for slot, index in enumerate(order):
        leg, (foot_link, point, has_shape, radius) = raw[index], feet[index]
        chains.append(_chain(LEG_NAMES[slot], leg, foot_link, point, radius, base))
        links.append(
            LegLinks(
                segments=tuple(tuple(s) for s in leg.segments),
                foot_link=foot_link,
                foot_point=point,
                foot_shape=has_shape,
            )
        )
    radii = [chain.foot_radius for chain in chains]
    size, mass = _trunk_extent(model, base, chains)
    return FoundLegs(
        chains=tuple(chains),
        links=tuple(links),
        base_links=tuple(base),
        packages=dict(model.packages),
        foot_radius=max(radii),
        trunk_size=size,
        trunk_mass=mass,
    )


def _massless(model: UrdfModel, links: list[str]) -> bool:
    """No mass: every link gives an <inertial> of mass 0 (one without gets 1 g in the sim)."""
    return all(model.links[link].inertial and model.links[link].mass == 0 for link in links)


def _check_masses(
    model: UrdfModel, base: dict[str, FloatArray], legs: list[_RawLeg], where: str
) -> None:
    """A trunk and every joint's moved links need mass: DART cannot accelerate nothing."""
    if _massless(model, list(base)):
        raise UrdfError(
            f"{where}: the trunk (links {', '.join(base)}) has no mass; give it a positive "
            "<inertial><mass value=..>"
        )
    for leg in legs:
        for index, joint in enumerate(leg.joints):
            moved = [link for segment in leg.segments[index:] for link in segment]
            if _massless(model, moved):
                raise UrdfError(
                    f"{where}:{joint.line}: joint {joint.name!r} moves no mass (links "
                    f"{', '.join(moved)}); give one of them a positive <inertial><mass value=..>"
                )


def _follow(
    model: UrdfModel, base: dict[str, FloatArray], first: Joint, number: int, where: str
) -> _RawLeg:
    joints, segments, placements = [], [], []
    joint: Joint | None = first
    while joint is not None:
        if joint.kind not in REVOLUTE:
            raise UrdfError(
                f"{where}: leg {number} (from joint {first.name!r}): joint {joint.name!r} is "
                f"{joint.kind}; legs are chains of revolute joints"
            )
        joints.append(joint)
        group = _rigid_group(model, joint.child)
        segments.append(list(group))
        placements.append(group)
        following = _movable_children(model, group)
        if len(following) > 1:
            names = ", ".join(repr(j.name) for j in following)
            raise UrdfError(
                f"{where}: leg {number} (from joint {first.name!r}) branches after joint "
                f"{joint.name!r} into {names}; a leg is one chain"
            )
        joint = following[0] if following else None
    if len(joints) != JOINTS_PER_LEG:
        names = ", ".join(j.name for j in joints)
        raise UrdfError(
            f"{where}: leg {number} has {len(joints)} revolute joint"
            f"{'s' if len(joints) != 1 else ''}: {names} (from the base outwards); each leg "
            f"needs {JOINTS_PER_LEG}"
        )
    mount = (base[first.parent] @ first.origin)[:3, 3]
    return _RawLeg(joints, segments, placements, mount)


def _feet(
    model: UrdfModel,
    legs: list[_RawLeg],
    foot_links: tuple[str, ...] | None,
    foot_radius: float | None,
    where: str,
) -> list[tuple[str, FloatArray, bool, float]]:
    """Per leg: foot link, foot point in that link, whether it has the sphere, the radius."""
    if foot_links is not None:
        if len(foot_links) != LEG_COUNT:
            raise UrdfError(
                f"{where}: [feet] links: found {len(foot_links)} feet "
                f"({', '.join(foot_links)}); a hexapod has {LEG_COUNT}"
            )
        for name in foot_links:
            if name not in model.links:
                raise UrdfError(f"{where}: [feet] links: no link {name!r} in the URDF")
    result = []
    for number, leg in enumerate(legs, 1):
        last = leg.placements[-1]
        if foot_links is not None:
            named = [name for name in foot_links if name in last]
            if len(named) != 1:
                raise UrdfError(
                    f"{where}: leg {number} (from joint {leg.joints[0].name!r}): "
                    f"{'no' if not named else len(named)} of the [feet] links "
                    f"{'is' if not named else 'are'} on its last link "
                    f"({', '.join(last)})"
                )
            foot = named[0]
        else:
            foot = _leaf(model, last, leg, number, where)
        spheres = collision_spheres(model.links[foot])
        if spheres:
            result.append((foot, spheres[0].origin[:3, 3].copy(), True, spheres[0].size[0]))
        elif foot_radius is not None:
            result.append((foot, np.zeros(3), False, foot_radius))
        else:
            raise UrdfError(
                f"{where}: leg {number}: foot link {foot!r} has no sphere collision; give it "
                "one in the URDF, or set [feet] radius in a robot TOML"
            )
    return result


def _leaf(
    model: UrdfModel, group: dict[str, FloatArray], leg: _RawLeg, number: int, where: str
) -> str:
    leaves = [link for link in group if not model.child_joints(link)]
    with_sphere = [link for link in leaves if collision_spheres(model.links[link])]
    candidates = with_sphere or leaves
    if len(candidates) != 1:
        raise UrdfError(
            f"{where}: leg {number} (from joint {leg.joints[0].name!r}) ends in "
            f"{len(candidates)} leaf links ({', '.join(candidates)}); name its foot in "
            "[feet] links of a robot TOML"
        )
    return candidates[0]


def _order(legs: list[_RawLeg], where: str) -> list[int]:
    """Leg indices in the order L1 L2 L3 R1 R2 R3 (left +y, front to back by x)."""
    left = [i for i, leg in enumerate(legs) if leg.mount[1] > 1e-9]
    right = [i for i, leg in enumerate(legs) if leg.mount[1] < -1e-9]
    if len(left) != LEGS_PER_SIDE or len(right) != LEGS_PER_SIDE:
        centre = len(legs) - len(left) - len(right)
        raise UrdfError(
            f"{where}: found {len(left)} legs on the left (+y), {len(right)} on the right"
            f"{f' and {centre} on the centre line' if centre else ''} (by the position of "
            f"their first joint); a hexapod has {LEGS_PER_SIDE} on each side"
        )
    by_x = sorted(left, key=lambda i: -legs[i].mount[0]) + sorted(
        right, key=lambda i: -legs[i].mount[0]
    )
    return by_x


def _chain(
    name: str,
    leg: _RawLeg,
    foot_link: str,
    foot_point: FloatArray,
    foot_radius: float,
    base: dict[str, FloatArray],
) -> LegChain:
    origins = []
    frames: dict[str, FloatArray] = base
    for joint, placement in zip(leg.joints, leg.placements, strict=True):
        origins.append(frames[joint.parent] @ joint.origin)
        frames = placement
    foot_frame = leg.placements[-1][foot_link]
    foot = (foot_frame @ np.append(foot_point, 1.0))[:3]
    return LegChain(
        name=name,
        joint_names=tuple(j.name for j in leg.joints),
        origins=tuple(origins),
        axes=np.array([j.axis for j in leg.joints]),
        limits=np.array([(j.lower, j.upper) for j in leg.joints]),
        effort=np.array([j.effort for j in leg.joints]),
        velocity=np.array([j.velocity for j in leg.joints]),
        foot=foot,
        foot_radius=foot_radius,
    )


def _trunk_extent(
    model: UrdfModel, base: dict[str, FloatArray], chains: list[LegChain]
) -> tuple[tuple[float, float, float], float]:
    """Bounding box extents of the base's primitive collision shapes (or of the leg mounts)."""
    corners = []
    for link, frame in base.items():
        for geometry in model.links[link].collisions:
            half = _half_extents(geometry.kind, geometry.size)
            if half is None:
                continue
            placement = frame @ geometry.origin
            for signs in np.array(np.meshgrid(*[[-1, 1]] * 3)).T.reshape(-1, 3):
                corners.append(placement[:3, :3] @ (signs * half) + placement[:3, 3])
    if not corners:
        corners = [chain.origins[0][:3, 3] for chain in chains]
    points = np.array(corners)
    size = np.maximum(points.max(axis=0) - points.min(axis=0), 0.01)
    mass = sum(model.links[link].mass for link in base)
    return (float(size[0]), float(size[1]), float(size[2])), max(mass, 1e-3)


def _half_extents(kind: str, size: tuple[float, ...]) -> FloatArray | None:
    if kind == "box":
        return np.array(size) / 2
    if kind == "cylinder":
        return np.array((size[0], size[0], size[1] / 2))
    if kind == "sphere":
        return np.full(3, size[0])
    return None
