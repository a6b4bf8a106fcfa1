"""How the world differs from what the robot believes: one seeded description, drawn per game.

    from baxter2048.reality import Reality
    r = Reality.sample("nominal", seed=7)
    r.phone.x_mm, r.camera.focal_scale, r.light.colour_temp_k    # drawn values
    record["reality"] = r.to_json()                               # {"level", "seed", group: {name: value}}

Every field -- its group, name, unit, value in the `ideal` world and range at `nominal` and `hard` --
is one row of `FIELDS`; nothing else in the project holds these figures. `ideal` is the world the
robot believes (every offset 0, the light neutral, the app instantaneous): drawing it gives exactly
that world. A range (lo, hi) is drawn uniformly; lo == hi is a fixed value.

Each group draws from its own seeded stream (the seed and the group's name), so changing one group's
rows leaves every other group's draw as it was; every row consumes one draw whatever its range, so a
range change moves no other field of its group either. Per-event randomness (a frame's noise, when an
overlay appears) comes from `Reality.stream(name)`, seeded apart from the field draws.

This is the world side: the robot's loop must not read a Reality (it knows only its nominal model).

`applied_by` says which component makes a field true in the simulated world: "camera_optics" (the
C++ camera model `baxter2048._core.vision.CameraOptics`, driven by `camera_optics.CameraModel`, which
`sim.World.hand_image` uses) or "world" (`sim.World` and its `app.PhoneApp`: the phone's pose, the
camera's mount, the ambient light, the screen's brightness, the app's timing; through `world_body`
the true arm, glass and touchscreen; through `faults` the injected faults). A field with an
empty `applied_by` -- its doc says "The world does not apply it yet." -- is drawn and recorded but
has no effect so far; `not_applied()` lists them, and a record can carry that list.
"""

from __future__ import annotations

import zlib
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

LEVELS = ("ideal", "nominal", "hard")
# The groups in record order. body, touch and faults describe the arm, the touchscreen and injected
# faults.
GROUPS = ("phone", "camera", "light", "app", "body", "touch", "faults")

_NOT_YET = " The world does not apply it yet."


@dataclass(frozen=True)
class Field:
    """One row of the table: a value in the ideal world and a uniform range per other level."""

    group: str
    name: str
    unit: str
    ideal: float
    nominal: tuple[float, float]
    hard: tuple[float, float]
    doc: str
    applied_by: str = ""  # the component that applies it; "" = nothing yet (the doc says so)

    def range(self, level: str) -> tuple[float, float]:
        if level == "ideal":
            return (self.ideal, self.ideal)
        return self.nominal if level == "nominal" else self.hard


def _sym(a: float) -> tuple[float, float]:
    return (-a, a)


def _fixed(v: float) -> tuple[float, float]:
    return (v, v)


