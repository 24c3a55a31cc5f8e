"""Robot descriptions from files: URDF loading, leg finding and ordering, refusals with their
messages, FK of the loaded chains against the analytic LAURON and against DART, IK round trips
(closed form and the numerical fallback), package:// meshes, the mesh collision fallback."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from behgraph.cli import main
from behgraph.robot.config import RobotConfig
from behgraph.robot.description import RobotDescriptionError, default_robot, load_robot
from behgraph.robot.export_urdf import lauron_urdf
from behgraph.robot.kinematics import HexapodKinematics, UnreachableError
from behgraph.robot.leg_chain import NumericLeg, PlanarLeg
from behgraph.robot.urdf import rpy_rotation
from behgraph.sim.model import HexapodModel, build_model
from behgraph.sim.world import Simulation

ROOT = Path(__file__).parent.parent
LAURON_URDF = ROOT / "robots" / "lauron" / "lauron.urdf"
LAURON_TOML = ROOT / "robots" / "lauron" / "lauron.toml"
ARACHNE = ROOT / "robots" / "arachne" / "arachne.toml"

CUBE_OBJ = "\n".join(
    [f"v {x} {y} {z}" for x in (-0.01, 0.01) for y in (-0.01, 0.01) for z in (-0.01, 0.01)]
    + ["f 1 2 4", "f 1 4 3", "f 5 6 8", "f 5 8 7", "f 1 2 6", "f 1 6 5"]
)


def radial_urdf(
    angles: tuple[float, ...] = (30, 90, 150, -30, -90, -150),
    joints: dict[int, int] | None = None,
    tilt: float = 0.0,
    coxa_collision: str = "",
) -> str:
    """A small radial hexapod; `joints` gives some legs (index) another joint count."""
    joints = joints or {}
    parts = [
        '<robot name="test">',
        '<link name="base"><inertial><mass value="1"/>'
        '<inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>'
        '<collision><geometry><box size="0.2 0.2 0.04"/></geometry></collision></link>',
    ]
    inertia = (
        '<inertial><mass value="0.05"/><origin xyz="0.02 0 0"/><inertia ixx="1e-5" '
        'iyy="1e-5" izz="1e-5" ixy="0" ixz="0" iyz="0"/></inertial>'
    )
    for leg, degrees in enumerate(angles):
        a = math.radians(degrees)
        count = joints.get(leg, 3)
        parent = "base"
        origins = [f"{0.1 * math.cos(a)} {0.1 * math.sin(a)} 0", "0.05 0 0", "0.07 0 0"]
        rpys = [f"0 0 {a}", f"{tilt} 0 0", "0 0 0"]
        axes = ["0 0 1", "0 -1 0", "0 -1 0"]
        for j in range(count):
            child = f"leg{leg}_link{j}"
            extra = coxa_collision if j == 0 else ""
            parts.append(f'<link name="{child}">{inertia}{extra}</link>')
            parts.append(
                f'<joint name="leg{leg}_j{j}" type="revolute"><parent link="{parent}"/>'
                f'<child link="{child}"/><origin xyz="{origins[j % 3]}" rpy="{rpys[j % 3]}"/>'
                f'<axis xyz="{axes[j % 3]}"/><limit lower="-2" upper="2" effort="2" '
                'velocity="6"/></joint>'
            )
            parent = child
        parts.append(
            f'<link name="leg{leg}_foot"><collision><geometry><sphere radius="0.01"/>'
            "</geometry></collision></link>"
        )
        parts.append(
            f'<joint name="leg{leg}_foot_joint" type="fixed"><parent link="{parent}"/>'
            f'<child link="leg{leg}_foot"/><origin xyz="0 0 -0.12"/></joint>'
        )
    parts.append("</robot>")
    return "\n".join(parts)


def write(tmp_path: Path, text: str, name: str = "robot.urdf") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def lauron_analytic(config: RobotConfig, leg: int, q: np.ndarray) -> np.ndarray:
    """Today's closed-form LAURON FK (docs/robot.md), written out independently."""
    g = config.leg
    alpha, beta, gamma = q
    r = g.coxa_length + g.femur_length * math.cos(beta) + g.tibia_length * math.sin(beta + gamma)
    z = g.femur_length * math.sin(beta) - g.tibia_length * math.cos(beta + gamma)
    side = 1.0 if leg < 3 else -1.0
    heading = side * math.pi / 2 + alpha
    mount = (config.mount.x[leg % 3], side * config.mount.y, config.mount.z)
    return np.array(
        (mount[0] + r * math.cos(heading), mount[1] + r * math.sin(heading), mount[2] + z)
    )


