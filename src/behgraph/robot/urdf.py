"""A URDF file read into plain data: links, joints, and the files its meshes name.

Only what the robot description needs is read (joint origins, axes, limits; link inertials and
geometry); the simulation loads the same file with DART's own URDF loader for the physics model.
Reading it here first gives one clear error for a malformed file (file, line, what is wrong) and
resolves every mesh before DART sees it: a relative `filename` against the URDF's directory,
`package://NAME/rest` against the package search path (a directory NAME, or a directory whose
`package.xml` names the package NAME, in any of the search directories).

URDF conventions: a joint's `origin` places the joint frame in the parent link's frame, rotation
rpy = Rz(yaw)·Ry(pitch)·Rx(roll); the child link's frame is the joint frame after the motion.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from behgraph.compiler.file_access import Refused, read_regular

FloatArray = NDArray[np.float64]

MOVABLE = ("revolute", "continuous", "prismatic", "floating", "planar")
JOINT_TYPES = (*MOVABLE, "fixed")
MAX_OFFSET_M = 10.0  # m: no part of a walking robot sits further from its parent (in mm: yes)


class UrdfError(ValueError):
    """A URDF file that cannot be used; the message names the file and, if known, the line."""


@dataclass(frozen=True)
class Geometry:
    """One <collision> or <visual> element: kind box/cylinder/sphere/mesh and its sizes."""

    kind: str
    origin: FloatArray  # (4, 4) in the link frame
    size: tuple[float, ...] = ()  # box (x, y, z); cylinder (radius, length); sphere (radius,)
    mesh: Path | None = None  # resolved mesh file
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)


@dataclass(frozen=True)
class Link:
    name: str
    mass: float = 0.0
    inertial: bool = False  # the file gives <inertial> (else the simulation gives it 1 g)
    com: FloatArray = field(default_factory=lambda: np.zeros(3))  # link frame
    inertia: FloatArray = field(default_factory=lambda: np.zeros((3, 3)))  # about the COM
    collisions: tuple[Geometry, ...] = ()
    visuals: tuple[Geometry, ...] = ()
    line: int = 0


@dataclass(frozen=True)
class Joint:
    name: str
    kind: str
    parent: str
    child: str
    origin: FloatArray  # (4, 4) joint frame in the parent link's frame
    axis: FloatArray  # (3,) unit, joint frame
    lower: float = -math.inf
    upper: float = math.inf
    effort: float = math.inf
    velocity: float = math.inf
    line: int = 0


@dataclass(frozen=True)
class UrdfModel:
    path: Path
    name: str
    links: dict[str, Link]
    joints: dict[str, Joint]  # in file order
    root: str
    packages: dict[str, Path]  # package name -> directory, for every package:// mesh

    def child_joints(self, link: str) -> list[Joint]:
        return [j for j in self.joints.values() if j.parent == link]

    def parent_joint(self, link: str) -> Joint | None:
        return next((j for j in self.joints.values() if j.child == link), None)


CAPSULE_TOLERANCE = 1e-9  # m: how exactly a cap sphere must sit on the cylinder's end


def capsule_caps(collisions: tuple[Geometry, ...] | list[Geometry]) -> dict[int, tuple[int, int]]:
    """The capsules of one link's collision shapes: cylinder index -> its two cap spheres.

    URDF has no capsule. The convention: a <cylinder> with two <sphere> collisions of its radius
    centred on the middles of its end faces (same link) is one capsule, the shape the three
    together bound exactly. Each sphere caps at most one cylinder.
    """
    used: set[int] = set()
    caps: dict[int, tuple[int, int]] = {}
    for index, cylinder in enumerate(collisions):
        if cylinder.kind != "cylinder":
            continue
        radius, length = cylinder.size
        axis = cylinder.origin[:3, 2]
        ends = [cylinder.origin[:3, 3] + sign * length / 2 * axis for sign in (1.0, -1.0)]
        found = [
            next(
                (
                    k
                    for k, sphere in enumerate(collisions)
                    if k not in used
                    and sphere.kind == "sphere"
                    and abs(sphere.size[0] - radius) <= CAPSULE_TOLERANCE
                    and bool(np.allclose(sphere.origin[:3, 3], end, atol=CAPSULE_TOLERANCE))
                ),
                None,
            )
            for end in ends
        ]
        if found[0] is not None and found[1] is not None and found[0] != found[1]:
            caps[index] = (found[0], found[1])
            used.update((found[0], found[1]))
    return caps


def collision_spheres(link: Link) -> list[Geometry]:
    """The link's sphere collisions that are not the caps of a capsule (capsule_caps)."""
    caps = {k for pair in capsule_caps(link.collisions).values() for k in pair}
    return [g for k, g in enumerate(link.collisions) if g.kind == "sphere" and k not in caps]


