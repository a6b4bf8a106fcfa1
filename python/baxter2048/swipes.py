"""`baxter2048 swipes`: optimize the four iLQR swipes from the viewing pose, execute them in the full
world, run randomized trials, and report (the paper's actuation; its Fig. 3 with --plot).

Randomized trials perturb the start joints by U(-0.02, 0.02) rad each and the phone's pose by
U(-5, 5) mm along each world axis and U(-3, 3) degrees about each; the planner sees the perturbed
world (as the robot would after locating the phone) and plans from the perturbed arm state.

With --reality nominal|hard the swipes are the robot's: each (the four nominal swipes: the world drawn
from --reality-seed; trial i: from --reality-seed + 1 + i) in a world drawn at that level, the phone
found by the robot (robot.Localizer, inside the world's ground-truth fence), the swipe planned on the
robot's own model from its viewing pose (trials: its joints perturbed as above) and executed in the
world as the robot executes it; the record adds each swipe's localization errors.
"""

from __future__ import annotations

import argparse
import functools
import json
import re
import sys
import tempfile
from pathlib import Path

import numpy as np


def parse_ilqr(items: list[str]) -> dict:
    """['mu_min=1', 'line_search_steps=1,0.3'] -> {'mu_min': 1.0, 'line_search_steps': [1.0, 0.3]}: each
    value parsed as the type of the IlqrSettings field it sets (found by reflection over the bound
    struct; dotted names reach nested ones: finite_difference.epsilon=1e-7)."""
    from baxter2048 import control

    out: dict = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise ValueError(f"--ilqr wants KEY=VALUE, got {item!r}")
        current = control.SwipePlannerSettings().ilqr
        *path, name = key.split(".")
        for part in path:
            current = getattr(current, part, None)
        if current is None or name not in control.fields(current):
            known = ", ".join(control.fields(control.IlqrSettings()))
            raise ValueError(f"--ilqr {item!r}: unknown iLQR setting {key!r} (known: {known})")
        default = getattr(current, name)
        try:
            out[key] = _parse_like(default, value)
        except (ValueError, KeyError) as e:
            raise ValueError(f"--ilqr {item!r}: {e}") from None
    return out


def _parse_like(default, text: str):
    """`text` as a value of the type of `default` (bool, int, float, list of floats, or a bound enum)."""
    if isinstance(default, bool):
        if text.lower() not in ("true", "false", "1", "0"):
            raise ValueError(f"expected true or false, got {text!r}")
        return text.lower() in ("true", "1")
    if isinstance(default, int):
        return int(text)
    if isinstance(default, float):
        return float(text)
    if isinstance(default, list):
        return [float(v) for v in text.split(",")]
    members = getattr(type(default), "__members__", None)
    if members is not None:
        if text.upper() not in members:
            raise ValueError(f"expected one of {', '.join(members)}, got {text!r}")
        return members[text.upper()]
    raise ValueError(f"a {type(default).__name__} is set by its fields (KEY.FIELD=VALUE)")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--direction", default=None, help="one of up/right/down/left (default: all four)")
    parser.add_argument("--trials", type=int, default=20,
                        help="randomized trials after the nominal swipes (benchmarks/RESULTS.md reports 400)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the trials' perturbations")
    parser.add_argument("--plot", default=None, help="write the Fig. 3 plot (PNG/PDF) here")
    parser.add_argument("--json", default=None, help="write the figures as JSON here")
    parser.add_argument("--threads", type=int, default=2, help="iLQR worker threads")
    parser.add_argument("--max-iterations", type=int, default=15, help="iLQR iteration budget a swipe")
    parser.add_argument("--scene", default=None, help="MuJoCo scene (default: the project's urdf/scene.xml)")
    parser.add_argument("--ilqr", action="append", default=[], metavar="KEY=VALUE",
                        help="an IlqrSettings field for the planner, e.g. --ilqr mu_min=1 (repeatable; "
                             "line_search_steps takes a comma list)")
    parser.add_argument("--workers", type=int, default=1,
                        help="trials played at once (each with --threads iLQR threads); 1: one after another here")
    parser.add_argument("--backend", choices=("local", "ray"), default="local",
                        help="where the trials run: local (processes on this machine) or ray (a Ray runtime here, "
                             "or the cluster at --address); the trials' outcomes are the same")
    parser.add_argument("--address", metavar="ADDR", help="--backend ray: the cluster's address (auto, or HOST:PORT)")
    parser.add_argument("--feedback", choices=("open", "full", "tangential"), default=None,
                        help="how the swipes use the plan's gains (control.FEEDBACK_MODES; default: the robot's "
                             "RobotSettings.swipe_feedback, and full at --reality ideal)")
    from baxter2048.play import add_reality_arguments

    add_reality_arguments(parser)


