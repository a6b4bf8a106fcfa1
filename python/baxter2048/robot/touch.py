"""Feeling the glass: the stylus is lowered onto the glass in small steps, the arm holding each,
until the arm feels the contact through its own joints; the surface is where the felt force starts.

Baxter's joints are position servos (torque = kp (target - q) - kv qdot, gravity cancelled by its
controllers' model of the arm), so a force f on the stylus tip shows as a servo error: at rest,
target - q = -kp^-1 J(q)^T f + whatever the gravity model misses. The robot knows its servo gains (as
its model has them), its joint targets and its encoders, and J from its own kinematics: it estimates
the force along the glass' normal from them, never from the touchscreen. Above the glass the
estimate is not zero (the arm's weight against the gravity model; it changes slowly along the
descent); on the glass it grows as the stylus presses. Against the commanded height of the tip
(noise-free, unlike the encoders) the force is a line that bends where the contact starts.

Where the tip actually is differs from where it is sent -- the arm sags or lifts against its gravity
model, by millimetres when its masses are off: `Contact.sag`, measured from the encoders while
nothing touches. The glass lies where the sagging tip meets it; a plan made on the robot's model
(whose arm goes where it is sent) must aim `sag` away from it to meet it there.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from baxter2048.robot.settings import RobotFailure, StylusUnreachable, TouchSettings


@dataclass
class Contact:
    """One felt point: `point` is the glass' surface under the stylus (base frame); `sag` the tip's
    offset from where it was sent (base frame, m); `forces`, `commanded` the samples of the fit (N,
    commanded tip heights above the believed glass in m)."""

    point: np.ndarray
    sag: np.ndarray
    forces: np.ndarray = field(repr=False)
    commanded: np.ndarray = field(repr=False)
    peak_force_n: float = 0.0


def tip_force(jacobian: np.ndarray, kp: np.ndarray, target: np.ndarray, q: np.ndarray) -> np.ndarray:
    """The force on the tip (base frame, N) that explains the servo errors of an arm at rest, least
    squares in joint angles: each joint's error is kp^-1 (J^T f), so the stiff shoulder's few
    microradians count as little as the encoders can read them. (The velocity term of the servo is
    left out: the arm holds still, and the encoders' velocity is mostly their noise.)"""
    jv = jacobian[:3]
    f, *_ = np.linalg.lstsq((jv / kp[None, :]).T, -(target - q), rcond=None)
    return f


def _sense(body, target: np.ndarray, normal: np.ndarray, samples: int) -> tuple[float, np.ndarray]:
    """(force along `normal`, the tip's offset from where `target` sends it): the joints read
    `samples` times a knot apart while the arm holds `target`, averaged (the encoders are noisy)."""
    kp = body.gains[:, 0]
    sent = body.stylus_tip(target)
    forces, offsets = [], []
    for i in range(samples):
        if i:
            body.hold(body.knot_s)
        q, _ = body.joints()
        forces.append(tip_force(body.stylus_jacobian(q), kp, target, q) @ normal)
        offsets.append(body.stylus_tip(q) - sent)
    return float(np.mean(forces)), np.mean(offsets, axis=0)


def _spread(body, target: np.ndarray, normal: np.ndarray, samples: int) -> float:
    """N: the standard deviation of single readings of the felt force along `normal`, the arm
    holding `target` (the encoders' noise, seen through the servo stiffness)."""
    kp = body.gains[:, 0]
    forces = []
    for i in range(samples):
        if i:
            body.hold(body.knot_s)
        q, _ = body.joints()
        forces.append(tip_force(body.stylus_jacobian(q), kp, target, q) @ normal)
    return float(np.std(forces, ddof=1))


def contact_height(heights: np.ndarray, forces: np.ndarray) -> tuple[float, float]:
    """(h0, stiffness): the hinge f = a + b h + k max(0, h0 - h) that fits the samples best (least
    squares, h0 searched on a fine grid between the samples); k is the felt stiffness (N/m). Above
    the glass the force follows a line: the arm's weight against its gravity model changes with its
    posture, by up to 0.4 N a millimetre of descent at `hard` (a constant there put the contact 0.6 mm
    too high, in the first steady rise of the drift)."""
    h, f = np.asarray(heights, dtype=np.float64), np.asarray(forces, dtype=np.float64)
    best = (np.inf, 0.0, 0.0)
    for h0 in np.arange(h.min(), h.max(), 1e-5):
        a = np.stack([np.ones_like(h), h, np.maximum(0.0, h0 - h)], axis=1)
        coef, *_ = np.linalg.lstsq(a, f, rcond=None)
        sse = float(np.sum((a @ coef - f) ** 2))
        if sse < best[0]:
            best = (sse, float(h0), float(coef[2]))
    return best[1], best[2]


# A descent step's joints may differ from the last step's by this much (rad, any joint): a 0.2 mm step
# takes milliradians; more is the arm's IK leaping to another of its postures (near a joint's limit,
# at the edge of its reach), which the servos would follow at once, slamming the stylus down.
MAX_STEP_RAD = 0.05
# A descent the arm makes well: its IK, a millimetre at a time, moves no joint more than this a
# millimetre (a few milliradians where the arm reaches well) nor takes one this close to its limit.
SMOOTH_RAD_PER_MM = 0.02
LIMIT_MARGIN_RAD = 0.02


def reachable(body, point: np.ndarray, normal: np.ndarray, settings: TouchSettings | None = None,
              step_m: float = 0.001) -> bool:
    """Can the stylus descend smoothly onto `point` along -normal, from the approach height to
    max_depth_m below it (the robot's own IK, step_m at a time: no step leaping, no joint at its limit)?"""
    s = settings or TouchSettings()
    point = np.asarray(point, dtype=np.float64)
    normal = np.asarray(normal, dtype=np.float64) / np.linalg.norm(normal)
    limits = np.asarray(body.world.ctrl_range, dtype=np.float64)[:7]
    try:
        q = body.stylus_q(point + s.clearance_m * normal, -normal)
        q = body.stylus_q(point + s.approach_m * normal, -normal, q)
    except StylusUnreachable:
        return False
    for h in np.arange(s.approach_m - step_m, -s.max_depth_m - 1e-9, -step_m):
        try:
            q_next = body.stylus_q(point + h * normal, -normal, q)
        except StylusUnreachable:
            return False
        if np.abs(q_next - q).max() > SMOOTH_RAD_PER_MM * 1e3 * step_m:
            return False
        if ((q_next < limits[:, 0] + LIMIT_MARGIN_RAD) | (q_next > limits[:, 1] - LIMIT_MARGIN_RAD)).any():
            return False
        q = q_next
    return True


def feel(body, point: np.ndarray, normal: np.ndarray, settings: TouchSettings | None = None) -> Contact:
    """Lowers the stylus onto the glass at `point` (base frame, on the believed glass) along -normal,
    the tip from start_m above it, until the felt force has risen press_n over the line of the first
    samples (above the glass) twice, then lifts it back to the approach height. RobotFailure when
    nothing is felt down to max_depth_m below the believed glass."""
    s = settings or TouchSettings()
    point = np.asarray(point, dtype=np.float64)
    normal = np.asarray(normal, dtype=np.float64) / np.linalg.norm(normal)
    q_above = body.stylus_q(point + s.approach_m * normal, -normal)
    # From wherever the arm is (the last touch point, the view), over the point at the clearance
    # height first: a joint-space move between two approach poses 12 mm over the glass can dip into
    # it (the straight joint path is not a straight line of the tip).
    q_clear = body.stylus_q(point + s.clearance_m * normal, -normal, q_above)
    body.move_to(q_clear)
    body.move_to(q_above, settle=0.2)
    _, sag = _sense(body, q_above, normal, s.approach_samples)
    spread = _spread(body, q_above, normal, s.approach_samples)
    # Noisy encoders (the felt force's spread at rest, a sample to the next): more samples a step, so
    # that the mean keeps the noise of noise_n (the contact's height is found to a tenth of a mm).
    samples = int(np.clip(np.ceil(s.samples * (spread / s.noise_n) ** 2), s.samples, s.max_samples))
    # The descent is commanded so that the tip itself (sagging by `sag`) passes the heights wanted.
    lead = float(sag @ normal)
    start = s.start_m
    while True:
        forces, commanded, offsets, pressed, rise = _descend(body, point, normal, lead, start, q_above, q_clear, s,
                                                             samples)
        if len(forces) < 2 or not _pressing_from_start(forces, commanded, s) or \
                start + s.restart_step_m > s.approach_m - 0.002:
            break
        # Pressing already at the first heights: the glass lies higher than believed, and the free line
        # (and the sag taken there) would be the contact's. Lift, and descend again from higher up.
        body.move_to(q_above, settle=0.2)
        start += s.restart_step_m
    offsets = [sag] + offsets
    body.move_to(q_above)
    body.move_to(q_clear)
    if pressed < 2:
        raise RobotFailure(f"touch at ({1e3 * point[0]:.1f}, {1e3 * point[1]:.1f}, {1e3 * point[2]:.1f}) mm: "
                           f"no contact felt down to {1e3 * s.max_depth_m:.1f} mm below where the glass was "
                           f"believed to be (the felt force rose {rise:.2f} N)")
    h0, _ = contact_height(np.asarray(commanded), np.asarray(forces))
    sag = np.mean(offsets, axis=0)
    return Contact(point=point + h0 * normal + sag, sag=sag, forces=np.asarray(forces),
                   commanded=np.asarray(commanded), peak_force_n=float(rise))


def _pressing_from_start(forces: list[float], commanded: list[float], s: TouchSettings) -> bool:
    """Did the descent press on the glass from its first samples? The force rises along the free
    samples by start_press_n (in the air it is flat to the encoders' noise and the slow change of the
    arm's weight with its posture: about 0.1 N over them), or the contact the samples fit begins above
    the first of them."""
    free = np.asarray(forces[:s.free_samples], dtype=np.float64)
    if len(free) < 2:
        return False
    slope = np.polyfit(np.arange(len(free)), free, 1)[0]
    if slope * (len(free) - 1) >= s.start_press_n:
        return True
    h0, _ = contact_height(np.asarray(commanded), np.asarray(forces))
    return bool(h0 >= commanded[0] - s.step_m)


def _descend(body, point, normal, lead, start, q_above, q_clear, s, samples):
    """One descent from `start` above the believed glass: (forces, commanded heights, the free samples'
    tip offsets, consecutive pressed samples at the end, the last rise over the free line)."""
    forces, commanded, offsets = [], [], []
    q_seed = q_above
    height = start
    first = True
    rise = 0.0
    pressed = 0
    settling = True
    while height > -s.max_depth_m:
        target = body.stylus_q(point + (height - lead) * normal, -normal, q_seed)
        leap = np.abs(target - q_seed).max()
        if not first and leap > MAX_STEP_RAD:
            body.move_to(q_above)
            body.move_to(q_clear)
            raise RobotFailure(f"touch at ({1e3 * point[0]:.1f}, {1e3 * point[1]:.1f}, {1e3 * point[2]:.1f}) mm: the "
                               f"arm's posture leaps {leap:.2f} rad between two steps of the descent (the edge of "
                               f"its reach); lifted")
        q_seed = target
        body.move_to(target, duration=0.2 if first else s.step_s, settle=0.2 if first else s.hold_s)
        first = False
        f, offset = _sense(body, target, normal, samples)
        height -= s.step_m
        if settling:  # the first hold after the approach's longer move: the arm is still settling
            settling = False
            continue
        forces.append(f)
        commanded.append(height + s.step_m - lead)
        if len(forces) <= s.free_samples:
            offsets.append(offset)
        else:
            rise = f - float(np.mean(forces[:s.free_samples]))
            pressed = pressed + 1 if rise >= s.press_n else 0
            if pressed >= 2:
                break
    return forces, commanded, offsets, pressed, rise
