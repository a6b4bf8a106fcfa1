"""Where the project's data folders are when running from the source tree."""

from __future__ import annotations

from pathlib import Path


def urdf_dir() -> Path:
    """The project's urdf/ folder (robot description, MuJoCo scene): <repo>/urdf beside python/.

    Raises FileNotFoundError when the package does not run from a source checkout (e.g. an installed
    wheel without the urdf/ folder), naming the path it looked at.
    """
    candidate = Path(__file__).resolve().parents[2] / "urdf"
    if not (candidate / "baxter_right_arm.urdf").is_file():
        raise FileNotFoundError(
            f"the project's urdf/ folder was not found at {candidate} (baxter2048 looks for it beside "
            "python/ in a source checkout); pass an explicit URDF path instead"
        )
    return candidate
