"""A re-capture pose the arm cannot reach is drawn again, then the viewing pose itself: a phone near
the edge of the reach must not end a game with an IK error."""

import numpy as np
from baxter2048 import kinematics
from baxter2048.robot import body as body_mod
from baxter2048.robot.settings import RobotSettings


class _Arm:
    def __init__(self, reachable_after: int):
        self.calls = 0
        self.reachable_after = reachable_after

    def fk(self, q):
        return np.eye(4)

    def ik(self, pose, seed):
        self.calls += 1
        if self.calls <= self.reachable_after:
            raise kinematics.UnreachablePoseError("out of reach", None)
        return np.full(7, 0.5)


def _body(arm):
    b = object.__new__(body_mod.Body)
    b.settings, b.camera_arm, b.view_q, b.rng = RobotSettings(), arm, np.zeros(7), np.random.default_rng(0)
    return b


def test_an_unreachable_recapture_pose_is_drawn_again():
    arm = _Arm(reachable_after=2)
    np.testing.assert_array_equal(_body(arm).recapture_q(), np.full(7, 0.5))
    assert arm.calls == 3


def test_when_no_draw_is_reachable_the_robot_looks_again_from_the_viewing_pose():
    arm = _Arm(reachable_after=10**6)
    b = _body(arm)
    q = b.recapture_q()
    np.testing.assert_array_equal(q, b.view_q)
    assert arm.calls == body_mod.RECAPTURE_DRAWS and q is not b.view_q


def test_a_recapture_round_the_board_turns_beside_a_direction_the_arm_cannot_go_before_it_steps_less():
    # Cells a glare patch hides up the image, an arm that cannot orbit that way two steps (a phone at
    # the edge of its reach): the second re-capture goes two steps 45 degrees beside it, not one step.
    from types import SimpleNamespace

    from baxter2048.robot.player import ORBIT_TURNS_RAD, RobotPlayer

    asked = []

    def orbit_q(towards, angle, seed=None):
        asked.append((np.round(towards / np.linalg.norm(towards), 3), round(angle, 3)))
        if abs(towards[0]) < 1e-9 and angle > 0.3:
            raise kinematics.UnreachablePoseError("out of reach", None)
        return np.full(7, angle)

    body = SimpleNamespace(world=SimpleNamespace(ctrl=np.zeros(7)), view_q=np.zeros(7),
                           tip_clearance=lambda q0, q1: 1.0, recapture_q=lambda away=None: None)
    player = SimpleNamespace(localizer=SimpleNamespace(estimate=object(), orbit_q=orbit_q), body=body,
                             settings=RobotSettings())
    q = RobotPlayer._recapture_q(player, np.array([0.0, -40.0]), orbits=1)
    assert np.allclose(q, 0.4)  # two steps of 0.2 rad
    assert asked[0][1] == 0.4 and np.allclose(asked[0][0], [0, -1])  # straight up first: out of reach
    c, s = np.cos(ORBIT_TURNS_RAD[1]), np.sin(ORBIT_TURNS_RAD[1])
    assert np.allclose(asked[1][0], [s, -c], atol=1e-3)  # then 45 degrees beside it, reached
    assert len(asked) == 2