# ------------------------------------------------------------------ LAURON as a file


def test_the_shipped_lauron_urdf_is_what_the_exporter_writes() -> None:
    assert LAURON_URDF.read_bytes() == lauron_urdf(RobotConfig()).encode("utf-8")


def test_lauron_from_its_urdf_has_the_analytic_forward_kinematics() -> None:
    config = RobotConfig()
    kin = HexapodKinematics(load_robot(LAURON_TOML))
    rng = np.random.default_rng(3)
    q = rng.uniform(kin.limits[..., 0], kin.limits[..., 1], size=(200, 6, 3))
    worst = max(
        float(np.abs(kin.foot_position(leg, qi[leg]) - lauron_analytic(config, leg, qi[leg])).max())
        for qi in q
        for leg in range(6)
    )
    assert worst < 1e-9
    assert all(isinstance(leg, PlanarLeg) for leg in kin.legs)


def _skeleton_summary(model: HexapodModel) -> list[tuple[object, ...]]:
    """Everything the physics sees of a skeleton, body by body, in the skeleton's order."""
    rows: list[tuple[object, ...]] = []
    for body in model.skeleton.getBodyNodes():
        joint = body.getParentJoint()
        limits = [
            (joint.getPositionLowerLimit(i), joint.getPositionUpperLimit(i))
            for i in range(joint.getNumDofs())
        ]
        shapes = [
            (
                node.getShape().getType(),
                node.getShape().getBoundingBox().computeFullExtents().tolist(),
                node.getRelativeTransform().matrix().tolist(),
                node.getName(),
                node.getDynamicsAspect().getFrictionCoeff(),
                node.getDynamicsAspect().getRestitutionCoeff(),
            )
            for node in body.getShapeNodes()
            if node.hasCollisionAspect()
        ]
        rows.append(
            (
                body.getName(),
                joint.getType(),
                [joint.getIndexInSkeleton(i) for i in range(joint.getNumDofs())],
                joint.getTransformFromParentBodyNode().matrix().tolist(),
                joint.getTransformFromChildBodyNode().matrix().tolist(),
                limits,
                body.getInertia().getSpatialTensor().tolist(),
                shapes,
            )
        )
    return rows


def test_lauron_from_its_urdf_is_the_built_in_skeleton_bit_for_bit() -> None:
    built_in = build_model(default_robot())
    from_file = build_model(load_robot(LAURON_TOML))
    assert _skeleton_summary(from_file) == _skeleton_summary(built_in)
    assert from_file.skeleton.getMass() == RobotConfig().total_mass
    assert from_file.shape_parts == built_in.shape_parts


def test_lauron_from_its_urdf_stands_exactly_like_the_built_in_model() -> None:
    sims = [
        Simulation.create(robot=robot, settle_time=0.0)
        for robot in (default_robot(), load_robot(LAURON_TOML))
    ]
    assert sims[1].description.reference_feet.tolist() == default_robot().reference_feet.tolist()
    for sim in sims:
        sim.advance_steps(500)
    states = [
        np.concatenate((s.model.skeleton.getPositions(), s.model.skeleton.getVelocities()))
        for s in sims
    ]
    assert np.array_equal(states[1], states[0])
    forces = [sim.read_sensors().foot_force for sim in sims]
    assert np.array_equal(forces[1], forces[0])


