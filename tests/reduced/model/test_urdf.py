"""The URDF writer: loads in Pinocchio and PyBullet, masses, CoM and inertias against references."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pybullet as pb
import pytest
from scipy.spatial.transform import Rotation

from reduced.model.morphology import Legs, Morphology
from reduced.model.robot import RobotModel
from reduced.model.urdf import box_inertia, combined_inertial, link_boxes

ATOL_COM = 1e-9  # [m]
ATOL_MASS = 1e-12  # [kg]
RTOL_INERTIA_GRID = 2e-3  # midpoint-rule integration on a 24³ grid per box


def _hand_com(morph: Morphology, q: np.ndarray) -> tuple[float, np.ndarray]:
    """Total mass and CoM by a hand-written chain walk (scipy rotations, morphology numbers)."""
    R = np.eye(3)
    p = np.zeros(3)
    total, moment = 0.0, np.zeros(3)
    for k in range(morph.n_links):
        if k > 0:
            p = p + R @ np.array([morph.module.pitch, 0.0, 0.0])
            axis = [0, 1, 0] if morph.roles[k - 1] == "vertical" else [0, 0, 1]
            R = R @ Rotation.from_rotvec(np.array(axis) * q[k - 1]).as_matrix()
        for box in link_boxes(morph, k):
            total += box.mass
            moment += box.mass * (p + R @ np.array(box.xyz))
    return total, moment / total


def _pybullet_mass_com(urdf_path: Path, q: np.ndarray) -> tuple[float, np.ndarray]:
    client = pb.connect(pb.DIRECT)
    try:
        body = pb.loadURDF(
            str(urdf_path), flags=pb.URDF_USE_INERTIA_FROM_FILE, physicsClientId=client
        )
        for j, angle in enumerate(q):
            pb.resetJointState(body, j, float(angle), physicsClientId=client)
        n = pb.getNumJoints(body, physicsClientId=client)
        masses = [pb.getDynamicsInfo(body, -1, physicsClientId=client)[0]]
        centres = [pb.getBasePositionAndOrientation(body, physicsClientId=client)[0]]
        for j in range(n):
            masses.append(pb.getDynamicsInfo(body, j, physicsClientId=client)[0])
            centres.append(
                pb.getLinkState(body, j, computeForwardKinematics=1, physicsClientId=client)[0]
            )
        masses = np.array(masses)
        return float(masses.sum()), masses @ np.array(centres) / masses.sum()
    finally:
        pb.disconnect(client)


MORPHS = [
    Morphology.reference(0.0),
    Morphology.reference(11.0),
    Morphology(legs=Legs(length=0.08, tilt=math.radians(25.0), modules=(1, 4, 9))),
]


@pytest.mark.parametrize("morph", MORPHS)
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_mass_and_com_agree_pinocchio_pybullet_hand(
    morph: Morphology, seed: int, tmp_path: Path
) -> None:
    """Total mass and CoM agree between Pinocchio, PyBullet and a hand sum at random shapes."""
    model = RobotModel.from_morphology(morph)
    q = np.random.default_rng(seed).uniform(-1.5, 1.5, model.n_joints)
    urdf = tmp_path / "robot.urdf"
    urdf.write_text(model.urdf)
    hand_mass, hand_com = _hand_com(morph, q)
    pb_mass, pb_com = _pybullet_mass_com(urdf, q)
    assert model.total_mass == pytest.approx(hand_mass, abs=ATOL_MASS)
    assert pb_mass == pytest.approx(hand_mass, abs=ATOL_MASS)
    np.testing.assert_allclose(model.com(q), hand_com, atol=ATOL_COM)
    np.testing.assert_allclose(pb_com, hand_com, atol=ATOL_COM)


def test_straight_chain_com_closed_form(limbless: RobotModel) -> None:
    """Straight limbless chain: CoM on the axis at Σ m_k (k + ½) pitch / M."""
    morph = Morphology.reference(0.0)
    pitch = morph.module.pitch
    masses = np.array([morph.link_mass(k) for k in range(morph.n_links)])
    x = float(np.sum(masses * (np.arange(morph.n_links) + 0.5) * pitch) / masses.sum())
    np.testing.assert_allclose(limbless.com(np.zeros(9)), [x, 0.0, 0.0], atol=ATOL_COM)


def test_module_inertia_closed_form(limbless: RobotModel) -> None:
    """A limbless module link's inertia is the solid cuboid's m/12·(b²+c², a²+c², a²+b²)."""
    mod = Morphology.reference(0.0).module
    a, b, c, m = mod.length, mod.width, mod.height, mod.mass
    expected = m / 12 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b])
    inertia = limbless.pin_model.inertias[3]  # link_2
    np.testing.assert_allclose(inertia.inertia, expected, atol=1e-15)
    np.testing.assert_allclose(inertia.lever, [mod.pitch / 2, 0, 0], atol=1e-15)


def _grid_inertia(morph: Morphology, k: int, n: int = 24) -> tuple[np.ndarray, np.ndarray]:
    """Inertia about the link's CoM by midpoint integration of every box's volume."""
    samples, weights = [], []
    for box in link_boxes(morph, k):
        axes = [(np.arange(n) + 0.5) / n * s - s / 2 for s in box.size]
        local = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
        rot = Rotation.from_euler("xyz", box.rpy).as_matrix()
        samples.append(local @ rot.T + np.array(box.xyz))
        weights.append(np.full(len(local), box.mass / len(local)))
    pts, w = np.concatenate(samples), np.concatenate(weights)
    com = w @ pts / w.sum()
    r = pts - com
    inertia = np.einsum(
        "p,pij->ij",
        w,
        np.einsum("pk,pk->p", r, r)[:, None, None] * np.eye(3) - np.einsum("pi,pj->pij", r, r),
    )
    return com, inertia


def test_legged_link_inertia_against_integration() -> None:
    """A link with tilted legs: combined inertia equals numerical volume integration."""
    morph = Morphology(legs=Legs(length=0.11, tilt=math.radians(30.0)))
    boxes = link_boxes(morph, 2)
    _, com, inertia = combined_inertial(boxes)
    grid_com, grid_inertia = _grid_inertia(morph, 2)
    np.testing.assert_allclose(com, grid_com, atol=1e-9)
    np.testing.assert_allclose(inertia, grid_inertia, rtol=RTOL_INERTIA_GRID, atol=1e-9)


def test_box_inertia_is_symmetric_positive() -> None:
    """Cuboid inertia obeys the triangle inequality of principal moments."""
    i = np.diag(box_inertia(0.1, (0.05, 0.035, 0.02)))
    assert i[0] + i[1] >= i[2] and i[1] + i[2] >= i[0] and i[0] + i[2] >= i[1]


def test_urdf_joint_limits_and_names(legged: RobotModel, tmp_path: Path) -> None:
    """PyBullet reads the joint names, limits, effort and velocity that the morphology sets."""
    morph = Morphology.reference(11.0)
    path = tmp_path / "r.urdf"
    path.write_text(legged.urdf)
    client = pb.connect(pb.DIRECT)
    try:
        body = pb.loadURDF(str(path), physicsClientId=client)
        infos = [pb.getJointInfo(body, j, physicsClientId=client) for j in range(9)]
    finally:
        pb.disconnect(client)
    assert [i[1].decode() for i in infos] == list(legged.joint_names)
    for info in infos:
        assert info[2] == pb.JOINT_REVOLUTE
        assert info[8:12] == pytest.approx(
            (
                -morph.module.joint_limit,
                morph.module.joint_limit,
                morph.module.stall_torque,
                morph.module.no_load_speed,
            )
        )


def test_leg_tips_below_horizontal_with_tilt() -> None:
    """A positive tilt lowers both leg tips: the lowest leg corner is below the module bottom."""
    morph = Morphology(legs=Legs(length=0.1, tilt=math.radians(20.0)))
    model = RobotModel.from_morphology(morph)
    pts = model.points_local[model.point_link == 0]
    bottom = -morph.module.height / 2
    tip_drop = 0.1 * math.sin(math.radians(20.0))
    assert pts[:, 2].min() == pytest.approx(bottom - tip_drop, abs=2e-3)
    assert pts[:, 1].max() == pytest.approx(-pts[:, 1].min(), abs=1e-12)


MOUNT_ATOL = 1e-12  # [m]
# SHA-256 of the 11 cm reference robot's URDF before legs.mount existed (commit 7d06b88)
REFERENCE_11CM_URDF_SHA256 = "3825cebad1badb9df27472c6fbf551e45a7e592c7fa9c20c1b189c37816f2e9e"


@pytest.mark.parametrize("mount", [0.0, 0.5, 1.0])
def test_legs_mount_places_the_bars_from_the_ventral_to_the_dorsal_edge(mount: float) -> None:
    """mount 0 is flush with the ventral face, 1 with the dorsal face, 0.5 centred."""
    morph = Morphology(legs=Legs(length=0.11, mount=mount))
    h, t = morph.module.height, morph.legs.thickness
    legs = [b for b in link_boxes(morph, 0) if b.name.startswith("leg")]
    expected = {0.0: -h / 2 + t / 2, 0.5: 0.0, 1.0: h / 2 - t / 2}[mount]
    assert [b.xyz[2] for b in legs] == pytest.approx([expected] * 2, abs=MOUNT_ATOL)


def test_default_mount_leaves_the_urdf_byte_identical() -> None:
    """The reference legged robot's URDF is the one written before the mount field existed."""
    import hashlib

    from reduced.model.urdf import write_urdf

    text = write_urdf(Morphology.reference(11))
    assert hashlib.sha256(text.encode()).hexdigest() == REFERENCE_11CM_URDF_SHA256


