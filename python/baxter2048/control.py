"""iLQR swipes on the MuJoCo world (the C++ core's cpp/control), numpy in and out.

    from baxter2048 import sim, control
    world = sim.World()
    world.set_qpos(sim.VIEWING_Q)
    controller = control.SwipeController(world)
    plan = controller.plan("up")            # iLQR from the arm's current state (GIL released)
    result = controller.execute(plan)       # u_t = u_bar_t + K_t (x_t - x_bar_t) in the world
    result.registered_intended, result.peak_force_n, result.tracking_rms_mm

or, one-shot: `plan = control.plan_swipe(world, "up")` and `control.execute(world, plan)`.
Settings are the C++ structs (SwipePlannerSettings and the IlqrSettings, SwipeCostSettings, ... in
it), set field by field; `set_fields` sets them by name. The planner plans on the world's true screen
frame unless it is given another (`SwipeController.screen`). A phone out of reach raises
`UnreachableWaypoint` (a ValueError) naming the waypoint; a solve that does not converge returns its
best trajectory with `plan.warnings` set, each also logged (INFO; the CLI shows it with -v): an
outcome the planner and the robot loop handle by design, not an alarm.
"""

from __future__ import annotations

import logging

import numpy as np

from baxter2048 import _core, game, sim

log = logging.getLogger(__name__)

_control = _core.control
UnreachableWaypoint = _control.UnreachableWaypoint
SwipePlan = _control.SwipePlan
SwipeExecution = _control.SwipeExecution
SwipePlannerSettings = _control.SwipePlannerSettings
IlqrSettings = _control.IlqrSettings
RegularizationType = _control.RegularizationType
FiniteDifferenceMode = _control.FiniteDifferenceMode
ArmIk = _control.ArmIk  # ArmIk(world.core, frame="stylus_tip", camera=False, settings=ArmIkSettings())
ArmIkSettings = _control.ArmIkSettings
SwipeFeedback = _control.SwipeFeedback
# How execute plays a plan: its targets alone; u = u_bar + K (x - x_bar); or its targets corrected by the tip's
# lag in the plane of the glass until the touch, the press left open loop (cpp/control/swipe/execution.h)
FEEDBACK_MODES = {"open": SwipeFeedback.OPEN_LOOP, "full": SwipeFeedback.FULL, "tangential": SwipeFeedback.TANGENTIAL}
DIRECTIONS = game.ACTIONS
direction_name = game.direction_name
PHASES = ("approach", "descend", "contact", "lift", "hold")


def fields(struct) -> list[str]:
    """The field names of a bound settings struct (its read-write properties)."""
    return [k for k, v in vars(type(struct)).items() if isinstance(v, property) and v.fset is not None]


def set_fields(struct, values: dict, what: str = "setting") -> None:
    """Sets fields of a bound struct by name (dotted names reach nested structs: finite_difference.epsilon);
    ValueError naming the field when there is no such field or the value does not fit it."""
    for key, value in values.items():
        *path, name = key.split(".")
        target = struct
        for part in path:
            if part not in fields(target):
                raise ValueError(f"unknown {what} {key!r} (known: {', '.join(fields(struct))})")
            target = getattr(target, part)
        if name not in fields(target):
            raise ValueError(f"unknown {what} {key!r} (known: {', '.join(fields(target))})")
        try:
            setattr(target, name, value)
        except TypeError as e:
            raise ValueError(f"{what} {key!r} = {value!r}: {e}") from None