def test_a_capped_cylinder_collides_as_one_capsule(tmp_path: Path) -> None:
    capsule = (
        '<collision><origin xyz="0.02 0 0" rpy="0 1.5707963267948966 0"/><geometry>'
        '<cylinder radius="0.01" length="0.03"/></geometry></collision>'
        '<collision><origin xyz="0.005 0 0"/><geometry><sphere radius="0.01"/></geometry>'
        "</collision>"
        '<collision><origin xyz="0.035 0 0"/><geometry><sphere radius="0.01"/></geometry>'
        "</collision>"
        # not a cap: another radius
        '<collision><origin xyz="0.035 0 0"/><geometry><sphere radius="0.012"/></geometry>'
        "</collision>"
    )
    robot = load_robot(write(tmp_path, radial_urdf(coxa_collision=capsule)))
    coxa = build_model(robot).legs[0].coxa
    colliding = [n.getShape() for n in coxa.getShapeNodes() if n.hasCollisionAspect()]
    assert [shape.getType() for shape in colliding] == ["CapsuleShape", "SphereShape"]
    assert (colliding[0].getRadius(), colliding[0].getHeight()) == (0.01, 0.03)
    assert colliding[1].getRadius() == 0.012
    off_axis = capsule.replace('xyz="0.005 0 0"', 'xyz="0.005 0.001 0"')
    robot = load_robot(write(tmp_path, radial_urdf(coxa_collision=off_axis)))
    coxa = build_model(robot).legs[0].coxa
    kinds = [n.getShape().getType() for n in coxa.getShapeNodes() if n.hasCollisionAspect()]
    assert kinds == ["CylinderShape", "SphereShape", "SphereShape", "SphereShape"]


def test_rpy_rotation_is_what_dart_loads_from_a_urdf_origin(tmp_path: Path) -> None:
    rpy = (0.3, -1.1, 2.7)
    urdf = radial_urdf(tilt=rpy[0]).replace(f'rpy="{rpy[0]} 0 0"', 'rpy="{} {} {}"'.format(*rpy))
    robot = load_robot(write(tmp_path, urdf))
    femur_joint = build_model(robot).legs[0].joints[1]
    loaded = femur_joint.getTransformFromParentBodyNode().matrix()[:3, :3]
    assert np.array_equal(loaded, rpy_rotation(*rpy))


@pytest.mark.parametrize("robot", [LAURON_TOML, ARACHNE])
def test_kinematics_of_a_loaded_robot_match_dart(robot: Path) -> None:
    description = load_robot(robot)
    sim = Simulation.create(robot=description, settle_time=0.0)
    kin = sim.kinematics
    rng = np.random.default_rng(5)
    q = rng.uniform(kin.limits[..., 0], kin.limits[..., 1])
    positions = np.zeros(sim.model.skeleton.getNumDofs())
    positions[sim.model.leg_dofs] = q.ravel()
    sim.model.skeleton.setPositions(positions)
    for leg, bodies in enumerate(sim.model.legs):
        points = kin.joint_points(leg, q[leg])
        for j, joint in enumerate(bodies.joints):
            assert joint.getChildBodyNode().getWorldTransform().translation() == pytest.approx(
                points[j], abs=1e-12
            )
        foot = bodies.foot_shape.getWorldTransform().translation()
        assert foot == pytest.approx(points[3], abs=1e-12)


# ------------------------------------------------------------------ finding and ordering


def test_legs_are_ordered_by_position_whatever_the_file_order(tmp_path: Path) -> None:
    path = write(tmp_path, radial_urdf(angles=(-90, 150, 30, -150, 90, -30)))
    robot = load_robot(path)
    mounts = np.array([leg.origins[0][:3, 3] for leg in robot.legs])
    assert (mounts[:3, 1] > 0).all() and (mounts[3:, 1] < 0).all()
    assert list(mounts[:3, 0]) == sorted(mounts[:3, 0], reverse=True)
    assert list(mounts[3:, 0]) == sorted(mounts[3:, 0], reverse=True)
    assert robot.legs[0].joint_names[0] == "leg2_j0"  # +30 deg: left front
    assert robot.legs[5].joint_names[0] == "leg3_j0"  # -150 deg: right hind


def test_joint_limits_effort_and_velocity_come_from_the_urdf(tmp_path: Path) -> None:
    robot = load_robot(write(tmp_path, radial_urdf()))
    assert robot.effort_limits == pytest.approx(np.full((6, 3), 2.0))
    assert robot.velocity_limits == pytest.approx(np.full((6, 3), 6.0))
    assert robot.legs[0].limits == pytest.approx(np.array([[-2.0, 2.0]] * 3))
    sim = Simulation.create(robot=robot, settle_time=0.0)
    joint = sim.model.legs[0].joints[1]
    assert joint.areLimitsEnforced()
    assert joint.getForceUpperLimit(0) == pytest.approx(2.0)