class RobotSwipe:
    """One swipe as the robot makes it, in a world drawn at a reality level: the phone found, the
    plan made on the robot's model from its viewing pose (plus dq), executed in the world."""

    def __init__(self, scene, level: str, seed: int, threads: int, max_iterations: int, ilqr: dict, feedback=None):
        from baxter2048 import robot, sim
        from baxter2048.reality import Reality
        from baxter2048.robot.body import SWIPE_TASK
        from baxter2048.robot.referee import phone_errors

        self.world = sim.World(scene, reality=Reality.sample(level, seed))
        self.model = robot.RobotModel(scene=self.world.scene)
        settings = robot.RobotSettings(planner_threads=threads, max_iterations=max_iterations)
        self.body = robot.Body(self.world, self.model, settings)
        self.feedback = settings.swipe_feedback if feedback is None else feedback
        self.localizer = robot.Localizer(self.body, self.model, settings.localize)
        with self.world.robot_side():
            self.localizer.locate()
        with self.world.referee():
            self.localization = phone_errors(self.model.geometry.screen(self.model.board), self.world.screen_frame,
                                             self.model.nominal_screen)
        self._planner_options = {"threads": threads, "max_iterations": max_iterations, "ilqr": ilqr,
                                 "task": SWIPE_TASK}
        self.replace_controller()

    def replace_controller(self) -> None:
        """A planner made anew (after the phone was placed in the model: it plans on its own copy)."""
        from baxter2048 import control

        self.controller = control.SwipeController(self.model.world, **self._planner_options)

    def swipe(self, direction, dq=None):
        from baxter2048 import control

        with self.world.robot_side():
            q_view = self.localizer.viewing_q(self.model.board)
            self.body.move_to(q_view if dq is None else q_view + dq)
            q, qdot = self.body.joints()
            self.model.sync_arm(q, qdot, self.world.ctrl)
            plan = self.controller.plan(direction)
            result = control.execute(self.world, plan, feedback=self.feedback,
                                     intended_offset=self.body.intended_offset())
        return plan, result


# ------------------------------------------------------------------------------------------ scenes
def _quat_mul(a, b):
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])


def _rotvec_quat(v):
    angle = float(np.linalg.norm(v))
    if angle < 1e-15:
        return np.array([1.0, 0.0, 0.0, 0.0])
    axis = np.asarray(v) / angle
    return np.concatenate([[np.cos(angle / 2)], np.sin(angle / 2) * axis])


_PHONE = re.compile(r'<body name="phone" pos="([^"]+)" quat="([^"]+)"')


def perturbed_scene(scene_text: str, dpos, drot) -> str:
    """The scene with the phone body moved by dpos (m, world) and turned by the rotation vector drot."""
    m = _PHONE.search(scene_text)
    if m is None:
        raise ValueError('the scene has no <body name="phone" pos="..." quat="..."> to perturb')
    pos = np.array([float(v) for v in m.group(1).split()]) + np.asarray(dpos, dtype=float)
    quat = _quat_mul(_rotvec_quat(drot), np.array([float(v) for v in m.group(2).split()]))
    quat /= np.linalg.norm(quat)
    new = '<body name="phone" pos="{}" quat="{}"'.format(" ".join(f"{v:.9g}" for v in pos),
                                                        " ".join(f"{v:.12g}" for v in quat))
    return scene_text[:m.start()] + new + scene_text[m.end():]


