"""Swipes executed with the tangential feedback (control.execute(..., feedback="tangential")): the
plan's targets corrected by the stylus tip's lag in the plane of the glass only. In a true arm weaker and
heavier than the robot's model on a grippier glass it tracks the robot's swipe better than the plan open
loop does and presses no harder."""

from __future__ import annotations

import numpy as np
import pytest
from baxter2048 import control, sim, swipes

# `baxter2048 swipes --reality nominal --seed 1`'s trial 108: its world (servos x0.76, link masses x1.15,
# glass friction 0.56) and its start joints (the 109th draw of the trials' perturbations).
WORLD_SEED, DIRECTION = 110, "up"


def start_offset() -> np.ndarray:
    rng = np.random.default_rng(1)
    return [rng.uniform(-0.02, 0.02, size=7) for _ in range(109)][-1]


@pytest.fixture(scope="module")
def swipes_by_feedback():
    """{feedback: (plan, result)}: the robot's swipe (the phone found, the plan made on its own model,
    executed as the robot executes it) in that world, open loop and with the tangential feedback."""
    out = {}
    for feedback in (False, "tangential"):
        rs = swipes.RobotSwipe(sim.scene_path(None), "nominal", WORLD_SEED, 2, 15, {}, feedback)
        out[feedback] = rs.swipe(DIRECTION, start_offset())
    return out


def test_the_plan_carries_the_tips_jacobian_along_it(swipes_by_feedback):
    plan, _ = swipes_by_feedback[False]
    J = np.asarray(plan.tip_jacobian)
    assert J.shape == (len(plan.x), 3, 7) and np.isfinite(J).all()
    # Between two knots the tip moves by J dq, to first order.
    dq = np.diff(np.asarray(plan.x)[:, :7], axis=0)
    dp = np.diff(np.asarray(plan.predicted_tip), axis=0)
    predicted = np.einsum("tij,tj->ti", J[:-1], dq)
    assert np.abs(dp - predicted).max() < 0.05 * np.abs(dp).max() + 1e-6


def test_tangential_feedback_tracks_better_than_open_loop_and_presses_no_harder(swipes_by_feedback):
    (_, open_loop), (_, tangential) = swipes_by_feedback[False], swipes_by_feedback["tangential"]
    assert open_loop.registered_intended and tangential.registered_intended and len(tangential.touches) == 1
    # Measured: 1.19 mm RMS (2.86 mm at worst) open loop, 0.24 mm (0.67 mm) tangential.
    assert open_loop.tracking_rms_mm > 1.0
    assert tangential.tracking_rms_mm < 0.6 * open_loop.tracking_rms_mm
    assert tangential.tracking_max_mm < 0.6 * open_loop.tracking_max_mm
    # 2.11 N both.
    assert tangential.peak_force_n < min(5.0, open_loop.peak_force_n + 0.5)


def test_feedback_modes_by_name():
    assert control.feedback_mode(True) == control.SwipeFeedback.FULL
    assert control.feedback_mode(False) == control.SwipeFeedback.OPEN_LOOP
    assert control.feedback_mode("tangential") == control.SwipeFeedback.TANGENTIAL
    with pytest.raises(ValueError, match="tangential"):
        control.feedback_mode("sideways")