@pytest.mark.parametrize("mount", [-0.1, 1.5, float("nan")])
def test_mount_outside_the_side_face_is_rejected(mount: float) -> None:
    """A mount below the ventral or above the dorsal edge raises naming legs.mount."""
    from reduced.errors import InvalidMorphology

    with pytest.raises(InvalidMorphology, match=r"legs\.mount"):
        Legs(length=0.11, mount=mount)


@pytest.mark.parametrize("pairs", [2, 3])
def test_leg_pairs_spread_along_the_module_and_add_their_mass(pairs: int) -> None:
    """p pairs per link: 2p bars, left/right mirror images, their centres at the middles of p
    equal slices of the module box along x; the robot weighs 2p bar masses more per link
    than with no legs, and Pinocchio's total mass agrees."""
    morph = Morphology(legs=Legs(length=0.11, pairs=pairs))
    mod = morph.module
    bars = [b for b in link_boxes(morph, 0) if b.name.startswith("leg")]
    assert len(bars) == 2 * pairs
    xs = sorted({round(b.xyz[0], 12) for b in bars})
    start = mod.pitch / 2 - mod.length / 2
    assert xs == pytest.approx([start + mod.length * (k + 0.5) / pairs for k in range(pairs)])
    ys = sorted(b.xyz[1] for b in bars)
    assert ys == pytest.approx(sorted(-y for y in ys), abs=MOUNT_ATOL)
    legless = RobotModel.from_morphology(Morphology())
    legged = RobotModel.from_morphology(morph)
    added = 2 * pairs * len(morph.leg_links) * morph.legs.bar_mass
    assert legged.total_mass - legless.total_mass == pytest.approx(added, abs=ATOL_MASS)


def test_leg_pairs_round_trip_the_toml(tmp_path: Path) -> None:
    """legs.pairs is read back from the TOML the morphology writes."""
    morph = Morphology(legs=Legs(length=0.11, pairs=2))
    path = tmp_path / "robot.toml"
    path.write_text(morph.to_toml())
    assert Morphology.from_toml(path) == morph


@pytest.mark.parametrize("pairs", [0, 1.5, True, 9])
def test_bad_leg_pairs_are_rejected(pairs: object) -> None:
    """A pair count that is not an integer ≥ 1, or bars that do not fit side by side on the
    module (9 × 6 mm > 50 mm), raise naming legs.pairs."""
    from reduced.errors import InvalidMorphology

    with pytest.raises(InvalidMorphology, match=r"legs\.pairs"):
        Morphology(legs=Legs(length=0.11, pairs=pairs))
