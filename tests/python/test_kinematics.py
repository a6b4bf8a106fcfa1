"""baxter2048.kinematics.Arm through the Python API: reference poses, Rethink's URDF, Jacobian,
IK round trips over the phone workspace, numpy conversions and error messages."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from baxter2048._paths import urdf_dir
from baxter2048.kinematics import Arm, KdlReference, UnreachablePoseError, default_urdf

REPO = Path(__file__).resolve().parents[2]
REFERENCE_URDF = REPO.parent / "shared" / "reference" / "baxter.urdf"
JOINTS = ["right_s0", "right_s1", "right_e0", "right_e1", "right_w0", "right_w1", "right_w2"]
READY = np.array([0.0, -0.6, 0.0, 1.2, 0.0, 1.0, 0.0])  # stylus down over the table


def random_qs(arm: Arm, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(arm.lower, arm.upper, size=(n, arm.dof))


def rotation_angle(Ra: np.ndarray, Rb: np.ndarray) -> float:
    c = (np.trace(Ra @ Rb.T) - 1.0) / 2.0
    return float(np.arccos(np.clip(c, -1.0, 1.0)))


def rot_x(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def rot_z(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def phone_pose(rng: np.random.Generator) -> np.ndarray:
    """Stylus tip down (any yaw, up to ~9 degrees of tilt) over a phone lying on the table:
    0.6-0.8 m in front of base, 0.2-0.45 m to its right (scene.xml: y = -0.4), z -0.2..0 (table
    height)."""
    axis_dir = rng.uniform(0, 2 * np.pi)
    tilt = rng.uniform(0, 0.15)
    k = np.array([np.cos(axis_dir), np.sin(axis_dir), 0.0])
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    tilt_R = np.eye(3) + np.sin(tilt) * K + (1 - np.cos(tilt)) * K @ K
    T = np.eye(4)
    T[:3, :3] = tilt_R @ rot_z(rng.uniform(-np.pi, np.pi)) @ rot_x(np.pi)
    T[:3, 3] = [rng.uniform(0.6, 0.8), rng.uniform(-0.45, -0.2), rng.uniform(-0.2, 0.0)]
    return T


@pytest.fixture(scope="module")
def arm() -> Arm:
    return Arm()


@pytest.fixture(scope="module")
def stylus_arm() -> Arm:
    return Arm(tip="stylus_tip")


def test_default_urdf_is_the_projects(arm):
    assert urdf_dir() == REPO / "urdf"
    assert Path(arm.source) == default_urdf() == REPO / "urdf" / "baxter_right_arm.urdf"
    assert arm.joint_names == JOINTS
    assert arm.base == "base" and arm.tip == "right_hand" and arm.dof == 7
    lower, upper = arm.limits
    assert lower.shape == upper.shape == (7,)
    np.testing.assert_allclose(lower[[1, 3]], [-2.147, -0.05])
    np.testing.assert_allclose(upper[[1, 3]], [1.047, 2.618])
    np.testing.assert_allclose(arm.damping, 0.7)
    for frame in ("stylus_tip", "right_hand_camera", "right_gripper", "torso", "base"):
        assert frame in arm.frame_names


def test_right_hand_at_pinocchios_reference_positions(arm):
    np.testing.assert_allclose(arm.fk(np.zeros(7))[:3, 3], [0.797461795, -0.992464634, 0.320976000],
                               atol=1e-9)
    q = [0.3, -0.5, 0.2, 1.0, -0.1, 0.8, 0.4]  # a list: converted
    np.testing.assert_allclose(arm.fk(q)[:3, 3], [0.823231113, -0.541266892, 0.113193115], atol=1e-9)


def test_fk_returns_a_fresh_4x4_float_array_and_batches_agree(arm):
    T = arm.fk(READY)
    assert T.shape == (4, 4) and T.dtype == np.float64
    np.testing.assert_allclose(T[3], [0, 0, 0, 1])
    np.testing.assert_allclose(T[:3, :3] @ T[:3, :3].T, np.eye(3), atol=1e-12)
    qs = random_qs(arm, 50, 1)
    batch = arm.fk_batch(qs)
    tips = arm.fk_batch(qs, "stylus_tip")
    for q, Tb, Tt in zip(qs, batch, tips):
        np.testing.assert_array_equal(Tb, arm.fk(q))
        np.testing.assert_array_equal(Tt, arm.fk_frame(q, "stylus_tip"))


# Rethink's URDF may not be copied into the project; its forward kinematics at 50 seeded configurations
# are kept as expected numbers instead (tests/data/rethink_fk.npz, made with Arm(<Rethink's baxter.urdf>,
# tip=frame).fk_batch on 2026-12-16; see tests/data/README.md). Beside ../shared the live check runs too.
RETHINK_FK = REPO / "tests" / "data" / "rethink_fk.npz"


@pytest.mark.parametrize("frame", ["right_hand", "right_hand_camera", "right_gripper"])
def test_agrees_with_rethinks_urdf(frame):
    ours = Arm(tip=frame)
    stored = np.load(RETHINK_FK)
    expected, qs = stored[frame], stored["q"]
    if REFERENCE_URDF.exists():  # the live comparison, at 1000 more configurations
        theirs = Arm(REFERENCE_URDF, tip=frame)
        assert ours.joint_names == theirs.joint_names
        qs = np.vstack([qs, random_qs(ours, 1000, 2)])
        expected = np.concatenate([expected, theirs.fk_batch(qs[len(expected):])])
    a = ours.fk_batch(qs)
    assert np.abs(a[:, :3, 3] - expected[:, :3, 3]).max() <= 1e-6
    assert max(rotation_angle(x[:3, :3], y[:3, :3]) for x, y in zip(a, expected)) <= 1e-6


def test_matches_kdls_own_solvers(arm):
    kdl = KdlReference(arm)
    for q in random_qs(arm, 100, 3):
        np.testing.assert_allclose(arm.fk(q), kdl.fk(q), atol=1e-12)
        np.testing.assert_allclose(arm.jacobian(q), kdl.jacobian(q), atol=1e-12)


def test_jacobian_matches_central_differences(arm):
    h = 1e-6
    for q in random_qs(arm, 50, 4):
        J = arm.jacobian(q)
        assert J.shape == (6, 7)
        numeric = np.zeros((6, 7))
        for i in range(7):
            dq = np.zeros(7)
            dq[i] = h
            Tp, Tm = arm.fk(q + dq), arm.fk(q - dq)
            numeric[:3, i] = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)
            W = (Tp[:3, :3] - Tm[:3, :3]) @ arm.fk(q)[:3, :3].T / (2 * h)  # skew(omega)
            numeric[3:, i] = [W[2, 1], W[0, 2], W[1, 0]]
        assert np.abs(J - numeric).max() <= 1e-6


def test_ik_round_trip_over_the_phone_workspace(stylus_arm):
    rng = np.random.default_rng(5)
    n, solved = 300, 0
    lower, upper = stylus_arm.limits
    for i in range(n):
        target = phone_pose(rng)
        try:
            q = stylus_arm.ik(target, READY, position_tolerance=1e-4, rotation_tolerance=1e-3, seed=i)
        except UnreachablePoseError:
            continue
        assert np.all(q >= lower) and np.all(q <= upper)
        T = stylus_arm.fk(q)
        assert np.linalg.norm(T[:3, 3] - target[:3, 3]) <= 1e-4
        assert rotation_angle(T[:3, :3], target[:3, :3]) <= 1e-3
        solved += 1
    assert solved >= 0.99 * n


def test_ik_from_the_default_start_and_position_only(stylus_arm):
    target = stylus_arm.fk(READY + 0.1)
    q = stylus_arm.ik(target)  # q0 = middle of the limits
    np.testing.assert_allclose(stylus_arm.fk(q), target, atol=1e-4)
    point = np.eye(4)
    point[:3, 3] = [0.7, -0.3, -0.1]
    q = stylus_arm.ik(point, READY, orientation_weight=0.0)
    assert np.linalg.norm(stylus_arm.fk(q)[:3, 3] - point[:3, 3]) <= 1e-5


def test_unreachable_pose_raises_with_the_best_try(stylus_arm):
    far = stylus_arm.fk(READY)
    far[0, 3] = 3.0
    with pytest.raises(UnreachablePoseError, match="unreachable.*reaches at most") as info:
        stylus_arm.ik(far, READY)
    assert isinstance(info.value, ValueError)
    assert not info.value.result.converged
    result = stylus_arm.solve_ik(far, READY)
    assert not result.converged and result.position_error > 2.0


def test_error_messages_say_what_and_where(arm, tmp_path):
    with pytest.raises(ValueError, match=r"expected length 7"):
        arm.fk(np.zeros(6))
    with pytest.raises(ValueError, match=r"expected length 7"):
        arm.jacobian(np.zeros((7, 1)))
    with pytest.raises(ValueError, match=r"right_e1.*not finite"):
        arm.fk([0, 0, 0, np.nan, 0, 0, 0])
    with pytest.raises(ValueError, match=r"unknown frame 'left_hand'.*frames there are: .*stylus_tip"):
        arm.fk_frame(READY, "left_hand")
    missing = tmp_path / "nope.urdf"
    with pytest.raises(ValueError, match=rf"URDF file '{missing}' cannot be read: No such file"):
        Arm(missing)
    broken = tmp_path / "broken.urdf"
    broken.write_text("<robot name='r'><link name='a'/><joint name='j' type='revolute'>"
                      "<parent link='a'/><child link='b'/></joint><link name='b'/></robot>")
    with pytest.raises(ValueError, match=rf"URDF file '{broken}' is malformed: .*does not specify limits"):
        Arm(broken)
    with pytest.raises(ValueError, match=r"no link 'hand'.*right_gripper"):
        Arm(tip="hand")
    with pytest.raises(ValueError, match=r"not a rotation"):
        arm.ik(np.diag([2.0, 1.0, 1.0, 1.0]), READY)
    with pytest.raises(ValueError, match=r"4x4"):
        arm.ik(np.eye(3), READY)
