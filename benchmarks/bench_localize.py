"""Finding the phone: the robot's localization (robot.Localizer) over random phone poses, each a world
drawn at the `nominal` reality (phone +-4 cm, +-20 deg; the camera's focal length, principal point,
distortion and mount off what the robot believes; light, glare, noise), against the truth.

Per pose: the viewing pose (and the scan, if the board is not in it), one view's PnP, six calibration
views and the fit of the board with the camera's errors -- without the touch refinement (the glass'
height by touch; `touched` poses add it). Figures: the in-plane position and yaw error (median, 99th
percentile), the height error, and the time per localization: the image processing and fitting (the
robot's computing; its arm's moves and the camera's renders are the simulator's time, reported
apart), in wall and in the thread's CPU seconds (on a shared machine the wall time counts the other
jobs' turns). Baselines in the same run: one view's PnP alone (its errors and its time, the first step of
the same localization) and one hand-camera render.
"""

from __future__ import annotations

import sys
import time
import warnings

import numpy as np


def _errors(model, board_pose, truth) -> dict:
    from baxter2048.robot.referee import phone_errors

    return phone_errors(model.geometry.screen(board_pose), truth, model.nominal_screen)


def run_benchmark(quick: bool = False, poses: int | None = None, touched: int | None = None, seed: int = 0,
                  level: str = "nominal") -> dict:
    from baxter2048 import robot, sim
    from baxter2048.reality import Reality

    warnings.simplefilter("ignore", RuntimeWarning)
    poses = poses or (20 if quick else 200)
    touched = (2 if quick else 10) if touched is None else touched
    rows, failures = [], []
    render_s = []
    for i in range(poses):
        reality = Reality.sample(level, seed + i)
        world = sim.World(reality=reality)
        model = robot.RobotModel(scene=world.scene)
        settings = robot.RobotSettings()
        settings.localize.feel_glass = i < touched
        body = robot.Body(world, model, settings)
        localizer = robot.Localizer(body, model, settings.localize)
        t0 = time.perf_counter()
        with world.robot_side():
            try:
                est = localizer.locate()
            except robot.RobotFailure as exc:
                failures.append({"seed": seed + i, "failure": str(exc)})
                continue
            t_render = time.perf_counter()
            body.capture()
            render_s.append(time.perf_counter() - t_render)
        wall = time.perf_counter() - t0
        # One view's PnP, timed alone: the first step of the localization, from its viewing pose.
        with world.robot_side():
            q, extraction = localizer.look()
            t1 = time.perf_counter()
            localizer.single_view(q, extraction.corners)
            pnp_s = time.perf_counter() - t1
        with world.referee():
            truth = world.screen_frame
        rows.append({"seed": seed + i, "touched": bool(settings.localize.feel_glass), "scan_poses": est.scan_poses,
                     "views": est.views, "compute_s": est.compute_s,
                     "compute_cpu_s": est.compute_cpu_s, "wall_s": wall, "pnp_s": pnp_s,
                     "fit": _errors(model, est.board_pose, truth),
                     "single_view": _errors(model, est.single_view_pose, truth)})

    def stat(values) -> dict:
        v = np.asarray(values, dtype=np.float64)
        return {"median": float(np.median(v)), "p99": float(np.percentile(v, 99)), "max": float(v.max())} if len(v) \
            else None

    vision = [r for r in rows if not r["touched"]] or rows
    touch = [r for r in rows if r["touched"]]
    return {
        "level": level, "poses": poses, "found": len(rows), "failures": failures, "seed": seed,
        "position_error_mm": stat([r["fit"]["position_error_mm"] for r in rows]),
        "yaw_error_deg": stat([r["fit"]["yaw_error_deg"] for r in rows]),
        "height_error_mm_by_vision": stat([r["fit"]["height_error_mm"] for r in vision]),
        "height_error_mm_with_touch": stat([r["fit"]["height_error_mm"] for r in touch]),
        "true_offset_mm": stat([r["fit"]["true_offset_mm"] for r in rows]),
        "scanned": sum(r["scan_poses"] > 0 for r in rows),
        "compute_ms_per_localization": stat([1e3 * r["compute_s"] for r in vision]),
        "compute_cpu_ms_per_localization": stat([1e3 * r["compute_cpu_s"] for r in vision]),
        "wall_s_per_localization": stat([r["wall_s"] for r in vision]),
        "baseline": {
            "single_view_position_error_mm": stat([r["single_view"]["position_error_mm"] for r in rows]),
            "single_view_yaw_error_deg": stat([r["single_view"]["yaw_error_deg"] for r in rows]),
            "single_view_height_error_mm": stat([r["single_view"]["height_error_mm"] for r in rows]),
            "single_view_pnp_ms": stat([1e3 * r["pnp_s"] for r in rows]),
            "render_ms": stat([1e3 * s for s in render_s]),
        },
        "per_pose": rows,
    }


def format_result(r: dict) -> str:
    b = r["baseline"]

    def ms(s):
        return f"median {s['median']:.3f}, p99 {s['p99']:.3f}" if s else "-"

    lines = [
        f"{r['found']} of {r['poses']} phone poses found at {r['level']} ({r['scanned']} by the scan), "
        f"true offset up to {r['true_offset_mm']['max']:.1f} mm",
        f"position error mm  {ms(r['position_error_mm'])}   (one view's PnP: {ms(b['single_view_position_error_mm'])})",
        f"yaw error deg      {ms(r['yaw_error_deg'])}   (one view's PnP: {ms(b['single_view_yaw_error_deg'])})",
        f"height error mm    by vision {ms(r['height_error_mm_by_vision'])}; with touch "
        f"{ms(r['height_error_mm_with_touch'])}   (one view's PnP: {ms(b['single_view_height_error_mm'])})",
        f"computing per localization ms {ms(r['compute_ms_per_localization'])}, in this thread's CPU "
        f"{ms(r['compute_cpu_ms_per_localization'])}   (one view's PnP "
        f"{ms(b['single_view_pnp_ms'])}; one hand-camera render {ms(b['render_ms'])})",
        f"wall s per localization (with the arm's moves and renders) {ms(r['wall_s_per_localization'])}",
    ]
    for f in r["failures"]:
        lines.append(f"failed: seed {f['seed']}: {f['failure']}")
    return "\n".join(lines)


if __name__ == "__main__":
    res = run_benchmark(quick="--quick" in sys.argv)
    print(format_result(res))