def test_actuator_and_stance_sections_apply_on_top_of_a_urdf(tmp_path: Path) -> None:
    write(tmp_path, radial_urdf())
    toml = write(
        tmp_path,
        'urdf = "robot.urdf"\npreset = "weak"\n[actuators]\nforce_limit = [1.0, 1.5, 1.5]\n'
        "[stance]\nheight = 0.1\n",
        "robot.toml",
    )
    robot = load_robot(toml)
    assert robot.effort_limits[2] == pytest.approx((1.0, 1.5, 1.5))
    assert robot.config.actuators.gain == 10.0  # from the preset
    assert robot.stance_height == pytest.approx(0.1)
    assert robot.reference_feet[:, 2] == pytest.approx(0.01 - 0.1)


@pytest.mark.parametrize(
    ("actuators", "message"),
    [
        ('force_limit = "x"', "actuators.force_limit: Input should be a valid tuple"),
        ('force_limit = ["a", 1, 1]', "actuators.force_limit.0: Input should be a valid number"),
        ("force_limit = [1, 1]", "actuators.force_limit.2: Field required"),
        ("velocity_limit = -1", "actuators.velocity_limit: Input should be greater than 0"),
    ],
)
def test_bad_actuator_limits_on_a_urdf_robot_are_a_message_not_a_traceback(
    tmp_path: Path, actuators: str, message: str
) -> None:
    write(tmp_path, radial_urdf())
    toml = write(tmp_path, f'urdf = "robot.urdf"\n[actuators]\n{actuators}\n', "robot.toml")
    with pytest.raises(RobotDescriptionError) as error:
        load_robot(toml)
    assert f"{toml}: invalid robot configuration" in str(error.value)
    assert message in str(error.value)


def test_the_toml_limits_stand_in_for_a_urdfs_zero_effort_and_velocity(tmp_path: Path) -> None:
    # the refusal of zero limits in the URDF says "or as [actuators] force_limit / velocity_limit"
    write(
        tmp_path,
        radial_urdf().replace('effort="2"', 'effort="0"').replace('velocity="6"', 'velocity="0"'),
    )
    toml = write(
        tmp_path,
        'urdf = "robot.urdf"\n[actuators]\nforce_limit = [3.0, 3.0, 3.0]\nvelocity_limit = 5.0\n',
        "robot.toml",
    )
    robot = load_robot(toml)
    assert robot.effort_limits == pytest.approx(np.full((6, 3), 3.0))
    assert robot.velocity_limits == pytest.approx(np.full((6, 3), 5.0))


def test_the_derived_stance_is_reachable_and_symmetric(tmp_path: Path) -> None:
    robot = load_robot(write(tmp_path, radial_urdf()))
    kin = HexapodKinematics(robot)
    kin.reference_joint_angles()  # raises if unreachable
    feet = robot.reference_feet
    assert feet[:3, 1] == pytest.approx(-feet[3:, 1])
    assert feet[:, 2] == pytest.approx(feet[0, 2])
    assert 0.05 < robot.stance_height < 0.2


# ------------------------------------------------------------------ refusals


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (radial_urdf(angles=(30, 150, -30, -150)), "found 4 legs"),
        (radial_urdf(joints={3: 2}), "leg 4 has 2 revolute joints: leg3_j0, leg3_j1"),
        (radial_urdf(angles=(30, 60, 90, 150, -30, -90)), "found 4 legs on the left (+y), 2"),
        ("<robot><link name='a'></robot>", "not well-formed XML"),
        ("<model/>", "the root element is <model>"),
        (radial_urdf().replace('type="revolute"', 'type="prismatic"', 1), "is prismatic"),
        (
            radial_urdf().replace('<parent link="base"/>', '<parent link="nowhere"/>', 1),
            "an unknown link 'nowhere'",
        ),
    ],
)
def test_a_robot_that_is_not_a_hexapod_is_refused_with_what_was_found(
    tmp_path: Path, text: str, message: str
) -> None:
    with pytest.raises(RobotDescriptionError) as error:
        load_robot(write(tmp_path, text))
    assert message in str(error.value)
    assert str(tmp_path / "robot.urdf") in str(error.value)


ZERO_INERTIA = 'ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"'
LEG_INERTIA = 'ixx="1e-5" iyy="1e-5" izz="1e-5" ixy="0" ixz="0" iyz="0"'