def planner_settings(threads: int = 2, max_iterations: int = 15, linearized_substeps: int = 1,
                     swipe_length: float | None = None, prune_collisions: bool = True, ilqr: dict | None = None,
                     gate_contacts: bool = True, task: dict | None = None) -> SwipePlannerSettings:
    """The planner's settings with the options most worth changing: threads for the per-knot
    linearization and line search; the iLQR's iteration budget; linearized_substeps: mjd_transitionFD
    calls per 12 ms knot (1 = reuse for all 6 substeps, 6 = exact chain); swipe_length in m (None: the
    task's default, SwipeTaskSettings: 8 mm);
    prune_collisions: plan on a model whose contacts are pruned to the stylus and the phone; ilqr:
    IlqrSettings fields by name; gate_contacts: skip collision detection on the physics steps where no
    contact can arise (the same plan, faster); task: SwipeTaskSettings fields by name (dwell_start, ...)."""
    if threads < 1:
        raise ValueError("threads must be >= 1")
    if max_iterations < 0:
        raise ValueError("max_iterations must be >= 0")
    s = SwipePlannerSettings()
    s.ilqr.threads = int(threads)
    s.ilqr.max_iterations = int(max_iterations)
    s.dynamics.linearized_substeps = int(linearized_substeps)
    s.dynamics.gate_contacts = bool(gate_contacts)
    if swipe_length is not None:
        s.task.swipe_length = float(swipe_length)
    if not prune_collisions:
        s.collision_bodies = []
    set_fields(s.ilqr, dict(ilqr or {}), "iLQR setting")
    set_fields(s.task, dict(task or {}), "swipe task setting")
    return s


class SwipeResult:
    """What happened when a plan was executed: a view of the C++ SwipeExecution in the units of the
    reports (forces in N, lengths in mm, times in s)."""

    def __init__(self, plan: SwipePlan, execution: SwipeExecution):
        self.execution = execution
        self.direction = direction_name(plan.direction)

    @property
    def gesture(self) -> str | None:
        """The first gesture the touchscreen registered, if any."""
        g = self.execution.gesture
        return direction_name(g) if g >= 0 else None

    registered_intended = property(lambda self: self.execution.registered_intended,
                                   doc="exactly one gesture, the planned one")
    peak_force_n = property(lambda self: self.execution.peak_force)
    unsafe_force = property(lambda self: self.execution.unsafe_force,
                            doc="a touch above the touchscreen's unsafe force (5 N)")
    tracking_rms_mm = property(lambda self: 1e3 * self.execution.tracking_rms_m,
                               doc="tip to the expected contact segment, while in contact")
    tracking_max_mm = property(lambda self: 1e3 * self.execution.tracking_max_m)
    tracking_plane_rms_mm = property(lambda self: 1e3 * self.execution.tracking_plane_rms_m,
                                     doc="the same, in the plane of the glass only")
    tracking_plane_max_mm = property(lambda self: 1e3 * self.execution.tracking_plane_max_m)
    contact_steps = property(lambda self: self.execution.contact_steps)
    other_contact_steps = property(lambda self: self.execution.other_contact_steps,
                                   doc="physics steps with contacts other than stylus-screen")
    still_touching = property(lambda self: self.execution.still_touching)
    touches = property(lambda self: self.execution.touches, doc="the sim.Touch(es) the swipe made")
    error = property(lambda self: self.execution.error, doc="a MuJoCo error that stopped the swipe")
    time = property(lambda self: self.execution.time)
    tip = property(lambda self: self.execution.tip)
    force = property(lambda self: self.execution.force)
    qpos = property(lambda self: self.execution.qpos, doc="per knot, for videos")

    def touch_points(self) -> np.ndarray:
        """M x 3 tip positions at the physics steps where the stylus pressed on the glass."""
        return self.tip[self.force > 0]


def feedback_mode(feedback) -> SwipeFeedback:
    """True: "full", False: "open", or one of FEEDBACK_MODES by name (or a SwipeFeedback)."""
    if isinstance(feedback, SwipeFeedback):
        return feedback
    if isinstance(feedback, (bool, np.bool_)):
        return SwipeFeedback.FULL if feedback else SwipeFeedback.OPEN_LOOP
    if isinstance(feedback, str) and feedback in FEEDBACK_MODES:
        return FEEDBACK_MODES[feedback]
    raise ValueError(f"feedback must be True, False or one of {', '.join(FEEDBACK_MODES)}; got {feedback!r}")


def _sim_world(world) -> sim.World:
    if not isinstance(world, sim.World):
        raise TypeError(f"expected a baxter2048.sim.World, got {type(world).__name__}")
    return world


