"""Baxter's right arm: forward kinematics, Jacobian, inverse kinematics, joint limits.

    >>> from baxter2048.kinematics import Arm
    >>> arm = Arm()                       # urdf/baxter_right_arm.urdf, base -> right_hand
    >>> T = arm.fk(np.zeros(7))           # 4x4 pose of right_hand in the base frame
    >>> J = arm.jacobian(q)               # 6x7, rows vx vy vz wx wy wz (base frame, at the tip)
    >>> q = arm.ik(T, q0)                 # within the joint limits; raises UnreachablePoseError
    >>> arm.fk_frame(q, "stylus_tip")     # any frame of arm.frame_names

Everything runs in the C++ core (urdfdom + our URDF->KDL builder + a hand-rolled chain evaluator,
see cpp/kinematics/); this module only resolves the default URDF and turns IK failure into an
exception. `Arm` subclasses the C++ class, so fk/jacobian calls go straight to C++.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from baxter2048 import _core
from baxter2048._paths import urdf_dir

__all__ = ["Arm", "IkResult", "KdlReference", "UnreachablePoseError", "default_urdf"]

IkResult = _core.kinematics.IkResult
KdlReference = _core.kinematics.KdlReference


class UnreachablePoseError(ValueError):
    """IK found no joint vector within the limits that reaches the pose; `.result` is the best try."""

    def __init__(self, message: str, result: IkResult):
        super().__init__(message)
        self.result = result


def default_urdf() -> Path:
    """The project's own description of Baxter's torso, right arm and stylus."""
    return urdf_dir() / "baxter_right_arm.urdf"


class Arm(_core.kinematics.Arm):
    """The serial chain base -> tip of a URDF (default: the project's Baxter right arm).

    Methods (all numpy in, numpy out; joint vectors have `dof` entries, poses are 4x4):
      fk(q), fk_frame(q, name), fk_batch(qs[N, dof], frame="") -> [N, 4, 4],
      jacobian(q) -> 6 x dof, jacobian_frame(q, name), ik(pose, q0), solve_ik(pose, q0, ...).
    Properties: joint_names, frame_names, limits -> (lower, upper), lower, upper, velocity_limits,
      effort_limits, damping, dof, base, tip, source (the URDF path).
    Errors: a missing or malformed URDF, an unknown frame or a wrong-length joint vector raise
    ValueError saying what and where.
    """

    def __init__(self, urdf: str | Path | None = None, base: str = "base", tip: str = "right_hand"):
        path = default_urdf() if urdf is None else Path(urdf)
        super().__init__(str(path), base, tip)

    @property
    def limits(self) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) joint position limits in rad (+-inf for continuous joints)."""
        return self.lower, self.upper

    def ik(
        self,
        pose: np.ndarray,
        q0: np.ndarray | None = None,
        *,
        position_tolerance: float = 1e-5,
        rotation_tolerance: float = 1e-4,
        orientation_weight: float = 0.2,
        max_iterations: int = 100,
        max_restarts: int = 40,
        seed: int = 0,
    ) -> np.ndarray:
        """Joint vector putting the tip at `pose` (4x4, base frame), within the joint limits.

        Starts at q0 (default: the middle of the limits) and restarts from seeded random joint
        vectors when a descent stalls. orientation_weight=0 solves for the position only.
        Raises UnreachablePoseError (a ValueError) with the best errors reached when it fails.
        """
        result = self.solve_ik(pose, q0, position_tolerance=position_tolerance,
                               rotation_tolerance=rotation_tolerance,
                               orientation_weight=orientation_weight, max_iterations=max_iterations,
                               max_restarts=max_restarts, seed=seed)
        if not result.converged:
            message = self.describe_failure(pose, result, position_tolerance, rotation_tolerance)
            raise UnreachablePoseError(message, result)
        return result.q

    def solve_ik(self, pose, q0=None, **options) -> IkResult:
        """Like ik() but never raises on failure: returns an IkResult (q, converged, errors, counts)."""
        if q0 is None:
            lower, upper = self.lower, self.upper
            q0 = np.where(np.isfinite(lower) & np.isfinite(upper), 0.5 * (lower + upper), 0.0)
        return super().solve_ik(pose, q0, **options)

    def __repr__(self) -> str:
        return f"Arm(urdf={self.source!r}, base={self.base!r}, tip={self.tip!r}, dof={self.dof})"