_F = Field
FIELDS: tuple[Field, ...] = (
    # ---------------------------------------------------------------- phone: where it lies on the table
    _F("phone", "x_mm", "mm", 0.0, _sym(40.0), _sym(80.0),
       "Phone offset from its nominal spot along the base frame's x (away from the robot).", "world"),
    _F("phone", "y_mm", "mm", 0.0, _sym(40.0), _sym(80.0),
       "Phone offset from its nominal spot along the base frame's y.", "world"),
    _F("phone", "yaw_deg", "deg", 0.0, _sym(20.0), _sym(45.0),
       "Phone rotation about the table's normal, about the screen's centre.", "world"),
    _F("phone", "tilt_deg", "deg", 0.0, _fixed(0.0), (0.0, 15.0),
       "Phone on a stand: the screen tilted up about its bottom edge (hard only).", "world"),
    # ---------------------------------------------------------------- camera: the true hand camera
    # against the calibration the robot believes (pinhole K of the scene, no distortion, the URDF mount).
    _F("camera", "focal_scale", "1", 1.0, (0.98, 1.02), (0.97, 1.03),
       "True focal length / believed focal length (both axes).", "camera_optics"),
    _F("camera", "cx_px", "px", 0.0, _sym(6.0), _sym(9.0),
       "True principal point minus believed, x (at 640 x 400).", "camera_optics"),
    _F("camera", "cy_px", "px", 0.0, _sym(6.0), _sym(9.0),
       "True principal point minus believed, y (at 640 x 400).", "camera_optics"),
    _F("camera", "k1", "1", 0.0, _sym(0.03), _sym(0.06),
       "Radial distortion r^2 coefficient (normalised image coordinates); the robot believes 0.",
       "camera_optics"),
    _F("camera", "k2", "1", 0.0, _sym(0.01), _sym(0.02),
       "Radial distortion r^4 coefficient; the robot believes 0.", "camera_optics"),
    _F("camera", "mount_x_mm", "mm", 0.0, _sym(2.0), _sym(3.0),
       "Camera mount offset along the camera frame's x, against the URDF.", "world"),
    _F("camera", "mount_y_mm", "mm", 0.0, _sym(2.0), _sym(3.0),
       "Camera mount offset along the camera frame's y.", "world"),
    _F("camera", "mount_z_mm", "mm", 0.0, _sym(2.0), _sym(3.0),
       "Camera mount offset along the camera frame's z (its optical axis).", "world"),
    _F("camera", "mount_roll_deg", "deg", 0.0, _sym(0.5), _sym(0.75),
       "Camera mount rotation about its optical axis.", "world"),
    _F("camera", "mount_pitch_deg", "deg", 0.0, _sym(0.5), _sym(0.75),
       "Camera mount rotation about its x axis.", "world"),
    _F("camera", "mount_yaw_deg", "deg", 0.0, _sym(0.5), _sym(0.75),
       "Camera mount rotation about its y axis.", "world"),
    _F("camera", "shot_noise", "DN", 0.0, (0.01, 0.05), (0.03, 0.12),
       "Shot noise: variance = shot_noise * signal, in 8-bit linear-light DN.", "camera_optics"),
    _F("camera", "read_noise", "DN", 0.0, (0.2, 0.8), (0.5, 1.5),
       "Read noise: standard deviation in 8-bit linear-light DN.", "camera_optics"),
    _F("camera", "exposure_ms", "ms", 0.0, (8.0, 16.0), (16.0, 33.0),
       "Shutter time: the motion blur is the image-plane velocity of the scene times this.",
       "camera_optics"),
    _F("camera", "shake_px", "px", 0.0, (0.0, 1.5), (0.0, 4.0),
       "The arm's residual vibration at capture: each frame is blurred by up to this length in a random"
       " direction.", "camera_optics"),
    _F("camera", "auto_exposure", "bool", 0.0, _fixed(1.0), _fixed(1.0),
       "1: the camera scales its gain so that the frame's mean linear level is AE_TARGET.", "camera_optics"),
    _F("camera", "ae_bias_ev", "EV", 0.0, _sym(0.3), _sym(0.7),
       "Auto-exposure error: the gain is off by 2^bias (only with auto_exposure).", "camera_optics"),
    # ---------------------------------------------------------------- light
    _F("light", "intensity", "1", 1.0, (0.6, 1.4), (0.5, 1.7),
       "Room light intensity / the scene's; scales the whole frame's linear light (the camera's"
       " auto-exposure then compensates).", "camera_optics"),
    _F("light", "colour_temp_k", "K", 6500.0, (3000.0, 6500.0), (2700.0, 8000.0),
       "Colour temperature of the light; the camera's white balance is fixed for 6500 K, so the frame"
       " takes the Planckian tint of this temperature (the screen too: the harder case for the reader).",
       "camera_optics"),
    _F("light", "azimuth_deg", "deg", 0.0, (-180.0, 180.0), (-180.0, 180.0),
       "Direction of the main lamp from the screen's centre, about the table's normal: places the glare"
       " patch (camera_optics); the world's shading does not follow it yet.", "camera_optics"),
    _F("light", "elevation_deg", "deg", 90.0, (55.0, 90.0), (35.0, 90.0),
       "Elevation of the main lamp above the table (90 = overhead).", "camera_optics"),
    _F("light", "distance_m", "m", 1.5, (1.0, 2.0), (0.6, 2.0),
       "Distance of the main lamp from the screen's centre.", "camera_optics"),
    _F("light", "ambient", "1", 1.0, (0.7, 1.3), (0.4, 1.6),
       "Ambient light / the scene's (diffuse fill of the table and the phone's body).", "world"),
    _F("light", "screen_brightness", "1", 1.0, (0.7, 1.0), (0.5, 1.0),
       "The phone's screen brightness setting: scales the display's emitted light.", "world"),
    _F("light", "glare", "1", 0.0, (0.0, 0.6), (0.3, 1.5),
       "Peak linear light the lamp's specular reflection on the glass adds (1 = full scale); the patch"
       " lies where the lamp mirrors in the glass towards the camera, so it moves with the camera.",
       "camera_optics"),
    _F("light", "glare_radius_mm", "mm", 0.0, (4.0, 12.0), (4.0, 20.0),
       "Radius (Gaussian sigma) of the glare patch on the glass.", "camera_optics"),
    # ---------------------------------------------------------------- app: the original game's timing
    _F("app", "slide_ms", "ms", 0.0, _fixed(100.0), _fixed(100.0),
       "Tiles slide for this long after a move (the original's 100 ms transition).", "world"),
    _F("app", "pop_ms", "ms", 0.0, _fixed(200.0), _fixed(200.0),
       "The new tile appears after the slide and pops for this long; merged tiles pulse as long.", "world"),
    _F("app", "overlay_prob", "1/move", 0.0, _fixed(0.02), _fixed(0.05),
       "Probability per move that a banner covers the top third of the screen.", "world"),
    _F("app", "overlay_min_s", "s", 0.0, _fixed(1.0), _fixed(1.0),
       "Shortest banner (each banner's duration is drawn uniformly in [min, max]).", "world"),
    _F("app", "overlay_max_s", "s", 0.0, _fixed(3.0), _fixed(3.0), "Longest banner.", "world"),
    # ---------------------------------------------------------------- body: the arm against its model
    # (the true world's model only: the robot plans on a World of the scene as it is; world_body.py)
    _F("body", "mass_scale", "1", 1.0, (0.85, 1.15), (0.85, 1.15),
       "Link masses (and inertias) / the URDF's, one factor for every moving link; the gravity compensation"
       " keeps the URDF's figures, so the servos hold the difference.", "world"),
    _F("body", "com_offset_mm", "mm", 0.0, (0.0, 10.0), (0.0, 10.0),
       "Centre-of-mass offset of each moving link from the URDF's, in a random direction per link (the"
       " reality's \"body_com\" stream).", "world"),
    _F("body", "damping_scale", "1", 1.0, (0.6, 1.4), (0.6, 1.4),
       "Joint damping and friction loss / the model's (the scene's friction loss is 0: damping only).", "world"),
    _F("body", "servo_scale", "1", 1.0, (0.75, 1.25), (0.75, 1.25),
       "Joint servo stiffness and damping (the position servos' kp and kv) / the model's; World.servo_gains"
       " stays the model's.", "world"),
    _F("body", "command_hz", "Hz", 0.0, _fixed(100.0), _fixed(100.0),
       "Joint command rate: the servos see the command sampled at this rate, each sample held until the"
       " next (0: every physics step, the model's).", "world"),
    _F("body", "latency_ms", "ms", 0.0, (5.0, 15.0), (5.0, 15.0),
       "Joint command latency: a command sample reaches the servos this much later.", "world"),
    _F("body", "encoder_noise_mrad", "mrad", 0.0, (0.0, 0.1), (0.0, 0.2),
       "Joint encoder noise (standard deviation) of the positions the robot reads (World.qpos, get_state"
       " inside robot_side(); seeded, the same until the next physics step); the velocities carry it"
       " differenced over a command period.", "world"),
    _F("body", "backlash_mrad", "mrad", 0.0, (0.0, 0.5), (0.0, 1.0),
       "Joint backlash/compliance dead band (full width): a servo pulls only on its error beyond half"
       " of it.", "world"),
    _F("body", "tip_stiffness_scale", "1", 1.0, (0.7, 1.3), (0.7, 1.3),
       "Stylus tip contact stiffness (the stylus-glass pair's direct solref) / the model's.", "world"),
    _F("body", "tip_damping_scale", "1", 1.0, (0.7, 1.3), (0.7, 1.3),
       "Stylus tip contact damping / the model's.", "world"),
    _F("body", "glass_friction", "1", 0.3, (0.1, 0.6), (0.1, 0.6),
       "Friction coefficient of the stylus on the glass (the scene's is 0.3).", "world"),
    # ---------------------------------------------------------------- touch: the phone's touchscreen
    _F("touch", "report_hz", "Hz", 0.0, (60.0, 240.0), (60.0, 240.0),
       "Touch report rate (0: every physics step, the model's): a touch is timed and placed by its"
       " reports.", "world"),
    _F("touch", "latency_ms", "ms", 0.0, (20.0, 80.0), (20.0, 80.0),
       "Touch report latency: a touch's times include it, and its gesture reaches the game when its"
       " lift-off report arrives.", "world"),
    _F("touch", "jitter_px", "px", 0.0, _fixed(1.0), _fixed(1.0),
       "Reported position jitter (uniform, +-, on every report).", "world"),
    _F("touch", "down_force_scale", "1", 1.0, (0.7, 1.3), (0.7, 1.3),
       "Touch-down force threshold / the model's (World.touch_config() keeps the model's).", "world"),
    _F("touch", "drop_prob", "1/touch", 0.0, _fixed(0.0), _fixed(0.005),
       "Probability a touch is lost (hard only, 0.5 %; counted in World.touch_events()).", "world"),
    _F("touch", "split_prob", "1/touch", 0.0, _fixed(0.0), _fixed(0.005),
       "Probability a touch is reported as two, lifted for a report in its middle half (hard only, 0.5 %;"
       " counted in World.touch_events()).", "world"),
    # ---------------------------------------------------------------- faults: injected mid-game
    # (World.between_moves / World.inject; faults.py describes each class's effect)
    _F("faults", "rate", "1/move", 0.0, _fixed(0.0), _fixed(0.0),
       "Probability per move of an injected fault: 0 at every level, set by --faults RATE"
       " (Reality.with_faults).", "world"),
    _F("faults", "nudge_min_mm", "mm", 0.0, _fixed(5.0), _fixed(5.0),
       "A nudged phone moves at least this far (each nudge drawn in [min, max]).", "world"),
    _F("faults", "nudge_max_mm", "mm", 0.0, _fixed(20.0), _fixed(20.0), "... and at most this far.", "world"),
    _F("faults", "nudge_max_deg", "deg", 0.0, _fixed(3.0), _fixed(3.0),
       "A nudge turns the phone by up to this much.", "world"),
    _F("faults", "freeze_min_s", "s", 0.0, _fixed(0.3), _fixed(0.3),
       "A frozen app stays frozen at least this long (drawn in [min, max]).", "world"),
    _F("faults", "freeze_max_s", "s", 0.0, _fixed(1.0), _fixed(1.0), "... and at most this long.", "world"),
    _F("faults", "nudge_leash_mm", "mm", 0.0, _fixed(30.0), _fixed(30.0),
       "Nudges keep the screen's centre within this of where the game began (a nudge that would leave"
       " it goes the other way).", "world"),
    _F("faults", "nudge_leash_deg", "deg", 0.0, _fixed(6.0), _fixed(6.0),
       "... and the phone's turn within this of its turn when the game began.", "world"),
    _F("faults", "stall_min_s", "s", 0.0, _fixed(0.1), _fixed(0.1),
       "A stalled joint is held at least this long (drawn in [min, max]).", "world"),
    _F("faults", "stall_max_s", "s", 0.0, _fixed(0.3), _fixed(0.3), "... and at most this long.", "world"),
    _F("faults", "stall_torque", "1", 0.0, _fixed(0.0), _fixed(0.0),
       "A stalled joint is held by a friction of (1 - this) x its servo's force limit: its servo moves it"
       " with this fraction of its torque, once its error saturates it (0: held still).", "world"),
)