# ------------------------------------------------------------------------------------------ running
def _summary(plan, result) -> dict:
    return {
        "iterations": int(plan.iterations),
        "accepted_iterations": int(plan.accepted_iterations),
        "status": plan.status,
        "solve_s": float(plan.solve_s),
        "cost": [float(c) for c in plan.cost],
        "tracking_rms_mm": float(result.tracking_rms_mm),
        "tracking_max_mm": float(result.tracking_max_mm),
        "tracking_plane_rms_mm": float(result.tracking_plane_rms_mm),
        "tracking_plane_max_mm": float(result.tracking_plane_max_mm),
        "peak_force_n": float(result.peak_force_n),
        "registered": result.gesture,
        "registered_intended": bool(result.registered_intended),
        "touches": len(result.touches),
        # How far each touch moved along the swipe's direction (screen px; 20 make a gesture).
        "touch_travel_px": [round(_travel_px(t, plan.direction), 2) for t in result.touches],
        "fallback_warnings": [w for w in plan.warnings if "kept iterate" in w or "re-planned" in w],
        "timings": {k: (list(map(float, v)) if isinstance(v, list) else float(v)) for k, v in plan.timings.items()},
    }


_DIRECTION_PX = ((0.0, -1.0), (1.0, 0.0), (0.0, 1.0), (-1.0, 0.0))  # up, right, down, left; y down


def _travel_px(touch, direction: int) -> float:
    """Screen px a touch moved along `direction` (a game action), down to up."""
    vx, vy = _DIRECTION_PX[int(direction)]
    return float((touch.x_up - touch.x_down) * vx + (touch.y_up - touch.y_down) * vy)


def split_harmless(world, result, direction: int, phases: int = 8, draws: int = 101) -> float | None:
    """Referee: the share of the panel's possible splits of this swipe's touch (its lift for one report
    in the touch's middle half by report count, TouchPanel.split_prob) that would still make exactly one
    gesture, the intended one: the swipe replayed through the panel's rules (its report rate and
    touch-down threshold, report phases spread over a period, no jitter). None: no touch of the swipe
    makes the intended gesture, or the panel reports every step and never splits."""
    from baxter2048.sim import gesture_of

    panel, cfg = world.core.touch_panel, world.touch_config()
    samples = np.asarray(world.touch_samples())
    t = np.asarray(result.time, dtype=np.float64)
    if not len(t) or panel.report_hz <= 0:
        return None
    at = {round(float(s[0]), 6): s[1:] for s in samples if t[0] - 1e-9 <= s[0] <= t[-1] + 1e-9}
    period, down = 1.0 / panel.report_hz, cfg.down_force * panel.down_force_scale
    scale = 1.0 / cfg.pixels_per_css_pixel

    def gesture(a, b) -> int:
        return gesture_of((b[0] - a[0]) * scale, (b[1] - a[1]) * scale, cfg.swipe_threshold_css)

    shares = []
    for phase in np.arange(phases) * period / phases:
        touches, now, nxt = [], None, t[0] + phase
        for ti in t:
            if ti < nxt - 1e-9:
                continue
            nxt += period
            x, y, f = at.get(round(float(ti), 6), (0.0, 0.0, 0.0))
            if now is None and f >= down:
                now = []
            if now is not None and f >= cfg.up_force:
                now.append((x, y))
            elif now is not None:
                touches.append(now)
                now = None
        main = [r for r in touches + ([now] if now else []) if len(r) >= 2 and gesture(r[0], r[-1]) == direction]
        if not main:
            return None
        r, n = main[0], len(main[0])
        ok = 0
        for u in np.linspace(0.0, 1.0, draws):
            k = int(np.clip(np.floor((0.25 + 0.5 * u) * n + 0.5), 1, n - 1))
            g = [gesture(r[0], r[k - 1]), gesture(r[k], r[n - 1])]
            ok += g.count(-1) == 1 and direction in g
        shares.append(ok / draws)
    return float(np.mean(shares))


def _classify(result) -> str:
    if result.registered_intended:
        return "correct"
    if any(t.gesture >= 0 for t in result.touches):
        return "wrong"
    return "none"


