"""The reality description: one table, seeded draws, ideal = the robot's own world, and the camera
model that applies the camera and light fields to the simulator's render."""

from __future__ import annotations

import dataclasses
import json
from types import SimpleNamespace

import numpy as np
import pytest
from baxter2048 import camera_optics, reality
from baxter2048.reality import FIELDS, GROUPS, LEVELS, Reality

K_SIM = np.array([[403.78, 0.0, 320.0], [0.0, 403.78, 200.0], [0.0, 0.0, 1.0]])


def test_every_field_has_a_unit_a_doc_and_a_range_per_level_that_contains_nothing_inverted():
    assert {f.group for f in FIELDS} == set(GROUPS)
    for f in FIELDS:
        assert f.unit and f.doc, f
        for level in LEVELS:
            lo, hi = f.range(level)
            assert lo <= hi, (f.group, f.name, level)


def test_ideal_is_the_robots_own_world():
    r = Reality.sample("ideal", seed=123)
    for f in FIELDS:
        assert r.group(f.group)[f.name] == f.ideal
    assert r.phone.x_mm == r.phone.y_mm == r.phone.yaw_deg == r.phone.tilt_deg == 0.0
    assert r.camera.focal_scale == 1.0 and r.camera.k1 == 0.0 and r.light.glare == 0.0
    assert r.app.overlay_prob == 0.0
    one, two = Reality.sample("ideal", seed=1).to_json(), Reality.sample("ideal", seed=2).to_json()
    assert {g: one[g] for g in GROUPS} == {g: two[g] for g in GROUPS}  # whatever the seed


@pytest.mark.parametrize("level", ["nominal", "hard"])
def test_draws_lie_in_their_ranges_and_the_same_seed_draws_the_same(level):
    a, b, c = Reality.sample(level, 7), Reality.sample(level, 7), Reality.sample(level, 8)
    assert a == b
    assert a.to_json() == b.to_json()
    assert a != c
    for f in FIELDS:
        lo, hi = f.range(level)
        assert lo <= a.group(f.group)[f.name] <= hi, (f.group, f.name)
    # The phone lies somewhere else on every seed.
    xs = {Reality.sample(level, s).phone.x_mm for s in range(20)}
    assert len(xs) == 20


def test_hard_reaches_further_than_nominal():
    nominal = [Reality.sample("nominal", s).phone for s in range(200)]
    hard = [Reality.sample("hard", s).phone for s in range(200)]
    assert max(abs(p.x_mm) for p in nominal) <= 40.0 < max(abs(p.x_mm) for p in hard) <= 80.0
    assert max(abs(p.yaw_deg) for p in nominal) <= 20.0 < max(abs(p.yaw_deg) for p in hard) <= 45.0
    assert all(p.tilt_deg == 0.0 for p in nominal) and max(p.tilt_deg for p in hard) > 10.0


def test_one_groups_ranges_do_not_change_another_groups_draw():
    wider_light = tuple(dataclasses.replace(f, nominal=(f.nominal[0] - 1.0, f.nominal[1] + 1.0))
                        if f.group == "light" else f for f in FIELDS)
    a = Reality.sample("nominal", 5)
    b = Reality.sample("nominal", 5, fields=wider_light)
    assert a.light != b.light
    for g in GROUPS:
        if g != "light":
            assert dict(a.group(g)) == dict(b.group(g)), g
    # Nor does a field's range move the other fields of its own group (one draw per row).
    wider_x = tuple(dataclasses.replace(f, nominal=(-90.0, 90.0)) if (f.group, f.name) == ("phone", "x_mm") else f
                    for f in FIELDS)
    c = Reality.sample("nominal", 5, fields=wider_x)
    assert c.phone.x_mm != a.phone.x_mm
    assert {k: v for k, v in c.phone.items() if k != "x_mm"} == {k: v for k, v in a.phone.items() if k != "x_mm"}