MAX_URDF_BYTES = 16 * 1024 * 1024


def read_urdf(path: str | Path, package_paths: tuple[Path, ...] = ()) -> UrdfModel:
    """Parse and check a URDF file; UrdfError (one message) if it is malformed."""
    path = Path(path)
    try:  # a regular file only, never blocking, bounded (compiler/file_access.py)
        text = read_regular(str(path), MAX_URDF_BYTES).decode("utf-8")
    except OSError as error:
        raise UrdfError(f"{path}: cannot read: {error.strerror}") from None
    except Refused as error:
        raise UrdfError(f"{path}: cannot read: {error}") from None
    except UnicodeDecodeError as error:
        raise UrdfError(f"{path}: not UTF-8 text (byte {error.start})") from None
    try:
        root = _parse_with_lines(text)
    except ET.ParseError as error:
        line, column = error.position
        raise UrdfError(f"{path}:{line}:{column}: not well-formed XML: {error.msg}") from None
    if root.tag != "robot":
        raise UrdfError(f"{path}: the root element is <{root.tag}>, a URDF file has <robot>")
    reader = _Reader(path, package_paths)
    links = {}
    for element in root.findall("link"):
        link = reader.link(element)
        if link.name in links:
            raise UrdfError(f"{reader.where(element)}: link {link.name!r} defined twice")
        links[link.name] = link
    joints: dict[str, Joint] = {}
    for element in root.findall("joint"):
        joint = reader.joint(element, links)
        if joint.name in joints:
            raise UrdfError(f"{reader.where(element)}: joint {joint.name!r} defined twice")
        joints[joint.name] = joint
    return UrdfModel(
        path=path,
        name=root.get("name", path.stem),
        links=links,
        joints=joints,
        root=_root_link(path, links, joints),
        packages=reader.packages,
    )


def _parse_with_lines(text: str) -> ET.Element:
    """Parse XML, recording each element's line number as the attribute `_line`."""
    root = ET.fromstring(text)
    # ElementTree keeps no line numbers: expat lists them, in the same document order.
    for element, line in zip(root.iter(), _element_lines(text), strict=False):
        element.set("_line", str(line))
    return root


def _element_lines(text: str) -> list[int]:
    import xml.parsers.expat

    lines: list[int] = []
    expat = xml.parsers.expat.ParserCreate()
    expat.StartElementHandler = lambda name, attrs: lines.append(expat.CurrentLineNumber)
    expat.Parse(text, True)
    return lines


def _root_link(path: Path, links: dict[str, Link], joints: dict[str, Joint]) -> str:
    parents: dict[str, list[str]] = {}
    for joint in joints.values():
        parents.setdefault(joint.child, []).append(joint.name)
    for child, names in parents.items():
        if len(names) > 1:
            raise UrdfError(
                f"{path}: link {child!r} is the child of two joints: {', '.join(names)}; "
                "a URDF is a tree"
            )
    roots = [name for name in links if name not in parents]
    if len(roots) != 1:
        found = ", ".join(roots) or "none (a joint loop)"
        raise UrdfError(
            f"{path}: a URDF has exactly one root link (no parent joint); found {found}"
        )
    reached = _reachable(roots[0], joints)
    cut_off = [name for name in links if name not in reached]
    if cut_off:
        raise UrdfError(
            f"{path}: links not connected to the root link {roots[0]!r} (a joint loop): "
            f"{', '.join(cut_off)}"
        )
    return roots[0]


