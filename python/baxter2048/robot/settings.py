"""What the robot loop may do before it gives up, and how it says that it gave up."""

from __future__ import annotations

from dataclasses import dataclass, field

from baxter2048.robot.exposure import ExposureSettings
from baxter2048.vision import CONFIDENCE_THRESHOLD


class RobotFailure(RuntimeError):
    """The robot could not go on (board unreadable, swipes keep failing, ...); says why and where."""


class StylusUnreachable(RobotFailure):
    """The stylus IK found no joints for a tip position (Body.stylus_q)."""


class NoClearPath(RobotFailure):
    """Body.move_clear found no way to a pose that keeps the stylus off the glass."""


@dataclass
class TouchSettings:
    """How the stylus feels the glass (robot/touch.py)."""

    clearance_m: float = 0.04      # travel to and from a touch point this high over the glass
    approach_m: float = 0.012      # start above the believed glass
    start_m: float = 0.0018        # first probing height above the believed glass (the first is settling)
    restart_step_m: float = 0.004  # pressing already at the first heights: descend again this much higher
    start_press_n: float = 0.45    # ... told by the force rising this much along the free samples
    step_m: float = 0.0002         # lowered by this per step
    step_s: float = 0.036          # a step's move (three servo knots) ...
    hold_s: float = 0.1            # ... and its hold before the joints are read (Baxter's loop lags)
    samples: int = 5               # joint readings averaged per step (a knot apart) ...
    noise_n: float = 0.1           # ... at least; more (up to max_samples) where single readings spread
    max_samples: int = 20          #     by more than noise_n * sqrt(samples / 5) (noisy encoders)
    approach_samples: int = 12     # ... and at the approach height (where the sag is measured)
    free_samples: int = 5          # the first samples (above the believed glass) give the free line
    press_n: float = 0.8           # stop when the felt force rose this much over it, twice (unsafe: 5 N)
    max_depth_m: float = 0.004     # give up this far below the believed glass


@dataclass
class LocalizeSettings:
    """How the robot finds the phone (robot/localize.py)."""

    scan_height_m: float = 0.08     # a scan pose is this much higher than the viewing pose ...
    scan_step_m: float = 0.06       # ... on a grid with this spacing ...
    scan_rings: int = 2             # ... this many rings around the nominal spot
    moved_px: float = 3.0           # a board whose corners lie further from the prediction has moved
    max_fit_rms_px: float = 2.0     # a fit that explains the corners worse is no localization
    feel_glass: bool = True         # refine the glass' height and tilt by touch
    touch: TouchSettings = field(default_factory=TouchSettings)


# rad/s^2, Baxter's right arm s0 s1 e0 e1 w0 w1 w2: what each joint's effort limit in the URDF leaves
# after the gravity load, over the joint's own inertia (armature included), at the viewing pose --
# (effort - |gravity torque|) / M_ii from MuJoCo's mass matrix of urdf/scene.xml (mj_fullM at
# sim.VIEWING_Q), rounded down. Rethink's MoveIt configuration caps every joint at 1 rad/s^2, a
# planning default far below what the motors give (it would make a 0.1 rad move last 0.8 s).
JOINT_ACCELERATION_LIMITS = (16.0, 23.0, 50.0, 72.0, 330.0, 355.0, 1400.0)


