"""Where the package's data is, installed from a wheel or run from a source checkout alike.

A wheel carries it all as package data beside this file: baxter2048/urdf/ (the robot description and
the MuJoCo scene), baxter2048/assets/ (the shipped weights, fonts/ the display's font) and
baxter2048/benchmarks/. A source checkout (the editable install) has urdf/ and benchmarks/ at the
repository's root, beside python/; assets/ is in the package there too.
"""

from __future__ import annotations

from pathlib import Path

PACKAGE = Path(__file__).resolve().parent
SOURCE_ROOT = PACKAGE.parents[1]  # <repo> when the package runs from <repo>/python/baxter2048


def _data_dir(name: str, marker: str) -> Path:
    """The package's `name` folder (a wheel), else the checkout's (beside python/); FileNotFoundError
    naming both places when neither holds `marker`."""
    candidates = (PACKAGE / name, SOURCE_ROOT / name)
    for c in candidates:
        if (c / marker).is_file():
            return c
    raise FileNotFoundError(
        f"baxter2048's {name}/ folder (with {marker}) was found neither in the installed package "
        f"({candidates[0]}) nor beside python/ in a source checkout ({candidates[1]}); reinstall the package")


def urdf_dir() -> Path:
    """The project's urdf/ folder: the robot description (baxter_right_arm.urdf) and the MuJoCo scene."""
    return _data_dir("urdf", "baxter_right_arm.urdf")


def scene() -> Path:
    """The MuJoCo scene, urdf/scene.xml (generated from the URDF by scripts/make_scene.py)."""
    return urdf_dir() / "scene.xml"


def assets_dir() -> Path:
    """The shipped weights (digits_mlp.pt, dqn.pt) and fonts/."""
    return PACKAGE / "assets"


def font(name: str = "ClearSans-Bold.ttf") -> Path:
    """A font shipped with the package (assets/fonts/, with its licence)."""
    return assets_dir() / "fonts" / name


def benchmarks_dir() -> Path:
    """The benchmarks (bench_NAME.py) that `baxter2048 bench` runs."""
    return _data_dir("benchmarks", "bench_game.py")
