"""MuJoCo world throughput through the Python API (baxter2048.sim.World) and in C++ (the bench_sim
binary). Baselines measured in the same run: bare mj_step on the same model (for World::step's
per-step checks) and MuJoCo's bare render path (for World::render), both in the binary, and the
C++-internal step loop (for the Python per-call overhead of World.step). Physics: process CPU time,
best of 3; rendering: wall time (OSMesa rasterizes on the calling thread). hand_image() per reality
level: the ideal world's is the bare render; nominal and hard add the true camera's optics
(camera_optics.CameraModel) on top of it. An animated move: one frame of the app's slide, drawn."""

from __future__ import annotations

import json
import pathlib
import subprocess
import sys
import time

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent
TARGET_RENDER_FPS = 25.0  # frames/s at 320 x 240: a video camera's rate, so that rendering never paces the loop


def _per_s(fn, count: int, seconds: float, clock=time.process_time) -> float:
    """Operations per second of fn() (each doing `count` operations), best of 3 loops."""
    best = 0.0
    for _ in range(3):
        n, t0 = 0, clock()
        while True:
            fn()
            n += count
            dt = clock() - t0
            if dt >= seconds / 3:
                break
        best = max(best, n / dt)
    return best


def _cpp(seconds: float) -> dict | None:
    exe = ROOT / "build" / "benchmarks" / "bench_sim"
    if not exe.exists():
        return None
    out = subprocess.run([str(exe), str(seconds)], capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


def run_benchmark(quick: bool = False) -> dict:
    from baxter2048 import app, display, game, reality, sim

    seconds = 0.5 if quick else 1.5
    world = sim.World(game=game.Game(seed=0))
    world.set_qpos(sim.VIEWING_Q)
    res = {
        "python_step1_per_s": _per_s(lambda: world.step(1), 1, seconds),
        "python_step100_per_s": _per_s(lambda: world.step(100), 100, seconds),
    }
    res["python_step_call_overhead_us"] = 1e6 * (1 / res["python_step1_per_s"] - 1 / res["python_step100_per_s"])
    for cam, (w, h) in [("right_hand_camera", (320, 240)), ("right_hand_camera", (640, 400)),
                        ("overview", (320, 240))]:
        world.render(cam, w, h)
        res[f"python_render_{cam}_{w}x{h}_fps"] = _per_s(lambda c=cam, w=w, h=h: world.render(c, w, h), 1, seconds,
                                                         clock=time.perf_counter)
    for level in ("ideal", "nominal", "hard"):
        w = sim.World(game=game.Game(seed=0), reality=reality.Reality.sample(level, 0))
        w.set_qpos(sim.VIEWING_Q)
        w.hand_image()
        res[f"python_hand_image_{level}_fps"] = _per_s(w.hand_image, 1, seconds, clock=time.perf_counter)
    g = game.Game(seed=1)
    phone = app.PhoneApp(slide_ms=100, pop_ms=200)
    before, action = g.board, g.legal_actions()[0]
    g.step(action)
    frames = iter(range(10**9))

    def animated_frame():  # a new move each time, drawn 50 ms into its slide
        t = float(next(frames))
        phone.move(t, before, action, g.board, g.score, g.over)
        phone.draw(t + 0.05)

    res["app_slide_frame_per_s"] = _per_s(animated_frame, 1, seconds, clock=time.perf_counter)
    res["display_draw_per_s"] = _per_s(lambda: display.draw_game(g), 1, seconds, clock=time.perf_counter)

    def redraw_and_render():  # what a game move costs on screen: draw, upload, one hand-camera frame
        world.set_screen(display.draw_game(g))
        world.render("right_hand_camera", 320, 240)

    res["redraw_upload_render_per_s"] = _per_s(redraw_and_render, 1, seconds, clock=time.perf_counter)
    res["target_render_fps_320x240"] = TARGET_RENDER_FPS
    res["render_backend"] = world.render_backend
    res["cpp"] = _cpp(0.5 if quick else 1.0)
    return res


def format_result(r: dict) -> str:
    lines = []
    c = r.get("cpp")
    if c:
        raw = c["raw_mj_step_per_s"]
        lines.append(f"C++ World::step, free arm      {c['step_free_per_s']:>10,.0f} steps/s "
                     f"({c['step_free_per_s'] / raw:.2f}x bare mj_step {raw:,.0f}/s)")
        lines.append(f"C++ World::step, stylus pressed {c['step_contact_per_s']:>9,.0f} steps/s "
                     f"({c['step_contact_per_s'] * 0.002:.0f}x real time)")
        k = "render_right_hand_camera_320x240_fps"
        bare = c["raw_render_fps"]
        lines.append(f"C++ render hand camera 320x240 {c[k]:>8.1f} fps ({c[k] / TARGET_RENDER_FPS:.1f}x the 25 fps "
                     f"target; bare MuJoCo render {bare:.1f} fps, ratio {c[k] / bare:.2f})")
        others = ("render_right_hand_camera_640x400_fps", "render_overview_320x240_fps", "render_overview_640x480_fps")
        for key in others:
            lines.append(f"C++ {key[7:-4]:<30} {c[key]:>8.1f} fps")
    else:
        lines.append("(C++ bench_sim binary not built: run `make build`)")
    lines.append(f"Python World.step(1)            {r['python_step1_per_s']:>10,.0f} steps/s "
                 f"(call overhead {r['python_step_call_overhead_us']:.2f} us over step(100))")
    lines.append(f"Python World.step(100)          {r['python_step100_per_s']:>10,.0f} steps/s")
    for k, v in r.items():
        if k.startswith("python_render_"):
            lines.append(f"Python render {k[14:-4]:<28} {v:>8.1f} fps")
    for level in ("ideal", "nominal", "hard"):
        k = f"python_hand_image_{level}_fps"
        if k in r:
            lines.append(f"Python hand_image() 640x400 {level:<8} {r[k]:>8.1f} fps")
    if "app_slide_frame_per_s" in r:
        lines.append(f"app: one frame of a slide        {r['app_slide_frame_per_s']:>8.1f} /s")
    lines.append(f"display.draw_game               {r['display_draw_per_s']:>8.1f} /s")
    lines.append(f"redraw + upload + render        {r['redraw_upload_render_per_s']:>8.1f} /s")
    return "\n".join(lines)


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT / "python"))
    result = run_benchmark(quick="--quick" in sys.argv)
    print(format_result(result))
    if "--json" in sys.argv:
        pathlib.Path(sys.argv[sys.argv.index("--json") + 1]).write_text(json.dumps(result, indent=1))