def _massless_leaf(text: str) -> str:
    """leg 0's last link and its welded foot (what leg0_j2 moves) of mass 0."""
    head, _, tail = text.partition('<link name="leg0_link2">')
    tail = tail.replace('<mass value="0.05"/>', '<mass value="0"/>', 1)
    tail = tail.replace(LEG_INERTIA, ZERO_INERTIA, 1).replace(
        '<link name="leg0_foot">',
        f'<link name="leg0_foot"><inertial><mass value="0"/><inertia {ZERO_INERTIA}/></inertial>',
    )
    return head + '<link name="leg0_link2">' + tail


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            # a URDF written in millimetres: LAURON would be 100 m wide and run as that
            radial_urdf().replace('<origin xyz="0.05 0 0"', '<origin xyz="50 0 0"', 1),
            "<origin> xyz='50 0 0': more than 10 m from its parent; URDF lengths are metres "
            "(is the file in millimetres?)",
        ),
        (
            radial_urdf().replace('<mass value="0.05"/>', '<mass value="-0.05"/>', 1),
            "robot.urdf:3: link 'leg0_link0': <mass> value='-0.05': a mass is not negative",
        ),
        (
            radial_urdf().replace('ixx="1e-5"', 'ixx="-1e-5"', 1),
            "link 'leg0_link0': <inertia> ixx='-1e-5': a moment of inertia is not negative",
        ),
        (
            radial_urdf().replace('<box size="0.2 0.2 0.04"/>', '<box size="0.2 0 0.04"/>'),
            "link 'base': <box> size='0.2 0 0.04': sizes are positive",
        ),
        (
            radial_urdf().replace('<sphere radius="0.01"/>', '<sphere radius="-0.01"/>', 1),
            "link 'leg0_foot': <sphere> radius='-0.01': sizes are positive",
        ),
        (
            _massless_leaf(radial_urdf()),
            "joint 'leg0_j2' moves no mass (links leg0_link2, leg0_foot)",
        ),
        (
            radial_urdf().replace('<mass value="1"/>', '<mass value="0"/>', 1),
            "the trunk (links base) has no mass",
        ),
        (
            # leg 0's first joint hangs off its own last link: a loop cut off from the base
            radial_urdf().replace(
                '<parent link="base"/><child link="leg0_link0"/>',
                '<parent link="leg0_link2"/><child link="leg0_link0"/>',
            ),
            "links not connected to the root link 'base' (a joint loop): leg0_link0",
        ),
        (
            radial_urdf()
            .replace('<child link="leg1_foot"/>', '<child link="leg0_foot"/>')
            .replace('<link name="leg1_foot">', '<link name="leg1_foot_unused">'),
            "link 'leg0_foot' is the child of two joints: leg0_foot_joint, leg1_foot_joint",
        ),
    ],
)
def test_impossible_masses_sizes_and_joint_trees_are_refused_naming_the_field(
    tmp_path: Path, text: str, message: str
) -> None:
    with pytest.raises(RobotDescriptionError) as error:
        load_robot(write(tmp_path, text))
    assert message in str(error.value)
    assert str(tmp_path / "robot.urdf") in str(error.value)


def test_a_massless_link_welded_to_a_massive_one_is_accepted(tmp_path: Path) -> None:
    # a frame link of zero mass (a foot marker) is common; only a joint moving nothing is refused
    text = radial_urdf().replace(
        '<link name="leg0_foot">',
        f'<link name="leg0_foot"><inertial><mass value="0"/><inertia {ZERO_INERTIA}/></inertial>',
    )
    assert len(load_robot(write(tmp_path, text)).legs) == 6


def test_a_foot_list_of_the_wrong_length_says_how_many_feet(tmp_path: Path) -> None:
    write(tmp_path, radial_urdf())
    toml = write(
        tmp_path,
        'urdf = "robot.urdf"\n[feet]\nlinks = ["leg0_foot", "leg1_foot", '
        '"leg2_foot", "leg3_foot"]\n',
        "robot.toml",
    )
    with pytest.raises(RobotDescriptionError, match="found 4 feet"):
        load_robot(toml)