def _reachable(root: str, joints: dict[str, Joint]) -> set[str]:
    reached, pending = {root}, [root]
    while pending:
        parent = pending.pop()
        for joint in joints.values():
            if joint.parent == parent and joint.child not in reached:
                reached.add(joint.child)
                pending.append(joint.child)
    return reached


class _Reader:
    def __init__(self, path: Path, package_paths: tuple[Path, ...]) -> None:
        self.path = path
        self.package_paths = package_paths
        self.packages: dict[str, Path] = {}

    def where(self, element: ET.Element) -> str:
        return f"{self.path}:{element.get('_line', '?')}"

    def numbers(self, element: ET.Element, attribute: str, count: int, default: str) -> list[float]:
        text = element.get(attribute, default)
        try:
            values = [float(v) for v in text.split()]
        except ValueError:
            values = []
        if len(values) != count or not all(math.isfinite(v) for v in values):
            raise UrdfError(
                f"{self.where(element)}: <{element.tag}> {attribute}={text!r}: expected "
                f"{count} finite number{'s' if count > 1 else ''}"
            )
        return values

    def origin(self, parent: ET.Element) -> FloatArray:
        element = parent.find("origin")
        if element is None:
            return np.eye(4)
        xyz = self.numbers(element, "xyz", 3, "0 0 0")
        if max(abs(v) for v in xyz) > MAX_OFFSET_M:
            raise UrdfError(
                f"{self.where(element)}: <origin> xyz={element.get('xyz')!r}: more than "
                f"{MAX_OFFSET_M:g} m from its parent; URDF lengths are metres (is the file in "
                "millimetres?)"
            )
        rpy = self.numbers(element, "rpy", 3, "0 0 0")
        return transform(xyz, rpy)

    def link(self, element: ET.Element) -> Link:
        name = self.name(element)
        mass, com, inertia = 0.0, np.zeros(3), np.zeros((3, 3))
        inertial = element.find("inertial")
        if inertial is not None:
            mass_element = inertial.find("mass")
            if mass_element is not None:
                mass = self.numbers(mass_element, "value", 1, "")[0]
                if mass < 0:
                    raise UrdfError(
                        f"{self.where(mass_element)}: link {name!r}: <mass> value="
                        f"{mass_element.get('value')!r}: a mass is not negative (kg)"
                    )
            placement = self.origin(inertial)
            com = placement[:3, 3].copy()
            moment = inertial.find("inertia")
            if moment is not None:
                names = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
                ixx, ixy, ixz, iyy, iyz, izz = (self.numbers(moment, n, 1, "0")[0] for n in names)
                for key, value in (("ixx", ixx), ("iyy", iyy), ("izz", izz)):
                    if value < 0:
                        raise UrdfError(
                            f"{self.where(moment)}: link {name!r}: <inertia> {key}="
                            f"{moment.get(key)!r}: a moment of inertia is not negative (kg*m^2)"
                        )
                local = np.array(((ixx, ixy, ixz), (ixy, iyy, iyz), (ixz, iyz, izz)))
                rotation = placement[:3, :3]
                inertia = rotation @ local @ rotation.T
        return Link(
            name=name,
            mass=mass,
            inertial=inertial is not None,
            com=com,
            inertia=inertia,
            collisions=tuple(self.geometry(e, name) for e in element.findall("collision")),
            visuals=tuple(self.geometry(e, name) for e in element.findall("visual")),
            line=int(element.get("_line", "0")),
        )

    def name(self, element: ET.Element) -> str:
        name = element.get("name")
        if not name:
            raise UrdfError(f"{self.where(element)}: <{element.tag}> without a name")
        return name

    def geometry(self, element: ET.Element, link: str) -> Geometry:
        origin = self.origin(element)
        geometry = element.find("geometry")
        shape = None if geometry is None or len(geometry) == 0 else geometry[0]
        if shape is None:
            raise UrdfError(f"{self.where(element)}: link {link!r}: <{element.tag}> has no shape")
        if shape.tag == "box":
            return Geometry("box", origin, tuple(self.sizes(shape, link, "size", 3)))
        if shape.tag == "cylinder":
            radius = self.sizes(shape, link, "radius", 1)[0]
            return Geometry("cylinder", origin, (radius, self.sizes(shape, link, "length", 1)[0]))
        if shape.tag == "sphere":
            return Geometry("sphere", origin, (self.sizes(shape, link, "radius", 1)[0],))
        if shape.tag == "mesh":
            scale = self.numbers(shape, "scale", 3, "1 1 1")
            mesh = self.mesh_file(shape, link)
            return Geometry("mesh", origin, (), mesh, (scale[0], scale[1], scale[2]))
        raise UrdfError(
            f"{self.where(shape)}: link {link!r}: unknown geometry <{shape.tag}> "
            "(URDF has box, cylinder, sphere, mesh)"
        )

    def sizes(self, shape: ET.Element, link: str, attribute: str, count: int) -> list[float]:
        values = self.numbers(shape, attribute, count, "")
        if min(values) <= 0:
            raise UrdfError(
                f"{self.where(shape)}: link {link!r}: <{shape.tag}> {attribute}="
                f"{shape.get(attribute)!r}: sizes are positive (m)"
            )
        return values

    def mesh_file(self, element: ET.Element, link: str) -> Path:
        filename = element.get("filename", "")
        where = f"{self.where(element)}: link {link!r}: mesh {filename!r}"
        if filename.startswith("package://"):
            package, _, rest = filename.removeprefix("package://").partition("/")
            directory = find_package(package, self.package_paths)
            if directory is None:
                searched = ", ".join(str(p) for p in self.package_paths) or "(empty)"
                raise UrdfError(
                    f"{where}: package {package!r} not found in the package search path "
                    f"{searched}; add its parent directory (robot TOML `package_paths`)"
                )
            self.packages[package] = directory
            resolved = directory / rest
        elif filename.startswith("file://"):
            resolved = Path(filename.removeprefix("file://"))
        elif "://" in filename:
            raise UrdfError(f"{where}: only relative paths, file:// and package:// are read")
        else:
            resolved = self.path.parent / filename
        if not resolved.is_file():
            raise UrdfError(f"{where}: file not found ({resolved})")
        return resolved

    def joint(self, element: ET.Element, links: dict[str, Link]) -> Joint:
        name = self.name(element)
        kind = element.get("type", "")
        if kind not in JOINT_TYPES:
            raise UrdfError(
                f"{self.where(element)}: joint {name!r}: type {kind!r} is not one of "
                f"{', '.join(JOINT_TYPES)}"
            )
        ends = []
        for tag in ("parent", "child"):
            end = element.find(tag)
            link = None if end is None else end.get("link")
            if link is None or link not in links:
                raise UrdfError(
                    f"{self.where(element)}: joint {name!r}: <{tag}> names "
                    f"{'no link' if link is None else f'an unknown link {link!r}'}"
                )
            ends.append(link)
        axis_element = element.find("axis")
        axis = np.array(
            (1.0, 0.0, 0.0)
            if axis_element is None
            else self.numbers(axis_element, "xyz", 3, "1 0 0")
        )
        norm = float(np.linalg.norm(axis))
        if norm < 1e-12:
            raise UrdfError(f"{self.where(element)}: joint {name!r}: zero axis")
        limits = {"lower": -math.inf, "upper": math.inf, "effort": math.inf, "velocity": math.inf}
        limit = element.find("limit")
        if limit is not None:
            for key in limits:
                if limit.get(key) is not None:
                    limits[key] = self.numbers(limit, key, 1, "")[0]
        elif kind in ("revolute", "prismatic"):
            raise UrdfError(f"{self.where(element)}: joint {name!r}: a {kind} joint needs <limit>")
        if kind == "continuous":
            limits["lower"], limits["upper"] = -math.inf, math.inf
        if limits["lower"] > limits["upper"]:
            raise UrdfError(
                f"{self.where(element)}: joint {name!r}: lower limit {limits['lower']} above "
                f"upper limit {limits['upper']}"
            )
        return Joint(
            name=name,
            kind=kind,
            parent=ends[0],
            child=ends[1],
            origin=self.origin(element),
            axis=axis / norm,
            line=int(element.get("_line", "0")),
            **limits,
        )