def run(args) -> int:
    import warnings

    from baxter2048 import control, sim

    warnings.simplefilter("ignore", RuntimeWarning)  # non-converged solves are counted, not printed
    directions = [control.direction_name(args.direction)] if args.direction else list(control.DIRECTIONS)
    if args.trials < 0:
        print("--trials must be >= 0", file=sys.stderr)
        return 2
    if args.address is not None and args.backend != "ray":
        print("--address is the Ray cluster's: add --backend ray", file=sys.stderr)
        return 2
    if args.workers < 1:
        print(f"--workers must be at least 1, got {args.workers}", file=sys.stderr)
        return 2
    if args.backend == "ray" and args.trials:  # a bad --address or no Ray: said now, not after the nominal swipes
        from baxter2048.evaluate import executor, ray_backend

        try:
            executor.check_backend("ray")
            ray_backend.connect(args.address)
        except (ValueError, RuntimeError) as exc:
            print(f"baxter2048 swipes: error: {exc}", file=sys.stderr)
            return 2
    scene = sim.scene_path(args.scene)
    report: dict = {"directions": {}, "scene": str(scene), "reality": args.reality, "feedback": args.feedback}
    if args.reality != "ideal":
        return _run_robot_swipes(args, directions, scene, report)

    # The four nominal swipes from the viewing pose (kept for the plot).
    nominal = {}
    for d in directions:
        world = sim.World(scene)
        world.set_qpos(sim.VIEWING_Q)
        ctl = control.SwipeController(world, threads=args.threads, max_iterations=args.max_iterations,
                                      ilqr=parse_ilqr(args.ilqr))
        try:
            plan, result = ctl.swipe(d, feedback=True if args.feedback is None else args.feedback)
        except control.UnreachableWaypoint as e:
            print(f"swipe {d}: {e}", file=sys.stderr)
            return 1
        nominal[d] = (plan, result)
        s = _summary(plan, result)
        report["directions"][d] = s
        print(f"{d:>5}: {s['iterations']} iterations ({s['status']}), solve {s['solve_s']:.2f} s, "
              f"cost {s['cost'][0]:.4g} -> {s['cost'][-1]:.4g}, registered {result.gesture} "
              f"({len(result.touches)} touch(es)), tracking {s['tracking_rms_mm']:.3f} mm RMS / "
              f"{s['tracking_max_mm']:.3f} mm max, peak force {s['peak_force_n']:.2f} N")

    # Randomized trials: each one's perturbation drawn here, in order, whichever worker plays it.
    rng = np.random.default_rng(args.seed)
    draws = [{"dq": rng.uniform(-0.02, 0.02, size=7).tolist(), "dpos": rng.uniform(-0.005, 0.005, size=3).tolist(),
              "drot": np.deg2rad(rng.uniform(-3.0, 3.0, size=3)).tolist()} for _ in range(args.trials)]
    details = _play_trials(args, functools.partial(_ideal_trials, str(scene), directions, args.threads,
                                                   args.max_iterations, list(args.ilqr), draws, args.feedback))
    counts, unsafe = _count(details)
    report.update(trials=int(args.trials), registered_correct=counts["correct"], registered_wrong=counts["wrong"],
                  not_registered=counts["none"], unsafe_force=unsafe, seed=int(args.seed))
    if details:
        ok = [e for e in details if "tracking_rms_mm" in e]
        report["trial_stats"] = {
            "solve_s_median": float(np.median([e["solve_s"] for e in ok])) if ok else None,
            "solve_s_max": float(np.max([e["solve_s"] for e in ok])) if ok else None,
            "tracking_rms_mm_max": float(np.max([e["tracking_rms_mm"] for e in ok])) if ok else None,
            "tracking_max_mm_max": float(np.max([e["tracking_max_mm"] for e in ok])) if ok else None,
            "peak_force_n_max": float(np.max([e["peak_force_n"] for e in ok])) if ok else None,
            "fallbacks": int(sum(any("kept iterate" in w for w in e["fallback_warnings"]) for e in ok)),
            "replans": int(sum(any("re-planned" in w for w in e["fallback_warnings"]) for e in ok)),
        }
        report["trial_details"] = details
        print(f"trials: {args.trials}, registered correctly {counts['correct']}, wrong {counts['wrong']}, "
              f"not registered {counts['none']}, unsafe force {unsafe}")
    return _finish(args, nominal, report, counts)