def test_to_json_holds_the_level_the_seed_and_every_drawn_value():
    r = Reality.sample("hard", 11)
    j = json.loads(json.dumps(r.to_json()))
    assert j["level"] == "hard" and j["seed"] == 11
    assert list(j)[2:] == list(GROUPS)
    for f in FIELDS:
        assert j[f.group][f.name] == r.group(f.group)[f.name]


def test_an_unknown_level_lists_the_levels():
    with pytest.raises(ValueError, match="ideal, nominal, hard"):
        Reality.sample("realistic", 0)


def test_unknown_fields_and_groups_are_named():
    r = Reality.sample("nominal", 0)
    with pytest.raises(AttributeError, match="x_cm"):
        _ = r.phone.x_cm
    with pytest.raises(AttributeError, match="robot"):
        _ = r.robot
    with pytest.raises(KeyError, match="phone.z_mm"):
        reality.field("phone", "z_mm")


def test_what_nothing_applies_yet_is_listed_and_said_in_its_doc():
    missing = reality.not_applied()
    assert not {"body.mass_scale", "touch.latency_ms", "faults.rate"} & set(missing)
    assert "camera.k1" not in missing and "light.colour_temp_k" not in missing and "phone.x_mm" not in missing
    for f in FIELDS:
        assert ("does not apply it yet" in f.doc) == (not f.applied_by), (f.group, f.name)


def test_streams_are_seeded_by_name_apart_from_the_draws():
    r = Reality.sample("nominal", 3)
    a = r.stream("camera_frames").random(4)
    assert np.array_equal(a, Reality.sample("nominal", 3).stream("camera_frames").random(4))
    assert not np.array_equal(a, r.stream("app_overlays").random(4))
    assert not np.array_equal(a, Reality.sample("nominal", 4).stream("camera_frames").random(4))


def _scene(seed=0):
    rng = np.random.default_rng(seed)
    img = np.full((400, 640, 3), (150, 120, 90), np.uint8)
    img[60:340, 220:420] = (250, 248, 239)
    img[150:290, 250:390] = rng.integers(150, 220, size=(140, 140, 3), dtype=np.uint8)
    return img


def test_the_camera_model_at_ideal_gives_the_render_back_exactly():
    cam = camera_optics.CameraModel(Reality.ideal(), K_SIM)
    img = _scene()
    assert np.array_equal(cam.see(img), img)
    assert np.allclose(cam.true_intrinsics, camera_optics.opencv_intrinsics(K_SIM))


def test_the_camera_model_is_deterministic_for_a_reality_seed_and_changes_the_image_at_nominal():
    img = _scene()
    frames = []
    for _ in range(2):
        cam = camera_optics.CameraModel(Reality.sample("nominal", 9), K_SIM)
        frames.append([cam.see(img), cam.see(img)])
    assert np.array_equal(frames[0][0], frames[1][0]) and np.array_equal(frames[0][1], frames[1][1])
    assert not np.array_equal(frames[0][0], frames[0][1])  # each frame its own noise
    assert np.abs(frames[0][0].astype(int) - img).mean() > 1.0


def test_the_glare_lies_where_the_lamp_mirrors_in_the_glass():
    glass = SimpleNamespace(center=np.zeros(3), right=np.array([1.0, 0, 0]), up=np.array([0, 1.0, 0]),
                            normal=np.array([0, 0, 1.0]), half_width=0.05, half_height=0.1)
    camera, lamp = np.array([0.01, 0.0, 0.2]), np.array([-0.2, 0.05, 1.0])
    p = camera_optics.specular_point(lamp, camera, glass)
    assert p is not None and abs(p[2]) < 1e-12
    # Equal angles: the incoming and outgoing rays make the same angle with the normal.
    a, b = lamp - p, camera - p
    assert np.isclose(a[2] / np.linalg.norm(a), b[2] / np.linalg.norm(b))
    assert np.isclose(np.cross(a, [0, 0, 1]) @ b, 0.0, atol=1e-12)  # in one plane with the normal
    assert camera_optics.specular_point(np.array([-5.0, 0.0, 0.3]), camera, glass) is None  # off the glass