@pytest.mark.parametrize(
    ("name", "text", "hint"),
    [
        ("robot.xml", radial_urdf(), "this looks like XML: a URDF file is read by its .urdf name"),
        (
            "robot.xacro",
            radial_urdf().replace('<robot name="test">', '<robot xmlns:xacro="x" name="t">'),
            "this is a xacro file: expand it first",
        ),
    ],
)
def test_a_urdf_under_another_name_says_what_to_do(
    tmp_path: Path, name: str, text: str, hint: str
) -> None:
    with pytest.raises(RobotDescriptionError) as error:
        load_robot(write(tmp_path, text, name))
    assert f"{tmp_path / name}: invalid TOML" in str(error.value) and hint in str(error.value)


def test_geometry_sections_are_refused_on_a_urdf_robot(tmp_path: Path) -> None:
    write(tmp_path, radial_urdf())
    toml = write(tmp_path, 'urdf = "robot.urdf"\n[leg]\nfemur_length = 0.2\n', "robot.toml")
    with pytest.raises(RobotDescriptionError, match=r"\[leg\]: a URDF robot's geometry"):
        load_robot(toml)


def test_the_cli_refuses_a_bad_robot_file_with_exit_2_and_no_traceback(tmp_path: Path) -> None:
    path = write(tmp_path, radial_urdf(joints={3: 2}))
    result = CliRunner().invoke(
        main, ["run", str(ROOT / "graphs" / "lauron.beh"), "--robot", str(path), "--seconds", "0.1"]
    )
    assert result.exit_code == 2
    assert "leg 4 has 2 revolute joints" in result.output
    assert "Traceback" not in result.output


# ------------------------------------------------------------------ inverse kinematics


def test_closed_form_ik_round_trips_on_a_radial_robot() -> None:
    kin = HexapodKinematics(load_robot(ARACHNE))
    rng = np.random.default_rng(7)
    solved = 0
    for _ in range(300):
        leg = int(rng.integers(6))
        q = rng.uniform(kin.limits[leg, :, 0], kin.limits[leg, :, 1])
        foot = kin.foot_position(leg, q)
        result, reason = kin.solve(leg, foot)
        if reason is None:
            assert kin.foot_position(leg, result) == pytest.approx(foot, abs=1e-9)
            solved += 1
    assert solved > 100


def test_a_chain_that_is_not_yaw_pitch_pitch_uses_the_numerical_ik(tmp_path: Path) -> None:
    robot = load_robot(
        write(tmp_path, radial_urdf(tilt=0.3)),
    )
    kin = HexapodKinematics(robot)
    assert all(isinstance(leg, NumericLeg) for leg in kin.legs)
    rng = np.random.default_rng(11)
    for _ in range(40):
        leg = int(rng.integers(6))
        q = rng.uniform(-0.6, 0.6, size=3)
        foot = kin.foot_position(leg, q)
        result, reason = kin.solve(leg, foot)
        assert reason is None
        assert kin.foot_position(leg, result) == pytest.approx(foot, abs=1e-8)
        jacobian = kin.jacobian(leg, q)
        step = 1e-6
        numeric = np.array(
            [(kin.foot_position(leg, q + step * e) - foot) / step for e in np.eye(3)]
        ).T
        assert jacobian == pytest.approx(numeric, abs=1e-5)


def test_an_unreachable_target_names_leg_and_target() -> None:
    kin = HexapodKinematics(load_robot(ARACHNE))
    with pytest.raises(UnreachableError, match=r"leg R2 \(4\): foot position .* more than the"):
        kin.joint_angles(4, np.array((0.0, -0.6, -0.05)))


def test_numerical_ik_reports_an_unreachable_target(tmp_path: Path) -> None:
    kin = HexapodKinematics(load_robot(write(tmp_path, radial_urdf(tilt=0.3))))
    _, reason = kin.solve(0, np.array((1.0, 1.0, 0.0)))
    assert reason is not None and "numerical IK" in reason


# ------------------------------------------------------------------ meshes