def _finish(args, nominal: dict, report: dict, counts: dict) -> int:
    """Writes the figure and the JSON; exit status 0 when every swipe registered its own direction."""
    if args.plot:
        plot_fig3(nominal, args.plot)
        print(f"wrote {args.plot}")
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(report, indent=2))
        print(f"wrote {args.json}")
    all_nominal = all(r.registered_intended for _, r in nominal.values())
    return 0 if all_nominal and counts["wrong"] == 0 and counts["none"] == 0 else 1


def _run_robot_swipes(args, directions, scene, report) -> int:
    """The swipes as the robot makes them in worlds drawn at args.reality (see the module doc)."""
    from baxter2048 import control

    reality_seed = args.seed if args.reality_seed is None else args.reality_seed
    ilqr = parse_ilqr(args.ilqr)
    nominal = {}
    rs = RobotSwipe(scene, args.reality, reality_seed, args.threads, args.max_iterations, ilqr, args.feedback)
    for d in directions:
        try:
            plan, result = rs.swipe(d)
        except control.UnreachableWaypoint as e:
            print(f"swipe {d}: {e}", file=sys.stderr)
            return 1
        nominal[d] = (plan, result)
        s = _summary(plan, result)
        s["localization"] = rs.localization
        report["directions"][d] = s
        print(f"{d:>5}: registered {result.gesture} ({len(result.touches)} touch(es)), peak force "
              f"{s['peak_force_n']:.2f} N, tracking {s['tracking_rms_mm']:.3f} mm RMS; phone found to "
              f"{rs.localization['position_error_mm']:.3f} mm, {rs.localization['height_error_mm']:.3f} mm height")
    rng = np.random.default_rng(args.seed)
    draws = [rng.uniform(-0.02, 0.02, size=7).tolist() for _ in range(args.trials)]
    details = _play_trials(args, functools.partial(_robot_trials, str(scene), directions, args.reality, reality_seed,
                                                   args.threads, args.max_iterations, list(args.ilqr), draws,
                                                   args.feedback))
    counts, unsafe = _count(details)
    report.update(trials=int(args.trials), registered_correct=counts["correct"], registered_wrong=counts["wrong"],
                  not_registered=counts["none"], unsafe_force=unsafe, seed=int(args.seed), reality_seed=reality_seed)
    if details:
        report["trial_details"] = details
        once = sum(1 for e in details if e.get("gestures") == [control.DIRECTIONS.index(e["direction"])])
        report["registered_exactly_once"] = once
        report["not_localized"] = [{"trial": e["trial"], "error": e["error"]} for e in details
                                   if e["outcome"] == "not_localized"]
        shares = [e["split_harmless"] for e in details if e.get("split_harmless") is not None]
        if shares:  # the panel's splits this run's swipes would survive (see split_harmless)
            report["split_harmless"] = {"mean": float(np.mean(shares)), "min": float(np.min(shares)),
                                        "swipes": len(shares), "all": sum(1 for v in shares if v == 1.0)}
        retried = [e["second_try"] for e in details if "second_try" in e]
        report["second_tries"] = {"tried": len(retried),
                                  "correct": sum(1 for r in retried if r["outcome"] == "correct"),
                                  "wrong": sum(1 for r in retried if r["outcome"] == "wrong"),
                                  "unsafe_force": sum(1 for r in retried if r["unsafe_force"])}
        print(f"trials: {args.trials}, registered correctly {counts['correct']} (exactly once {once}), wrong "
              f"{counts['wrong']}, not registered {counts['none']} (phone not localized in "
              f"{len(report['not_localized'])}), unsafe force {unsafe}; tried again: "
              f"{report['second_tries']['tried']}, registered correctly {report['second_tries']['correct']}")
    return _finish(args, nominal, report, counts)