# The auto-exposure's aim: mean linear luminance of the frame. 0.335 is what the ideal render at the
# viewing pose has (screen, phone and table: 0.334-0.337 over 40 boards), so at the ideal light the
# camera keeps that frame's exposure.
AE_TARGET = 0.335


def _check_table(fields: tuple[Field, ...]) -> None:
    seen = set()
    for f in fields:
        if f.group not in GROUPS:
            raise ValueError(f"reality field {f.group}.{f.name}: unknown group (groups: {', '.join(GROUPS)})")
        if (f.group, f.name) in seen:
            raise ValueError(f"reality field {f.group}.{f.name} is listed twice")
        seen.add((f.group, f.name))
        for level in ("nominal", "hard"):
            lo, hi = f.range(level)
            if not lo <= hi:
                raise ValueError(f"reality field {f.group}.{f.name}: {level} range {lo}..{hi} is empty")


_check_table(FIELDS)


def _seed_for(seed: int, name: str, purpose: int) -> np.random.SeedSequence:
    # crc32 of the name: stable across runs and Python versions (hash() is salted).
    return np.random.SeedSequence([int(seed), zlib.crc32(name.encode()), purpose])


class Group(Mapping[str, float]):
    """The drawn values of one group: `group.x_mm` or `group["x_mm"]`."""

    def __init__(self, name: str, values: dict[str, float]):
        self._name = name
        self._values = MappingProxyType(dict(values))

    def __getattr__(self, key: str) -> float:
        if key.startswith("_"):
            raise AttributeError(key)
        try:
            return self._values[key]
        except KeyError:
            raise AttributeError(f"reality group {self._name!r} has no field {key!r} "
                                 f"(fields: {', '.join(self._values)})") from None

    def __getitem__(self, key: str) -> float:
        return self._values[key]

    def __iter__(self):
        return iter(self._values)

    def __len__(self) -> int:
        return len(self._values)

    def __repr__(self) -> str:
        return f"Group({self._name!r}, {dict(self._values)})"


