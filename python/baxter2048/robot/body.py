"""The robot's body: everything the loop does to the world, with only what a real Baxter has -- joint
targets out, joint encoders and hand-camera pictures in, its own nominal kinematics and model.

It moves the arm (smooth joint trajectories through the servos), takes the hand camera's picture,
and swipes: each swipe is planned by the iLQR controller on the robot's own model (`RobotModel`: the
nominal scene with the phone where the robot believes it is, the arm in its measured state) and
executed in the world with the plan's feedback gains. It keeps one plan per direction.

After every move, picture and swipe the `witness` (the referee) is told; what the world reports about
a swipe (the execution's contact figures and touches) goes to it unread. The body neither reads the
game nor decides.
"""

from __future__ import annotations

import time

import numpy as np

from baxter2048 import control, kinematics, sim
from baxter2048.robot.settings import NoClearPath, RobotSettings, StylusUnreachable

RECAPTURE_DRAWS = 8  # re-capture poses drawn before looking again from the viewing pose itself

KNOT_S = 0.012  # one joint target per servo knot
# A stylus IK answer further off than this is no answer (its best try may put the arm anywhere); within
# it the touch's sensing absorbs the difference (a quarter of a descent step, a tenth of a degree).
STYLUS_IK_TOLERANCE_M = 5e-5
STYLUS_IK_TOLERANCE_RAD = 2e-3


# The robot's swipes: SwipeTaskSettings fields by name over the task's defaults (an 8 mm drag over the
# whole contact phase). A 3.4 mm drag between dwells (swipe_length 0.0034, dwell_start 5, dwell_end 4:
# a touch the panel splits makes one gesture at most) fell short of the game's 10 CSS px where the
# stylus met the glass early and dragged back to the start point: 394 / 400 at `nominal`, 383 / 400
# at `hard` (`baxter2048 swipes --trials 400 --seed 1`), against 400 / 400 and 385 / 400 with the
# defaults.
SWIPE_TASK: dict = {}

# The camera's distance to the glass at the viewing pose: turns the camera's speed into image speed.
VIEW_DISTANCE_M = 0.17


def min_jerk(q0: np.ndarray, q1: np.ndarray, duration: float, knot: float = KNOT_S) -> np.ndarray:
    """Joint targets from q0 to q1 along a minimum-jerk profile, one a knot."""
    n = max(1, int(round(duration / knot)))
    s = (np.arange(1, n + 1) / n)[:, None]
    return q0 + (q1 - q0) * (10 * s**3 - 15 * s**4 + 6 * s**5)


def min_jerk_profile(q0: np.ndarray, q1: np.ndarray, duration: float,
                     knot: float = KNOT_S) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(positions, velocities, accelerations) of the minimum-jerk move from q0 to q1 at the end of
    each knot (the knots of min_jerk)."""
    n = max(1, int(round(duration / knot)))
    s = (np.arange(1, n + 1) / n)[:, None]
    t = n * knot
    dq = np.asarray(q1, np.float64) - np.asarray(q0, np.float64)
    return (q0 + dq * (10 * s**3 - 15 * s**4 + 6 * s**5), dq / t * (30 * s**2 - 60 * s**3 + 30 * s**4),
            dq / t**2 * (60 * s - 180 * s**2 + 120 * s**3))


def min_jerk_time(q0: np.ndarray, q1: np.ndarray, max_velocity: np.ndarray, max_acceleration: np.ndarray,
                  knot: float = KNOT_S) -> float:
    """The shortest minimum-jerk move from q0 to q1 (whole knots, at least one) whose peak joint
    velocity (15/8 dq/T) and acceleration (10/sqrt(3) dq/T^2) stay within the limits."""
    dq = np.abs(np.asarray(q1, np.float64) - np.asarray(q0, np.float64))
    t = max(float(np.max(1.875 * dq / max_velocity)), float(np.sqrt(np.max(10 / np.sqrt(3) * dq / max_acceleration))))
    return knot * max(1, int(np.ceil(t / knot - 1e-9)))


def _rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues: the rotation by `angle` about the unit vector `axis`."""
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


class _NoWitness:
    def arm_moved(self) -> None: ...
    def captured(self, rgb) -> None: ...
    def before_swipe(self) -> None: ...
    def swiped(self, result) -> None: ...


