"""iLQR swipes on the MuJoCo world (the C++ core's cpp/control), numpy in and out.

    from baxter2048 import sim, control
    world = sim.World()
    world.set_qpos(sim.VIEWING_Q)
    controller = control.SwipeController(world)
    plan = controller.plan("up")            # iLQR from the arm's current state (GIL released)
    result = controller.execute(plan)       # u_t = u_bar_t + K_t (x_t - x_bar_t) in the world
    result.registered_intended, result.peak_force_n, result.tracking_rms_mm

or, one-shot: `plan = control.plan_swipe(world, "up")` and `control.execute(world, plan)`.
A phone out of reach raises `UnreachableWaypoint` (a ValueError) naming the waypoint; a solve that
does not converge returns its best trajectory with `plan.warnings` set.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from baxter2048 import _core

_control = _core.control
UnreachableWaypoint = _control.UnreachableWaypoint
SwipePlan = _control.SwipePlan
DIRECTIONS = ("up", "right", "down", "left")
PHASES = ("approach", "descend", "contact", "lift", "hold")


def _core_world(world):
    """The C++ World behind a baxter2048.sim.World (or a core World itself)."""
    core = getattr(world, "_w", world)
    if not isinstance(core, _core.sim.World):
        raise TypeError(f"expected a baxter2048.sim.World, got {type(world).__name__}")
    return core


def direction_name(direction) -> str:
    """'up'/'right'/'down'/'left' for a name, an action number 0-3 or a numeric string."""
    if isinstance(direction, (int, np.integer)):
        if not 0 <= int(direction) <= 3:
            raise ValueError(f"swipe direction {direction} is not an action 0-3")
        return DIRECTIONS[int(direction)]
    return DIRECTIONS[_control.parse_direction(str(direction))]


@dataclass
class SwipeResult:
    """What happened when a plan was executed (forces in N, lengths in mm, times in s)."""

    direction: str
    gesture: str | None                 # the first gesture the touchscreen registered, if any
    registered_intended: bool           # exactly one gesture, the planned one
    peak_force_n: float
    unsafe_force: bool                  # a touch above the touchscreen's unsafe force (5 N)
    tracking_rms_mm: float              # tip to the expected contact segment, while in contact
    tracking_max_mm: float
    tracking_plane_rms_mm: float        # the same, in the plane of the glass only
    tracking_plane_max_mm: float
    contact_steps: int
    other_contact_steps: int            # physics steps with contacts other than stylus-screen
    still_touching: bool
    touches: list = field(default_factory=list)  # dicts as the touchscreen logged them
    error: str = ""                     # a MuJoCo error that stopped the swipe
    time: np.ndarray = field(default_factory=lambda: np.zeros(0))
    tip: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    force: np.ndarray = field(default_factory=lambda: np.zeros(0))
    qpos: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))  # per knot, for videos

    def touch_points(self) -> np.ndarray:
        """M x 3 tip positions at the physics steps where the stylus pressed on the glass."""
        return self.tip[self.force > 0]


def _result(plan, d: dict) -> SwipeResult:
    g = int(d["gesture"])
    return SwipeResult(
        direction=DIRECTIONS[plan.direction],
        gesture=DIRECTIONS[g] if g >= 0 else None,
        registered_intended=bool(d["registered_intended"]),
        peak_force_n=float(d["peak_force"]),
        unsafe_force=bool(d["unsafe_force"]),
        tracking_rms_mm=1e3 * float(d["tracking_rms_m"]),
        tracking_max_mm=1e3 * float(d["tracking_max_m"]),
        tracking_plane_rms_mm=1e3 * float(d["tracking_plane_rms_m"]),
        tracking_plane_max_mm=1e3 * float(d["tracking_plane_max_m"]),
        contact_steps=int(d["contact_steps"]),
        other_contact_steps=int(d["other_contact_steps"]),
        still_touching=bool(d["still_touching"]),
        touches=list(d["touches"]),
        error=str(d["error"]),
        time=np.asarray(d["time"], dtype=np.float64),
        tip=np.asarray(d["tip"], dtype=np.float64),
        force=np.asarray(d["force"], dtype=np.float64),
        qpos=np.asarray(d["qpos"], dtype=np.float64),
    )


class SwipeController:
    """Plans (iLQR) and executes (with its feedback gains) swipes in one world.

    threads: worker threads for the per-knot linearization and line search; max_iterations: the
    iLQR's budget; linearized_substeps: mjd_transitionFD calls per 12 ms knot (1 = reuse for all 6
    substeps, 6 = exact chain); swipe_length in m; prune_collisions: plan on a model whose contacts are
    pruned to the stylus and the phone; ilqr: IlqrSettings fields by name (mu_min, mu_max, mu_factor,
    cost_tolerance, min_improvement_ratio, max_rejected_line_searches, line_search_batch,
    line_search_steps, derivative_skip, derivative_interpolation_tolerance); gate_contacts: skip
    collision detection on the physics steps where no contact can arise (the same plan, faster)."""

    def __init__(self, world, threads: int = 2, max_iterations: int = 15, linearized_substeps: int = 1,
                 swipe_length: float = 0.024, prune_collisions: bool = True, ilqr: dict | None = None,
                 gate_contacts: bool = True):
        self.world = world
        self._core = _core_world(world)
        self._planner = _control.SwipePlanner(self._core, threads=int(threads), max_iterations=int(max_iterations),
                                              linearized_substeps=int(linearized_substeps),
                                              swipe_length=float(swipe_length),
                                              prune_collisions=bool(prune_collisions), ilqr=dict(ilqr or {}),
                                              gate_contacts=bool(gate_contacts))

    def plan(self, direction) -> SwipePlan:
        """iLQR swipe from the arm's current state. UnreachableWaypoint if the phone is out of reach."""
        plan = self._planner.plan(direction_name(direction))
        for w in plan.warnings:
            warnings.warn(f"swipe {direction_name(direction)}: {w}", RuntimeWarning, stacklevel=2)
        return plan

    def replan(self, plan: SwipePlan, knots_elapsed: int = 0, max_iterations: int = 3) -> SwipePlan:
        """Warm re-solve from the current state, seeded with `plan` shifted by knots_elapsed (its
        reference too: the result covers the remaining horizon - knots_elapsed knots)."""
        return self._planner.replan(plan, int(knots_elapsed), int(max_iterations))

    def execute(self, plan: SwipePlan, feedback: bool = True) -> SwipeResult:
        """Plays the plan in the world (3 s of simulation); gestures it registers reach the game."""
        result = _result(plan, _control.execute(self._core, plan, bool(feedback)))
        step = getattr(self.world, "step", None)
        if step is not None and self.world is not self._core:
            step(0)  # baxter2048.sim.World: hand the new touches' gestures to the game
        return result

    def swipe(self, direction, feedback: bool = True) -> tuple[SwipePlan, SwipeResult]:
        plan = self.plan(direction)
        return plan, self.execute(plan, feedback=feedback)


def plan_swipe(world, direction, **settings) -> SwipePlan:
    """One-shot SwipeController(world, **settings).plan(direction)."""
    return SwipeController(world, **settings).plan(direction)


def execute(world, plan: SwipePlan, feedback: bool = True) -> SwipeResult:
    """Executes a plan made for this world (see SwipeController.execute)."""
    result = _result(plan, _control.execute(_core_world(world), plan, bool(feedback)))
    if getattr(world, "_w", None) is not None:
        world.step(0)
    return result