def test_package_meshes_resolve_and_collide_by_a_box(tmp_path: Path) -> None:
    package = tmp_path / "share" / "testbot"
    (package / "meshes").mkdir(parents=True)
    (package / "meshes" / "cube.obj").write_text(CUBE_OBJ, encoding="utf-8")
    mesh = (
        '<collision><geometry><mesh filename="package://testbot/meshes/cube.obj"/>'
        "</geometry></collision>"
    )
    write(tmp_path, radial_urdf(coxa_collision=mesh))
    toml = write(tmp_path, 'urdf = "robot.urdf"\npackage_paths = ["share"]\n', "robot.toml")
    robot = load_robot(toml)
    assert robot.urdf is not None and robot.urdf.packages == {"testbot": package}
    sim = Simulation.create(robot=robot, settle_time=0.0)
    coxa = sim.model.legs[0].coxa
    shapes = [n.getShape().getType() for n in coxa.getShapeNodes() if n.hasCollisionAspect()]
    assert shapes == ["BoxShape"]
    kept = write(
        tmp_path,
        'urdf = "robot.urdf"\npackage_paths = ["share"]\nmesh_collision = "mesh"\n',
        "kept.toml",
    )
    sim = Simulation.create(robot=load_robot(kept), settle_time=0.0)
    coxa = sim.model.legs[0].coxa
    shapes = [n.getShape().getType() for n in coxa.getShapeNodes() if n.hasCollisionAspect()]
    assert shapes == ["MeshShape"]


def test_a_missing_package_or_mesh_is_one_clear_error(tmp_path: Path) -> None:
    mesh = '<collision><geometry><mesh filename="package://nobot/cube.obj"/></geometry></collision>'
    path = write(tmp_path, radial_urdf(coxa_collision=mesh))
    with pytest.raises(RobotDescriptionError, match="package 'nobot' not found"):
        load_robot(path)
    relative = mesh.replace("package://nobot/cube.obj", "meshes/none.stl")
    path = write(tmp_path, radial_urdf(coxa_collision=relative))
    with pytest.raises(RobotDescriptionError, match="file not found"):
        load_robot(path)


def test_a_branching_leg_a_foot_without_sphere_and_missing_limits_are_refused(
    tmp_path: Path,
) -> None:
    branch = radial_urdf().replace(
        "</robot>",
        '<link name="extra"/><joint name="extra_j" type="revolute"><parent link="leg0_link1"/>'
        '<child link="extra"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
        "</robot>",
    )
    with pytest.raises(RobotDescriptionError, match="branches after joint 'leg0_j1'"):
        load_robot(write(tmp_path, branch))
    no_sphere = radial_urdf().replace('<sphere radius="0.01"/>', '<box size="0.01 0.01 0.01"/>')
    with pytest.raises(RobotDescriptionError, match="has no sphere collision"):
        load_robot(write(tmp_path, no_sphere))
    write(tmp_path, no_sphere)
    toml = write(tmp_path, 'urdf = "robot.urdf"\n[feet]\nradius = 0.015\n', "robot.toml")
    assert load_robot(toml).foot_radius == pytest.approx(0.015)
    no_effort = radial_urdf().replace('effort="2" ', "", 1)
    with pytest.raises(RobotDescriptionError, match="without a positive effort"):
        load_robot(write(tmp_path, no_effort))


def test_an_unreachable_stance_names_the_leg(tmp_path: Path) -> None:
    write(tmp_path, radial_urdf())
    toml = write(tmp_path, 'urdf = "robot.urdf"\n[stance]\nheight = 0.5\n', "robot.toml")
    with pytest.raises(RobotDescriptionError, match="stance is not reachable: leg L1"):
        load_robot(toml)


def test_the_numerical_leg_has_the_batched_kinematics_too(tmp_path: Path) -> None:
    kin = HexapodKinematics(load_robot(write(tmp_path, radial_urdf(tilt=0.3))))
    q = np.random.default_rng(3).uniform(-0.6, 0.6, size=(4, 6, 3))
    assert np.array_equal(kin.foot_positions_many(q), [kin.foot_positions(pose) for pose in q])
    origins, axes = kin.joint_frames(2, q[0, 2])
    assert np.array(origins) == pytest.approx(kin.joint_axes(2, q[0, 2])[0])
    assert np.array(axes) == pytest.approx(kin.joint_axes(2, q[0, 2])[1])


def test_export_urdf_answers_help_instead_of_writing_a_file_named_help(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """`python -m behgraph.robot.export_urdf --help` wrote the URDF to a file named `--help`."""
    from behgraph.robot.export_urdf import main as export_main

    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as done:
        export_main(["--help"])
    assert done.value.code == 0 and "usage:" in capsys.readouterr().out
    assert list(tmp_path.iterdir()) == []
    assert export_main([str(tmp_path / "out.urdf")]) == 0
    assert (tmp_path / "out.urdf").read_text().startswith("<?xml")