class Body:
    """The arm, its hand camera and its swipes.

    world: the world the arm is in (the robot reads only its encoders, its camera and its clock);
    model: the robot's RobotModel (planning happens there). rng draws the re-capture poses. plans:
    swipe plans by action (per game: they depend on where the phone is believed to be). timings: a
    dict of seconds by stage ("move_to_view", "render", "solve", "swipe") that the body adds to;
    witness: gets what the world reports (the referee), or None.
    """

    knot_s = KNOT_S

    def __init__(self, world, model, settings: RobotSettings | None = None, rng: np.random.Generator | None = None,
                 plans: dict | None = None, timings: dict | None = None, witness=None):
        self.world = world
        self.model = model
        self.settings = settings or RobotSettings()
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self.timings = timings if timings is not None else {}
        self.witness = witness if witness is not None else _NoWitness()
        self.camera_arm = kinematics.Arm(tip="right_hand_camera")
        self.stylus_arm = kinematics.Arm(tip="stylus_tip")
        self.home_q = np.asarray(sim.VIEWING_Q, dtype=np.float64)
        self.view_q = self.home_q.copy()
        self.gains = np.asarray(world.servo_gains, dtype=np.float64)
        self.max_velocity = np.asarray(self.camera_arm.velocity_limits, dtype=np.float64)  # the URDF's
        self.max_acceleration = np.asarray(self.settings.joint_acceleration_limits, dtype=np.float64)
        self._focal_px = float(world.camera_intrinsics()[0, 0])
        self.last_image: np.ndarray | None = None
        # The arm starts at rest at its home (the nominal viewing) pose: the world's initial condition.
        world.set_qpos(self.home_q)
        world.step(1, ctrl=self.home_q)
        self._stylus_ik = control.stylus_ik(model.world)
        self.controller = self._make_controller()
        self.plans: dict[int, object] = plans if plans is not None else {}
        # Directions whose swipes press deeper than press_margin_m (press_deeper): (extra m, the planner
        # on a model whose phone lies that much lower).
        self.deeper: dict[int, tuple[float, control.SwipeController]] = {}
        # The board pose (4 x 4, base frame) whose glass the moves keep clear of while a localization
        # has an estimate the model's phone does not have yet; None: the model's glass.
        self.clearance_board: np.ndarray | None = None

    def _make_controller(self) -> control.SwipeController:
        return control.SwipeController(self.model.world, threads=self.settings.planner_threads,
                                       max_iterations=self.settings.max_iterations, task=SWIPE_TASK)

    def _time(self, stage: str, seconds: float) -> None:
        self.timings[stage] = self.timings.get(stage, 0.0) + seconds

    # ------------------------------------------------------------------ what the robot knows of itself
    def joints(self) -> tuple[np.ndarray, np.ndarray]:
        """(q, qdot) from the joint encoders."""
        return np.asarray(self.world.qpos, dtype=np.float64)[:7], np.asarray(self.world.qvel, dtype=np.float64)[:7]

    def camera_intrinsics(self) -> np.ndarray:
        """The hand camera's believed intrinsics (the scene's nominal camera, the simulator's convention)."""
        return self.world.camera_intrinsics()

    def camera_pose(self, q: np.ndarray) -> np.ndarray:
        """The hand camera's believed pose at joints q (nominal URDF; OpenCV's camera frame)."""
        return self.camera_arm.fk(q)

    def camera_q(self, pose: np.ndarray, seed: np.ndarray) -> np.ndarray:
        """Joints that put the believed camera at `pose` (UnreachablePoseError, a ValueError, if none)."""
        return self.camera_arm.ik(pose, seed)

    def stylus_tip(self, q: np.ndarray) -> np.ndarray:
        return self.stylus_arm.fk(q)[:3, 3]

    def stylus_jacobian(self, q: np.ndarray) -> np.ndarray:
        return self.stylus_arm.jacobian(q)

    def stylus_q(self, position: np.ndarray, axis: np.ndarray, seed: np.ndarray | None = None) -> np.ndarray:
        """Joints that put the stylus tip at `position` pointing along `axis` (the robot's model's IK).
        StylusUnreachable (a RobotFailure) when the IK does not converge: its best try may put the arm
        anywhere (a metre off, for a phone at the edge of reach)."""
        position = np.asarray(position, np.float64)
        r = self._stylus_ik.solve(position, np.asarray(axis, np.float64),
                                  self.view_q if seed is None else np.asarray(seed, np.float64))
        if not (r.position_error <= STYLUS_IK_TOLERANCE_M and r.axis_error <= STYLUS_IK_TOLERANCE_RAD):
            raise StylusUnreachable(f"the stylus cannot reach ({1e3 * position[0]:.1f}, {1e3 * position[1]:.1f}, "
                                    f"{1e3 * position[2]:.1f}) mm (IK: {1e3 * r.position_error:.2f} mm, "
                                    f"{np.degrees(r.axis_error):.2f} deg off)")
        return np.asarray(r.q, dtype=np.float64)

    # ------------------------------------------------------------------ arm and camera
    def set_view(self, q: np.ndarray) -> None:
        """The viewing pose from now on (where the phone is believed to be)."""
        self.view_q = np.asarray(q, dtype=np.float64).copy()

    def recapture_q(self, away: np.ndarray | None = None) -> np.ndarray:
        """A viewing pose moved across the board (settings.recapture_shift_m) and tilted a little
        (recapture_tilt_rad), solved by IK. The shift's direction in the image plane is `away` (image
        px, x right, y down: from the board's centre towards the cells the last pictures could not
        read) when given -- the glare patch on the glass moves with the camera, so it slides off them
        and off the board -- else random. A phone near the edge of the arm's reach can put a drawn
        pose out of it: up to RECAPTURE_DRAWS draws (random directions after the first), then the
        viewing pose itself (the next picture still differs: the light, the noise, the app)."""
        s = self.settings
        pose0 = self.camera_arm.fk(self.view_q)
        for draw in range(RECAPTURE_DRAWS):
            angle = self.rng.uniform(0.0, 2.0 * np.pi)
            shift = s.recapture_shift_m
            if draw == 0 and away is not None and np.linalg.norm(away) > 0:
                angle = float(np.arctan2(away[1], away[0]))  # the arm's camera frame: x right, y down in the image
                shift = s.recapture_away_shift_m
            axis = self.rng.normal(size=3)
            axis /= np.linalg.norm(axis)
            pose = pose0.copy()
            pose[:3, 3] += shift * (np.cos(angle) * pose[:3, 0] + np.sin(angle) * pose[:3, 1])
            pose[:3, :3] = pose[:3, :3] @ _rotation(axis, s.recapture_tilt_rad)
            try:
                return self.camera_arm.ik(pose, self.view_q)
            except kinematics.UnreachablePoseError:
                continue
        return self.view_q.copy()

    def move_time(self, q0: np.ndarray, q1: np.ndarray) -> float:
        """Seconds of the joint move from q0 to q1: the shortest within the joints' limits, at least
        settings.move_time_s."""
        return max(self.settings.move_time_s, min_jerk_time(q0, q1, self.max_velocity, self.max_acceleration))

    def servo_targets(self, q0: np.ndarray, q1: np.ndarray, duration: float) -> np.ndarray:
        """Joint targets, one a knot, that make the arm itself follow the minimum-jerk move from q0 to
        q1: each leads the path by what the position servo needs to give the torque the robot's model
        asks for there (inverse dynamics: inertia, Coriolis, joint damping; gravity is compensated),
        u = q + (tau + kv qdot) / kp. The servos lag a plain path by ~kv/kp = 50-100 ms, and the view
        would not be steady until long after the targets stopped."""
        pos, vel, acc = min_jerk_profile(q0, q1, duration)
        kp, kv = self.gains[:, 0], self.gains[:, 1]
        core = self.model.world.core
        tau = np.array([core.inverse_dynamics(p, v, a) for p, v, a in zip(pos, vel, acc)])
        return pos + (tau + kv * vel) / kp

    def image_speed(self, q: np.ndarray, qdot: np.ndarray) -> float:
        """px/s: a bound on how fast the scene moves across the hand camera's image at joints q moving
        at qdot (the believed camera's Jacobian; the glass VIEW_DISTANCE_M away)."""
        v = self.camera_arm.jacobian(q) @ qdot
        return self._focal_px * (float(np.linalg.norm(v[3:])) + float(np.linalg.norm(v[:3])) / VIEW_DISTANCE_M)

    def steady(self) -> bool:
        """Is the view steady enough for a picture (settings.steady_px_s), by the encoders?"""
        q, qdot = self.joints()
        return self.image_speed(q, qdot) <= self.settings.steady_px_s

    def move_to(self, q_target: np.ndarray, duration: float | None = None, settle: float | None = None) -> None:
        """A smooth joint trajectory from the servo targets to q_target, then a hold: `settle` seconds,
        or by default until the view is steady (at most settings.settle_s). By default the move is the
        shortest within the joints' limits, with servo targets that lead it (servo_targets); a given
        `duration` (the touch's slow probing steps) plays the minimum-jerk targets themselves."""
        t0 = time.perf_counter()
        s = self.settings
        q_target = np.asarray(q_target, dtype=np.float64)
        q_from = np.asarray(self.world.ctrl, dtype=np.float64)[:7]
        if duration is None:
            traj = self.servo_targets(q_from, q_target, self.move_time(q_from, q_target))
        else:
            traj = min_jerk(q_from, q_target, duration)
        if settle is not None:
            hold = np.repeat(q_target[None], max(1, int(round(settle / KNOT_S))), axis=0)
            self.world.follow(np.vstack([traj, hold]))  # what it returns is the touch log: the world's, unread
        else:
            self.world.follow(traj)
            for _ in range(int(round(s.settle_s / KNOT_S))):
                if self.steady():
                    break
                self.world.follow(q_target[None])
        self.witness.arm_moved()
        self._time("move_to_view", time.perf_counter() - t0)

    def _clearance_plane(self) -> tuple[np.ndarray, np.ndarray]:
        """(normal, a point) of the believed glass: the board pose clearance_board while a localization
        has one, else the model's glass."""
        if self.clearance_board is not None:
            board = np.asarray(self.clearance_board, np.float64)
            return board[:3, 2].copy(), board[:3, 3].copy()
        screen = self.model.screen
        return np.asarray(screen.normal, np.float64), np.asarray(screen.center, np.float64)

    def tip_clearance(self, q0: np.ndarray, q1: np.ndarray, samples: int = 25) -> float:
        """m: the lowest the stylus tip comes over the plane of the believed glass along the straight
        joint path from q0 to q1 (the robot's own kinematics)."""
        n, c = self._clearance_plane()
        q0, q1 = np.asarray(q0, np.float64), np.asarray(q1, np.float64)
        return min(float((self.stylus_tip(q0 + (q1 - q0) * a) - c) @ n) for a in np.linspace(0.0, 1.0, samples))

    def _lifted(self, q: np.ndarray, lift: float) -> np.ndarray:
        """q with the camera moved `lift` m along the believed glass' normal (same orientation)."""
        pose = self.camera_arm.fk(q)
        pose[:3, 3] += lift * self._clearance_plane()[0]
        return self.camera_arm.ik(pose, q)

    def move_clear(self, q_target: np.ndarray) -> None:
        """move_to(q_target), by way of lifted poses when the straight joint path would bring the stylus
        tip nearer the believed glass than settings.tip_clearance_m (a roll of the wrist sweeps the stylus
        round under the camera: 21 mm into the glass between two calibration views of a phone, before):
        the start lifted along the glass' normal, over to the target lifted alike, down to it.
        RobotFailure when no lift up to 0.2 m clears it."""
        q_target = np.asarray(q_target, dtype=np.float64)
        q_from = np.asarray(self.world.ctrl, dtype=np.float64)[:7]
        need = self.settings.tip_clearance_m
        if self.tip_clearance(q_from, q_target) >= need:
            self.move_to(q_target)
            return
        for lift in (0.05, 0.1, 0.2):
            try:
                path = [q_from, self._lifted(q_from, lift), self._lifted(q_target, lift), q_target]
            except kinematics.UnreachablePoseError:
                continue
            # The segments up and down may start or end below the clearance (a pose near the glass):
            # they must not go lower than their ends.
            ends = [self.tip_clearance(a, a, 1) for a in path]
            if all(self.tip_clearance(a, b) >= min(need, ea, eb) - 1e-4
                   for a, b, ea, eb in zip(path, path[1:], ends, ends[1:])):
                for q in path[1:]:
                    self.move_to(q)
                return
        raise NoClearPath(f"no path to the pose keeps the stylus {1e3 * need:.0f} mm over the glass "
                          f"(lifted up to 0.2 m)")

    def hold(self, seconds: float) -> None:
        """Keeps the arm where it is for `seconds` (waiting for the screen)."""
        self.move_to(np.asarray(self.world.ctrl, dtype=np.float64)[:7], duration=KNOT_S, settle=seconds)

    def capture(self) -> np.ndarray:
        """The hand camera's picture, H x W x 3 uint8 RGB."""
        t0 = time.perf_counter()
        rgb = self.world.hand_image()
        self._time("render", time.perf_counter() - t0)
        self.last_image = rgb
        self.witness.captured(rgb)
        return rgb

    # ------------------------------------------------------------------ swipes
    def phone_placed(self) -> None:
        """The phone was placed anew in the model: the planner takes a fresh copy of the model (it
        plans on its own copy, made when it is built) and plans made for the old place are dropped."""
        self.controller = self._make_controller()
        self.plans.clear()
        self.deeper.clear()

    def press_deeper(self, action: int, step_m: float, max_m: float) -> float:
        """The swipes for `action` are planned step_m deeper into the glass from now on, at most max_m
        deeper in all (a swipe the board ignored though the glass lies where it is believed: the true
        arm stopped short of it, a few tenths of a millimetre above). Returns the extra depth (m)."""
        extra = min(self.deeper.get(action, (0.0, None))[0] + step_m, max_m)
        normal = np.asarray(self.model.screen.normal, dtype=np.float64)
        pose = np.asarray(self.model.world.core.body_pose("phone"), dtype=np.float64).copy()
        lowered = pose.copy()
        lowered[:3, 3] -= extra * normal
        self.model.world.core.set_body_pose("phone", lowered)
        try:
            controller = self._make_controller()  # its dynamics: its own copy of the model, phone lowered
            controller.screen = self.model.screen  # its reference: the lowered glass (else the model's at each plan)
            self.deeper[action] = (extra, controller)
        finally:
            self.model.world.core.set_body_pose("phone", pose)
        self.plans.pop(action, None)
        return extra

    def plan(self, action: int, fresh: bool = False):
        """(plan, seconds) for a swipe, on the robot's model in the arm's measured state: made once
        per direction, re-solved warm when `fresh` (or with replan_every_move)."""
        t0 = time.perf_counter()
        q, qdot = self.joints()
        self.model.sync_arm(q, qdot, np.asarray(self.world.ctrl, dtype=np.float64))
        cached = self.plans.get(action)
        controller = self.deeper[action][1] if action in self.deeper else self.controller
        if cached is None:
            plan = controller.plan(action)
        elif fresh or self.settings.replan_every_move:
            plan = controller.replan(cached, 0)
        else:
            plan = cached
        self.plans[action] = plan
        solve = time.perf_counter() - t0
        self._time("solve", solve)
        return plan, solve

    def intended_offset(self) -> np.ndarray:
        """m, base frame: where the true tip lands from where the model's arm goes -- the sag the touches
        felt. The plans aim at the model's glass, which lies at the believed glass moved against the sag
        and press_margin_m into it (RobotModel.place_phone): the tip is wanted at a plan's reference
        plus this (pressing press_margin_m into the believed glass)."""
        believed = self.model.geometry.screen(self.model.board)
        normal = np.asarray(believed.normal, np.float64)
        return (np.asarray(believed.center, np.float64) - np.asarray(self.model.screen.center, np.float64)
                - self.settings.press_margin_m * normal)

    def swipe(self, action: int, fresh: bool = False):
        """(control.SwipeResult, plan, solve seconds): the swipe for `action` executed in the world
        with its feedback gains. The result goes to the witness; the loop may use the plan only."""
        if np.max(np.abs(np.asarray(self.world.ctrl, dtype=np.float64)[:7] - self.view_q)) > 1e-9:
            self.move_to(self.view_q)  # plans start at the viewing pose (a picture may have been taken elsewhere)
        plan, solve = self.plan(action, fresh)
        self.witness.before_swipe()
        t0 = time.perf_counter()
        result = control.execute(self.world, plan, feedback=self.settings.swipe_feedback,
                                 intended_offset=self.intended_offset())
        self._time("swipe", time.perf_counter() - t0)
        self.witness.swiped(result)
        return result, plan, solve