def find_package(name: str, search: tuple[Path, ...]) -> Path | None:
    """Package `name`'s directory: search/NAME, or a search/* whose package.xml names it."""
    for directory in search:
        candidate = directory / name
        if candidate.is_dir():
            return candidate
        if (directory / "package.xml").is_file() and _package_name(directory) == name:
            return directory
        for manifest in sorted(directory.glob("*/package.xml")):
            if _package_name(manifest.parent) == name:
                return manifest.parent
    return None


def _package_name(directory: Path) -> str | None:
    try:
        element = ET.parse(directory / "package.xml").getroot().find("name")
    except (OSError, ET.ParseError):
        return None
    return None if element is None or element.text is None else element.text.strip()


def rpy_rotation(roll: float, pitch: float, yaw: float) -> FloatArray:
    """Rz(yaw)·Ry(pitch)·Rx(roll), rounded as DART's URDF loader rounds it.

    urdfdom turns rpy into a normalised quaternion, Eigen that into the matrix; doing the same
    operations here gives the same doubles, so a frame built in code (the built-in LAURON,
    behgraph.sim.model) and the same frame read from a URDF file are bit-identical.
    """
    phi, the, psi = roll / 2.0, pitch / 2.0, yaw / 2.0
    sphi, cphi = math.sin(phi), math.cos(phi)
    sthe, cthe = math.sin(the), math.cos(the)
    spsi, cpsi = math.sin(psi), math.cos(psi)
    x = sphi * cthe * cpsi - cphi * sthe * spsi
    y = cphi * sthe * cpsi + sphi * cthe * spsi
    z = cphi * cthe * spsi - sphi * sthe * cpsi
    w = cphi * cthe * cpsi + sphi * sthe * spsi
    norm = math.sqrt(x * x + y * y + z * z + w * w)
    x, y, z, w = x / norm, y / norm, z / norm, w / norm
    tx, ty, tz = 2.0 * x, 2.0 * y, 2.0 * z
    twx, twy, twz = tx * w, ty * w, tz * w
    txx, txy, txz = tx * x, ty * x, tz * x
    tyy, tyz, tzz = ty * y, tz * y, tz * z
    return np.array(
        (
            (1.0 - (tyy + tzz), txy - twz, txz + twy),
            (txy + twz, 1.0 - (txx + tzz), tyz - twx),
            (txz - twy, tyz + twx, 1.0 - (txx + tyy)),
        )
    )


def transform(xyz: list[float] | FloatArray, rpy: list[float] | FloatArray) -> FloatArray:
    """4x4 transform of a URDF origin: translation xyz, rotation Rz(yaw)·Ry(pitch)·Rx(roll)."""
    roll, pitch, yaw = (float(v) for v in rpy)
    matrix = np.eye(4)
    matrix[:3, :3] = rpy_rotation(roll, pitch, yaw)
    matrix[:3, 3] = np.asarray(xyz, dtype=float)
    return matrix