# ------------------------------------------------------------------------------------------ trials
def _play_trials(args, factory) -> list[dict]:
    """Every trial's entry, in trial order, played through the executor (--backend, --workers; one
    worker on the local backend: here, one after another)."""
    if not args.trials:
        return []
    from tqdm import tqdm

    from baxter2048.evaluate import executor

    bar = tqdm(total=args.trials, desc="trials", unit="swipe")
    try:
        out = executor.run_games(factory, range(args.trials), workers=args.workers, backend=args.backend,
                                 address=args.address, progress=lambda n: bar.update(n - bar.n),
                                 **({"start_method": "spawn", "inline": True} if args.backend == "local" else {}))
    finally:
        bar.close()
    if out.missing:
        raise RuntimeError(f"swipe trials never came back from their workers: {out.missing}")
    return [out.results[i] for i in range(args.trials)]


def _count(details: list[dict]) -> tuple[dict, int]:
    counts = {"correct": 0, "wrong": 0, "none": 0}
    for e in details:
        counts["none" if e["outcome"] in ("unreachable", "not_localized") else e["outcome"]] += 1
    return counts, sum(int(e.get("unsafe_force", False)) for e in details)


def _ideal_trials(scene: str, directions: list[str], threads: int, max_iterations: int, ilqr_items: list[str],
                  draws: list[dict], feedback=None):
    """The executor's factory: play(i) -> trial i's entry, the phone moved and the arm started as draws[i]."""
    import warnings

    from baxter2048 import control, sim

    warnings.simplefilter("ignore", RuntimeWarning)
    ilqr = parse_ilqr(ilqr_items)
    scene_text = Path(scene).read_text()

    def play(i: int) -> dict:
        d = directions[i % len(directions)]
        dq, dpos, drot = (np.array(draws[i][k]) for k in ("dq", "dpos", "drot"))
        with tempfile.TemporaryDirectory(prefix="baxter2048-swipes-") as tmp:
            path = Path(tmp) / f"scene_{i}.xml"
            path.write_text(perturbed_scene(scene_text, dpos, drot))
            world = sim.World(path)
            world.set_qpos(sim.VIEWING_Q + dq)
            ctl = control.SwipeController(world, threads=threads, max_iterations=max_iterations, ilqr=ilqr)
            entry = {"trial": i, "direction": d, "dq": dq.tolist(), "phone_dpos_m": dpos.tolist(),
                     "phone_drot_deg": np.rad2deg(drot).tolist()}
            try:
                plan, result = ctl.swipe(d, feedback=True if feedback is None else feedback)
            except control.UnreachableWaypoint as e:
                entry.update(outcome="unreachable", error=str(e))
                return entry
        is_unsafe = result.unsafe_force or result.peak_force_n > 5.0
        entry.update(outcome=_classify(result), unsafe_force=bool(is_unsafe), **_summary(plan, result))
        entry.pop("timings", None)
        return entry

    return play


def _robot_trials(scene: str, directions: list[str], reality: str, reality_seed: int, threads: int,
                  max_iterations: int, ilqr_items: list[str], draws: list[list[float]], feedback=None):
    """The executor's factory: play(i) -> trial i's entry, the robot's swipe in the world drawn from
    reality_seed + 1 + i, its joints perturbed by draws[i]."""
    import warnings

    from baxter2048 import control
    from baxter2048.robot.settings import RobotFailure

    warnings.simplefilter("ignore", RuntimeWarning)
    ilqr = parse_ilqr(ilqr_items)

    def play(i: int) -> dict:
        d = directions[i % len(directions)]
        dq = np.array(draws[i])
        entry = {"trial": i, "direction": d, "dq": dq.tolist(), "reality_seed": reality_seed + 1 + i}
        try:
            rs = RobotSwipe(scene, reality, reality_seed + 1 + i, threads, max_iterations, ilqr, feedback)
        except RobotFailure as e:  # the phone of this world not found or not felt: a failed trial, named
            entry.update(outcome="not_localized", error=str(e))
            return entry
        entry["localization"] = rs.localization
        with rs.world.referee():
            before = rs.world.touch_events()
        try:
            plan, result = rs.swipe(d, dq)
        except control.UnreachableWaypoint as e:
            entry.update(outcome="unreachable", error=str(e))
            return entry
        with rs.world.referee():  # what the panel did to this swipe's touches (the report's, after the fact)
            after = rs.world.touch_events()
            entry["panel"] = {k: after[k] - before[k] for k in ("dropped", "split")}
            entry["split_harmless"] = split_harmless(rs.world, result, control.DIRECTIONS.index(d))
        is_unsafe = result.unsafe_force or result.peak_force_n > 5.0
        entry.update(outcome=_classify(result), unsafe_force=bool(is_unsafe),
                     gestures=[t.gesture for t in result.touches if t.gesture >= 0], **_summary(plan, result))
        entry.pop("timings", None)
        if entry["outcome"] == "none":
            entry["second_try"] = _second_try(rs, d, dq)
        return entry

    return play


