"""`baxter2048 swipes`: the phone-pose perturbation and the command's JSON report."""

from __future__ import annotations

import json

import numpy as np
import pytest
from baxter2048 import cli, control, sim, swipes


def test_perturbed_scene_moves_and_turns_the_phone(tmp_path):
    text = sim.scene_path().read_text()
    out = tmp_path / "scene.xml"
    out.write_text(swipes.perturbed_scene(text, [0.004, -0.003, 0.002], np.deg2rad([0.0, 0.0, 3.0])))
    base, moved = sim.World(), sim.World(out)
    T0, T1 = base.body_pose("phone"), moved.body_pose("phone")
    assert np.allclose(T1[:3, 3] - T0[:3, 3], [0.004, -0.003, 0.002], atol=1e-9)
    angle = np.degrees(np.arccos(np.clip((np.trace(T0[:3, :3].T @ T1[:3, :3]) - 1) / 2, -1, 1)))
    assert abs(angle - 3.0) < 1e-6
    with pytest.raises(ValueError, match="phone"):
        swipes.perturbed_scene("<mujoco/>", [0, 0, 0], [0, 0, 0])


def test_swipes_command_writes_the_schema(tmp_path):
    path = tmp_path / "swipes.json"
    rc = cli.main(["swipes", "--direction", "right", "--trials", "1", "--seed", "5", "--max-iterations", "4",
                   "--json", str(path)])
    report = json.loads(path.read_text())
    d = report["directions"]["right"]
    for key, kind in (("iterations", int), ("solve_s", float), ("cost", list), ("tracking_rms_mm", float),
                      ("tracking_max_mm", float), ("peak_force_n", float)):
        assert isinstance(d[key], kind), key
    for key in ("trials", "registered_correct", "registered_wrong", "not_registered", "unsafe_force"):
        assert isinstance(report[key], int), key
    assert report["trials"] == 1
    assert report["registered_correct"] + report["registered_wrong"] + report["not_registered"] == 1
    assert rc == (0 if d["registered_intended"] and report["registered_correct"] == 1 else 1)
    assert d["registered_intended"], d


def test_ilqr_settings_from_the_command_line():
    assert swipes.parse_ilqr(["mu_min=1", "derivative_skip=2", "line_search_steps=1,0.3"]) == {
        "mu_min": 1.0, "derivative_skip": 2, "line_search_steps": [1.0, 0.3]}
    with pytest.raises(ValueError, match="KEY=VALUE"):
        swipes.parse_ilqr(["mu_min"])
    with pytest.raises(ValueError, match="mu_min=x"):
        swipes.parse_ilqr(["mu_min=x"])
    # Every field of the bound IlqrSettings, parsed as its type: no list of names to keep up to date.
    parsed = swipes.parse_ilqr(["threads=1", "keep_iterates=true", "regularization=control",
                                "finite_difference.epsilon=1e-7", "finite_difference.mode=central"])
    assert parsed == {"threads": 1, "keep_iterates": True, "regularization": control.RegularizationType.CONTROL,
                      "finite_difference.epsilon": 1e-7, "finite_difference.mode": control.FiniteDifferenceMode.CENTRAL}
    s = control.planner_settings(ilqr=parsed)
    assert s.ilqr.threads == 1 and s.ilqr.keep_iterates and s.ilqr.finite_difference.epsilon == 1e-7
    with pytest.raises(ValueError, match="unknown iLQR setting 'mu'"):
        swipes.parse_ilqr(["mu=1"])
    with pytest.raises(ValueError, match="true or false"):
        swipes.parse_ilqr(["keep_iterates=maybe"])


def test_swipes_at_a_reality_level_are_the_robots_and_record_where_it_found_the_phone(tmp_path):
    path = tmp_path / "swipes.json"
    rc = cli.main(["swipes", "--direction", "left", "--trials", "1", "--seed", "2", "--reality", "nominal",
                   "--json", str(path)])
    report = json.loads(path.read_text())
    assert report["reality"] == "nominal" and report["reality_seed"] == 2
    d = report["directions"]["left"]
    assert d["localization"]["position_error_mm"] < 1.0 and d["localization"]["height_error_mm"] < 0.3
    assert report["trial_details"][0]["reality_seed"] == 3 and "localization" in report["trial_details"][0]
    assert d["registered_intended"] and d["peak_force_n"] < 5.0
    assert d["touch_travel_px"] and max(d["touch_travel_px"]) > 20  # along "left", more than the game's 10 CSS px
    trial = report["trial_details"][0]
    assert ("second_try" in trial) == (trial["outcome"] == "none")
    assert report["second_tries"]["tried"] == sum("second_try" in e for e in report["trial_details"])
    assert rc == (0 if report["registered_correct"] == 1 else 1)


def test_a_trial_whose_phone_is_not_localized_counts_as_not_registered_and_says_why():
    from baxter2048 import swipes

    details = [{"outcome": "correct"}, {"outcome": "not_localized", "error": "touch: no contact felt"},
               {"outcome": "unreachable"}, {"outcome": "wrong", "unsafe_force": True}]
    counts, unsafe = swipes._count(details)
    assert counts == {"correct": 1, "wrong": 1, "none": 2} and unsafe == 1
