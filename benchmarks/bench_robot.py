"""Robot throughput: moves per wall-second of the end-to-end loop at its default settings (the phone
found and the four swipe plans made beforehand, as in any game after its first moves), against the
floor measured in the same run: the same simulated time per move in plain physics steps plus one
hand-camera render a move. Also where the loop's time goes, and what finding the phone took."""

from __future__ import annotations

import sys
import time

import numpy as np


def floor_seconds(moves: int, steps: int, make_world=None) -> tuple[float, float]:
    """(wall, CPU) seconds of the floor: `moves` times `steps` plain physics steps and one hand-camera
    render. Its world renders once before the clock starts, as the robot's did before its game
    (prepare): making the GL context and uploading the textures (~0.3 s here) is no render a move."""
    from baxter2048 import sim

    w = (make_world or sim.World)()
    w.set_qpos(sim.VIEWING_Q)
    w.hand_image()
    t0, c0 = time.perf_counter(), time.process_time()
    for _ in range(moves):
        w.step(steps, ctrl=sim.VIEWING_Q)
        w.hand_image()
    return time.perf_counter() - t0, time.process_time() - c0


def run_benchmark(quick: bool = False, moves: int | None = None, seed: int = 3) -> dict:
    import torch
    from baxter2048 import policy, robot, sim

    torch.set_num_threads(1)  # as `evaluate --robot` runs its games: the reader's 16-tile batch on one thread
    moves = moves or (15 if quick else 40)
    player = robot.RobotPlayer(policy.Expectimax(), seed=seed + 100, agent_name="expectimax")
    t0 = time.perf_counter()
    player.prepare(plan_swipes=True)
    prepare_s = time.perf_counter() - t0
    split_before = dict(player.report.time_split_s)
    t0, c0 = time.perf_counter(), time.process_time()
    rep = player.play(max_moves=moves, progress=False)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    if rep.failure:
        raise RuntimeError(f"benchmark game failed: {rep.failure}")
    sim_per_move = rep.sim_s / rep.moves_applied  # the game's simulated time, from play() on

    floor, floor_cpu = floor_seconds(rep.moves_applied, int(round(sim_per_move / sim.TIMESTEP)))
    split = {k: (v - split_before.get(k, 0.0)) / rep.moves_applied for k, v in rep.time_split_s.items()}
    loc = rep.localizations[0]
    return {
        "screen_upload": player.body.world.core.screen_upload,  # the texture's changed rectangles, or all of it
        "robot_moves_per_s": rep.moves_applied / wall,
        "robot_s_per_move": sim_per_move,  # what a real arm would spend: simulated robot seconds
        "wall_s_per_move": wall / rep.moves_applied,
        "floor_moves_per_s": rep.moves_applied / floor,
        "ratio_to_floor": floor / wall,
        # The same in CPU seconds of the process (on a shared machine the wall figures carry the load).
        "robot_moves_per_cpu_s": rep.moves_applied / cpu,
        "floor_moves_per_cpu_s": rep.moves_applied / floor_cpu,
        "ratio_to_floor_cpu": floor_cpu / cpu,
        "cpu_ms_per_move": {"robot": 1000 * cpu / rep.moves_applied, "floor": 1000 * floor_cpu / rep.moves_applied},
        "sim_s_per_move": sim_per_move,
        "real_time_factor": rep.sim_s / wall,
        "moves": rep.moves_applied,
        "seconds_per_move_by_stage": split,
        "misreads_applied": rep.misreads_applied,
        "prepare_s": prepare_s,
        "localization": {"wall_s": loc["wall_s"], "sim_s": loc["sim_s"], "compute_s": loc["compute_s"],
                         "views": loc["views"], "touches": loc["touches"]},
    }


def format_result(r: dict) -> str:
    loc = r["localization"]
    lines = [
        f"robot s per move (simulated) {r['robot_s_per_move']:6.3f}   (target <= 1.0)   real-time factor "
        f"{r['real_time_factor']:.1f}x",
        f"robot moves/s (wall)         {r['robot_moves_per_s']:6.2f}   (target >= 30)",
        f"floor moves/s (physics+render) {r['floor_moves_per_s']:6.2f}   robot/floor {r['ratio_to_floor']:.2f} "
        "(target >= 0.85)",
        f"per CPU second: robot {r['robot_moves_per_cpu_s']:6.2f} moves, floor {r['floor_moves_per_cpu_s']:6.2f}, "
        f"robot/floor {r['ratio_to_floor_cpu']:.2f} ({r['cpu_ms_per_move']['robot']:.1f} / "
        f"{r['cpu_ms_per_move']['floor']:.1f} CPU ms a move; screen texture upload: {r['screen_upload']})",
        "ms per move by stage: " + ", ".join(f"{k} {1000 * v:.1f}" for k, v in r["seconds_per_move_by_stage"].items()),
        f"before the game: finding the phone {loc['wall_s']:.2f} s wall ({loc['sim_s']:.1f} s simulated, "
        f"{loc['views']} views, {loc['touches']} touches, {1000 * loc['compute_s']:.0f} ms of image processing and "
        f"fitting), planning the four swipes: {r['prepare_s'] - loc['wall_s']:.2f} s",
    ]
    return "\n".join(lines)


if __name__ == "__main__":
    res = run_benchmark(quick="--quick" in sys.argv)
    print(format_result(res))
    print(np.round(list(res["seconds_per_move_by_stage"].values()), 4))
