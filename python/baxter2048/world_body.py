"""The true arm, glass and touchscreen of a `reality.Reality`, as the C++ world's settings.

    body, loop, panel = world_body.body_reality(r), world_body.joint_loop(r), world_body.touch_panel(r)
    world_body.apply(core_world, r)     # what sim.World(reality=r) does to its own C++ World

Each returns None where every field it covers has its ideal value, and `apply` then leaves the world
untouched: an ideal reality's world is the model's, bit for bit. The random parts (each link's
centre-of-mass direction, the encoders' noise, the panel's jitter, drops and splits) are seeded from
the reality's streams "body_com", "body_encoders" and "touch_panel".

World side only: the robot plans on a World of the scene as it is (its nominal model).
"""

from __future__ import annotations

from baxter2048 import _core
from baxter2048 import reality as reality_mod

_sim = _core.sim


def _ideal(group: str, name: str) -> float:
    return reality_mod.field(group, name).ideal


def _seed(r, stream: str) -> int:
    return int(r.stream(stream).integers(0, 2**63))


def body_reality(r) -> _sim.BodyReality | None:
    """The links, joints, servos and stylus-glass contact of r's body group (None: the model's)."""
    b = r.body
    names = ("mass_scale", "com_offset_mm", "damping_scale", "servo_scale", "tip_stiffness_scale",
             "tip_damping_scale", "glass_friction")
    if all(b[n] == _ideal("body", n) for n in names):
        return None
    out = _sim.BodyReality()
    out.mass_scale = b.mass_scale
    out.com_offset_m = b.com_offset_mm / 1000.0
    out.com_seed = _seed(r, "body_com")
    out.damping_scale = b.damping_scale
    out.servo_scale = b.servo_scale
    out.tip_stiffness_scale = b.tip_stiffness_scale
    out.tip_damping_scale = b.tip_damping_scale
    out.glass_friction = b.glass_friction if b.glass_friction != _ideal("body", "glass_friction") else -1.0
    return out


def joint_loop(r) -> _sim.JointLoopConfig | None:
    """Baxter's joint loop of r's body group: command rate and latency, backlash, encoder noise."""
    b = r.body
    names = ("command_hz", "latency_ms", "backlash_mrad", "encoder_noise_mrad")
    if all(b[n] == _ideal("body", n) for n in names):
        return None
    out = _sim.JointLoopConfig()
    out.command_hz = b.command_hz
    out.latency_s = b.latency_ms / 1000.0
    out.backlash_rad = b.backlash_mrad / 1000.0
    out.encoder_noise_rad = b.encoder_noise_mrad / 1000.0
    out.seed = _seed(r, "body_encoders")
    return out


def touch_panel(r) -> _sim.TouchPanel | None:
    """The phone's panel of r's touch group: report rate and latency, jitter, threshold, drops, splits."""
    t = r.touch
    names = ("report_hz", "latency_ms", "jitter_px", "down_force_scale", "drop_prob", "split_prob")
    if all(t[n] == _ideal("touch", n) for n in names):
        return None
    out = _sim.TouchPanel()
    out.report_hz = t.report_hz
    out.latency_s = t.latency_ms / 1000.0
    out.jitter_px = t.jitter_px
    out.down_force_scale = t.down_force_scale
    out.drop_prob = t.drop_prob
    out.split_prob = t.split_prob
    out.seed = _seed(r, "touch_panel")
    return out


def apply(core, r) -> None:
    """Makes the C++ World `core` (baxter2048._core.sim.World) r's true arm, glass and touchscreen."""
    body, loop, panel = body_reality(r), joint_loop(r), touch_panel(r)
    if body is not None:
        core.apply_body_reality(body)
    if loop is not None:
        core.joint_loop = loop
    if panel is not None:
        core.touch_panel = panel