class Reality:
    """One draw of the world's differences from the robot's beliefs (see the module doc)."""

    def __init__(self, level: str, seed: int, values: Mapping[str, Mapping[str, float]]):
        self.level = level
        self.seed = int(seed)
        self._groups = {g: Group(g, dict(values.get(g, {}))) for g in GROUPS}

    @classmethod
    def sample(cls, level: str = "ideal", seed: int = 0, fields: tuple[Field, ...] = FIELDS) -> Reality:
        """Draws every field at `level` ("ideal", "nominal" or "hard") from `seed`."""
        if level not in LEVELS:
            raise ValueError(f"unknown reality level {level!r}: the levels are {', '.join(LEVELS)}")
        if fields is not FIELDS:
            _check_table(fields)
        values: dict[str, dict[str, float]] = {g: {} for g in GROUPS}
        for group in GROUPS:
            rng = np.random.default_rng(_seed_for(seed, group, 0))
            for f in fields:
                if f.group != group:
                    continue
                lo, hi = f.range(level)
                u = rng.random()  # one draw per row whatever its range (see the module doc)
                values[group][f.name] = float(f.ideal) if level == "ideal" else float(lo + u * (hi - lo))
        return cls(level, seed, values)

    @classmethod
    def ideal(cls) -> Reality:
        return cls.sample("ideal", 0)

    def with_faults(self, rate: float) -> Reality:
        """This reality with faults injected at `rate` per move (faults.rate; --faults RATE). ValueError
        naming the value when it is not a probability."""
        rate = check_fault_rate(rate)
        values = {g: dict(self._groups[g]) for g in GROUPS}
        values["faults"]["rate"] = rate
        return Reality(self.level, self.seed, values)

    def __getattr__(self, key: str) -> Group:
        if key.startswith("_"):
            raise AttributeError(key)
        groups = self.__dict__.get("_groups", {})
        if key in groups:
            return groups[key]
        raise AttributeError(f"Reality has no group {key!r} (groups: {', '.join(GROUPS)})")

    def group(self, name: str) -> Group:
        return getattr(self, name)

    def stream(self, name: str) -> np.random.Generator:
        """A fresh generator for per-event draws named `name` (e.g. "camera_frames", "app_overlays"):
        the same (seed, name) always starts the same sequence, apart from the field draws."""
        return np.random.default_rng(_seed_for(self.seed, name, 1))

    def to_json(self) -> dict:
        """{"level", "seed", group: {field: value}} for a game's JSON record."""
        out: dict = {"level": self.level, "seed": self.seed}
        for g in GROUPS:
            out[g] = dict(self._groups[g])
        return out

    def __eq__(self, other) -> bool:
        return isinstance(other, Reality) and self.to_json() == other.to_json()

    def __repr__(self) -> str:
        return f"Reality(level={self.level!r}, seed={self.seed})"


def check_fault_rate(rate) -> float:
    """`rate` as a float if it is a probability per move in [0, 1]; else ValueError naming it."""
    try:
        r = float(rate)
    except (TypeError, ValueError):
        raise ValueError(f"fault rate {rate!r} is not a number (a probability per move in [0, 1])") from None
    if not 0.0 <= r <= 1.0:
        raise ValueError(f"fault rate {rate!r} is outside [0, 1] (a probability per move)")
    return r


def not_applied(fields: tuple[Field, ...] = FIELDS) -> list[str]:
    """"group.name" of every field nothing in the simulated world applies yet."""
    return [f"{f.group}.{f.name}" for f in fields if not f.applied_by]


def field(group: str, name: str) -> Field:
    """The table row of group.name (KeyError naming it when there is none)."""
    for f in FIELDS:
        if f.group == group and f.name == name:
            return f
    raise KeyError(f"no reality field {group}.{name}")


def table() -> list[dict]:
    """The table as rows of plain values (for docs and --help)."""
    return [{"group": f.group, "name": f.name, "unit": f.unit, "ideal": f.ideal, "nominal": list(f.nominal),
             "hard": list(f.hard), "applied_by": f.applied_by, "doc": f.doc} for f in FIELDS]