def _second_try(rs: RobotSwipe, direction: str, dq: np.ndarray) -> dict:
    """A swipe nothing registered, tried again as the robot's game does when the board did not change:
    the glass felt again under the board (moved, and the plan made anew, when it lies off the estimate),
    then the swipe. Its outcome, gestures and peak force."""
    from baxter2048.robot.settings import RobotFailure

    try:
        with rs.world.robot_side():
            shift = rs.localizer.refeel()
    except RobotFailure as e:
        return {"outcome": "none", "error": str(e), "gestures": [], "peak_force_n": 0.0, "unsafe_force": False}
    if shift:
        rs.replace_controller()
    plan, result = rs.swipe(direction, dq)
    return {"outcome": _classify(result), "gestures": [t.gesture for t in result.touches if t.gesture >= 0],
            "glass_refelt_mm": 1e3 * shift, "peak_force_n": float(result.peak_force_n),
            "unsafe_force": bool(result.unsafe_force or result.peak_force_n > 5.0)}


# ------------------------------------------------------------------------------------------ Fig. 3
def _screen_coords(points, screen) -> np.ndarray:
    """World points -> (right, up, height above the glass) in mm, screen centre at the origin."""
    p = np.asarray(points, dtype=float).reshape(-1, 3) - screen.center
    axes = np.stack([screen.right, screen.up, screen.normal])
    return 1e3 * p @ axes.T


def plot_fig3(nominal: dict, path) -> None:
    """The paper's Fig. 3 for each direction: the expected polyline through the 5 waypoints, the
    optimized stylus path (the iLQR's nominal), the executed path and where it touched the glass."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(12, 10))
    for k, (d, (plan, result)) in enumerate(nominal.items()):
        ax = fig.add_subplot(2, 2, k + 1, projection="3d")
        screen = plan.screen
        poly = _screen_coords(plan.polyline, screen)
        opt = _screen_coords(plan.predicted_tip, screen)
        exe = _screen_coords(result.tip, screen)
        touch = _screen_coords(result.touch_points(), screen)
        start = np.argmax(np.asarray(plan.phases) >= 1)  # from the hover's approach on
        ax.plot(poly[:, 0], poly[:, 1], poly[:, 2], "k--o", lw=1.2, ms=4, label="expected polyline (5 waypoints)")
        ax.plot(opt[start:, 0], opt[start:, 1], opt[start:, 2], color="tab:blue", lw=1.5, label="optimized stylus path")
        t0 = start * 6
        ax.plot(exe[t0:, 0], exe[t0:, 1], exe[t0:, 2], color="tab:orange", lw=1.0, alpha=0.8, label="executed path")
        if len(touch):
            ax.scatter(touch[::6, 0], touch[::6, 1], touch[::6, 2], s=4, color="tab:red", label="touching the screen")
        ax.set_title(f"swipe {d}: registered {result.gesture}, peak {result.peak_force_n:.2f} N, "
                     f"RMS {result.tracking_rms_mm:.3f} mm")
        ax.set_xlim(-16, 16)  # equal scales in the glass' plane: the swipe is 24 mm long
        ax.set_ylim(-16 + poly[2, 1], 16 + poly[2, 1])
        ax.set_zlim(-1, 14)
        ax.set_xlabel("screen right (mm)")
        ax.set_ylabel("screen up (mm)")
        ax.set_zlabel("height (mm)")
        if k == 0:
            ax.legend(loc="upper left", fontsize=7)
    fig.suptitle("iLQR swipes (3 s, 250 knots): expected vs optimized vs executed stylus-tip paths")
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
