"""Feeling the glass: the stylus is lowered onto the screen in small steps until the arm feels the
contact through its own joints, and the surface is where the felt force extrapolates to zero.

Baxter's joints are position servos (torque = kp (target - q) - kv qdot, gravity cancelled by its
controllers), so a force f on the stylus tip shows as a servo error: at rest, kp (target - q) =
-J(q)^T f. The robot knows its servo gains, its joint targets and its encoders, and J from its own
kinematics: it estimates the force along the glass' normal from them, never from the touchscreen.
The tip's height (forward kinematics of the measured joints) falls linearly with the force once the
stylus presses (the tip's contact is compliant); a line through the pressing samples, taken at zero
force, is the glass' height under the tip.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from baxter2048.robot.settings import RobotFailure, TouchSettings


@dataclass
class Contact:
    """One felt point: `point` is the glass' surface under the stylus (base frame), the tip's height
    extrapolated to zero force; `forces` and `heights` the samples of the line (N, m above the
    believed glass)."""

    point: np.ndarray
    forces: np.ndarray = field(repr=False)
    heights: np.ndarray = field(repr=False)
    peak_force_n: float = 0.0


def tip_force(jacobian: np.ndarray, kp: np.ndarray, kv: np.ndarray, target: np.ndarray, q: np.ndarray,
              qdot: np.ndarray) -> np.ndarray:
    """The force on the tip (base frame, N) that explains the servo torques, least squares over the
    joints: the servo's torque kp (target - q) - kv qdot balances J^T f."""
    tau = kp * (target - q) - kv * qdot
    jv = jacobian[:3]
    f, *_ = np.linalg.lstsq(jv.T, -tau, rcond=None)
    return f


def feel(body, point: np.ndarray, normal: np.ndarray, settings: TouchSettings | None = None) -> Contact:
    """Lowers the stylus onto the glass at `point` (base frame, on the believed glass) along -normal,
    until it feels `press_n`, then lifts it back to the approach height. RobotFailure when nothing is
    felt down to max_depth_m below the believed glass."""
    s = settings or TouchSettings()
    point = np.asarray(point, dtype=np.float64)
    normal = np.asarray(normal, dtype=np.float64) / np.linalg.norm(normal)
    kp, kv = body.gains[:, 0], body.gains[:, 1]
    q_above = body.stylus_q(point + s.approach_m * normal, -normal)
    body.move_to(q_above)
    forces, heights = [], []
    peak = 0.0
    q_seed = q_above
    height = s.start_m
    first = True
    while height > -s.max_depth_m:
        target = body.stylus_q(point + height * normal, -normal, q_seed)
        q_seed = target
        body.move_to(target, duration=0.2 if first else s.step_s, settle=s.hold_s)
        first = False
        q, qdot = body.joints()
        f = tip_force(body.stylus_jacobian(q), kp, kv, target, q, qdot) @ normal
        peak = max(peak, float(f))
        tip = body.stylus_tip(q)
        if f >= s.fit_min_n:
            forces.append(float(f))
            heights.append(float((tip - point) @ normal))
        if f >= s.press_n:
            break
        height -= s.step_m
    body.move_to(q_above)
    if len(forces) < 3 or peak < s.contact_n:
        raise RobotFailure(f"touch at ({1e3 * point[0]:.1f}, {1e3 * point[1]:.1f}, {1e3 * point[2]:.1f}) mm: "
                           f"no contact felt down to {1e3 * s.max_depth_m:.1f} mm below where the glass was "
                           f"believed to be (peak felt force {peak:.2f} N)")
    forces_a, heights_a = np.asarray(forces), np.asarray(heights)
    slope, intercept = np.polyfit(forces_a, heights_a, 1)
    return Contact(point=point + intercept * normal, forces=forces_a, heights=heights_a, peak_force_n=peak)