@dataclass
class RobotSettings:
    max_captures: int = 6          # captures per reading before giving up
    max_swipes: int = 4            # attempts at one move before giving up
    confidence: float = CONFIDENCE_THRESHOLD
    # Joint-space moves (back to the viewing pose, to a re-capture or scan pose) take the shortest
    # minimum-jerk time within the joints' limits (the URDF's velocity limits and
    # JOINT_ACCELERATION_LIMITS), and at least move_time_s.
    move_time_s: float = 0.0
    # After a move the picture is taken as soon as the view is steady: the camera's image speed, from
    # the encoders' joint velocities through the camera's Jacobian, at most steady_px_s (0.5 px of blur
    # in a 25 ms exposure); the wait ends after settle_s in any case.
    steady_px_s: float = 20.0
    settle_s: float = 0.15
    joint_acceleration_limits: tuple = JOINT_ACCELERATION_LIMITS
    # A re-capture pose: the camera moved this far across the board (a random direction in the image
    # plane; the board stays in view) and tilted a little. Far enough that a glare patch on the glass
    # (where the lamp mirrors towards the camera, which moves with it) leaves the cells it covered.
    # Camera moves (the localization's views, its scan) go round by lifted poses where the straight
    # joint path would bring the stylus tip nearer the believed glass than this (Body.move_clear).
    tip_clearance_m: float = 0.015
    recapture_shift_m: float = 0.02
    # ... and this far, away from the cells the pictures so far could not read, when there are some and
    # the phone has not been localized yet (after that the camera goes round the board: the player's
    # _recapture_q): the patch then leaves them by more than a cell (13 mm).
    recapture_away_shift_m: float = 0.03
    recapture_tilt_rad: float = 0.02
    # Each direction is planned once, from the viewing pose, and reused: the arm starts every swipe
    # from (almost) the same state and the plan's feedback gains absorb the difference. A swipe the
    # camera says was missed is re-planned, warm-started, from the arm's actual state.
    replan_every_move: bool = False
    # Execute the plan open loop (its joint targets) or with its feedback gains. The gains are made
    # for the robot's model's contact: where the glass lies 0.01-0.03 mm off the estimate they turn the
    # difference into presses of 6-470 N; the plan's own targets stay under 1 N. "tangential"
    # (control.FEEDBACK_MODES) lands the stylus where it is wanted in the glass's plane and presses open
    # loop: `baxter2048 swipes --trials 400 --seed 1 --feedback tangential` at f4cd06e, nominal 400/400,
    # worst tracking 0.65 mm RMS (open loop 1.19 mm), peak 3.10 N; hard 391/400 first try (open loop 393),
    # 0 above 5 N (a drag at the 20 px threshold, a stick-slip hop making its gesture twice, a dropped touch).
    swipe_feedback: bool | str = False
    # The swipes are planned on a glass this much below the estimate, so the stylus presses this much
    # deeper than the plan's own target (about 0.5 N more): at the plan's depth a true arm and glass a
    # little unlike the model's make the contact chatter, and one swipe registers two or more gestures.
    # 0.5 mm: at 0.3 mm 2 of 40 `nominal` swipes of the short default swipe made its gesture twice.
    press_margin_m: float = 0.0005
    # A swipe the board ignored with the glass where it is believed: that direction's swipes are planned
    # this much deeper still from then on, at most retry_press_max_m (a hard arm stops 0.1-0.3 mm above
    # the glass on some paths; each 0.3 mm adds about 1 N at the arm's servo stiffness).
    retry_press_step_m: float = 0.0003
    retry_press_max_m: float = 0.0006
    planner_threads: int = 2
    max_iterations: int = 15
    # Reading the app honestly: its tiles slide for 100 ms after a move and the new tile pops for 200
    # ms (the original game's transitions); a capture waits this long after the swipe's lift (the
    # plan's hold, which begins 4 knots after the stylus leaves the glass).
    app_settle_s: float = 0.30
    motion_wait_s: float = 0.15       # a reading the rules reject: look again from here after this
    # The board looks covered (a banner over the top third of the screen, 1-3 s): wait this long and
    # look again from the same pose, this many times a pose; then look from another pose (a glare
    # patch, which moves with the camera, looks alike), where the waiting starts again.
    overlay_wait_s: float = 0.5
    overlay_waits: int = 2
    max_relocalizations: int = 3      # per reading: the board moved in the image
    localize: LocalizeSettings = field(default_factory=LocalizeSettings)
    exposure: ExposureSettings = field(default_factory=ExposureSettings)