class SwipeController:
    """Plans (iLQR) and executes (with its feedback gains) swipes in one sim.World.

    `settings`: a SwipePlannerSettings; without it, planner_settings(**options) (threads,
    max_iterations, linearized_substeps, swipe_length, prune_collisions, ilqr, gate_contacts). The plans
    are validated against the world's touchscreen settings."""

    def __init__(self, world, settings: SwipePlannerSettings | None = None, **options):
        self.world = _sim_world(world)
        if settings is not None and options:
            raise ValueError("give either settings or options, not both")
        if settings is None:
            settings = planner_settings(**options)
            settings.touchscreen = self.world.touch_config()
        self._planner = _control.SwipePlanner(self.world.core, settings)

    @property
    def settings(self) -> SwipePlannerSettings:
        return self._planner.settings

    @property
    def screen(self) -> sim.ScreenFrame | None:
        """The ScreenFrame the planner plans on (an estimate of where the phone is); None: the world's
        true frame at each plan."""
        return self._planner.screen

    @screen.setter
    def screen(self, frame: sim.ScreenFrame | None) -> None:
        self._planner.screen = frame

    def plan(self, direction) -> SwipePlan:
        """iLQR swipe from the arm's current state. UnreachableWaypoint if the phone is out of reach."""
        plan = self._planner.plan(direction)
        for w in plan.warnings:
            log.info("swipe %s: %s", direction_name(direction), w)
        return plan

    def replan(self, plan: SwipePlan, knots_elapsed: int = 0, max_iterations: int = 3) -> SwipePlan:
        """Warm re-solve from the current state, seeded with `plan` shifted by knots_elapsed (its
        reference too: the result covers the remaining horizon - knots_elapsed knots)."""
        return self._planner.replan(plan, int(knots_elapsed), int(max_iterations))

    def execute(self, plan: SwipePlan, feedback: bool | str = True) -> SwipeResult:
        """Plays the plan in the world (plan.duration_s of simulation); the touches it registers reach
        the world's game (sim.World.apply_touches), as after any physics step. feedback: see feedback_mode."""
        return execute(self.world, plan, feedback)

    def swipe(self, direction, feedback: bool | str = True) -> tuple[SwipePlan, SwipeResult]:
        plan = self.plan(direction)
        return plan, self.execute(plan, feedback=feedback)


def plan_swipe(world, direction, **settings) -> SwipePlan:
    """One-shot SwipeController(world, **settings).plan(direction)."""
    return SwipeController(world, **settings).plan(direction)


def execute(world, plan: SwipePlan, feedback: bool | str = True, intended_offset=None) -> SwipeResult:
    """Executes a plan made for this world (see SwipeController.execute). intended_offset (m, base
    frame): where the tip is wanted lies this far from the plan's reference (a plan aimed at a glass
    moved against the arm's sag); the tracking is measured there."""
    world = _sim_world(world)
    offset = np.zeros(3) if intended_offset is None else np.asarray(intended_offset, dtype=np.float64)
    if offset.shape != (3,) or not np.isfinite(offset).all():
        raise ValueError(f"intended_offset must be 3 finite numbers (m), got {intended_offset!r}")
    result = SwipeResult(plan, _control.execute(world.core, plan, feedback_mode(feedback), offset))
    world.apply_touches()
    return result


def stylus_ik(world, settings: ArmIkSettings | None = None) -> ArmIk:
    """IK of the stylus tip on the world's model: .solve(position, axis=(0, 0, -1), seed) -> ArmIkResult."""
    return ArmIk(_sim_world(world).core, "stylus_tip", False, settings or ArmIkSettings())


def camera_ik(world, settings: ArmIkSettings | None = None) -> ArmIk:
    """IK of the hand camera (MuJoCo's camera frame: it looks along its -z, image up = +y) on the world's
    model: .solve_pose(position, rotation, seed) -> ArmIkResult."""
    return ArmIk(_sim_world(world).core, sim.HAND_CAMERA, True, settings or ArmIkSettings())
