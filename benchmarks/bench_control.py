"""iLQR swipe benchmarks (cpp/control): FD linearization per knot (chained / reused mjd_transitionFD
against a hand-written finite difference of the whole knot, measured in the same run), the 250-knot
linearization on 1 and 2 threads, time per iteration, a cold solve and warm re-solves with 1 and 2
threads -- from the C++ binary build/benchmarks/bench_control -- and the same cold solve through the
Python API (baxter2048.control). Linearization: thread CPU time; solves: wall time."""

from __future__ import annotations

import json
import os
import pathlib
import subprocess
import sys
import time

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent
TARGETS = {"ms_per_iteration_2t": 30.0, "cold_solve_s": 0.5, "warm_resolve_s": 0.1}


def _cpp(repeats: int) -> dict | None:
    exe = ROOT / "build" / "benchmarks" / "bench_control"
    if not exe.exists():
        return None
    out = subprocess.run([str(exe), str(repeats)], capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


def run_benchmark(quick: bool = False) -> dict:
    from baxter2048 import control, sim

    res: dict = {"load_average": os.getloadavg()[0], "cpu_count": os.cpu_count()}
    cpp = _cpp(1 if quick else 2)
    if cpp is not None:
        res["cpp"] = cpp
    world = sim.World()
    world.set_qpos(sim.VIEWING_Q)
    ctl = control.SwipeController(world)
    t0 = time.perf_counter()
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        plan = ctl.plan("left")
        res["python_cold_solve_s"] = time.perf_counter() - t0
        res["python_cold_iterations"] = plan.iterations
        t0 = time.perf_counter()
        again = ctl.replan(plan)
        res["python_warm_resolve_s"] = time.perf_counter() - t0
        res["python_warm_iterations"] = again.iterations
    res["targets"] = TARGETS
    return res


def format_result(res: dict) -> str:
    lines = [f"load average {res['load_average']:.1f} on {res['cpu_count']} CPUs"]
    c = res.get("cpp")
    if c:
        for mode in ("transition_fd_chain6", "transition_fd_reuse1", "transition_fd_central6", "generic_forward",
                     "generic_central"):
            lines.append(f"linearize one knot, {mode:<24} {c['linearize_us_per_knot_' + mode]:8.0f} us")
        lines.append(f"reuse1 vs hand-written forward FD: {c['speedup_reuse1_vs_generic_forward']:.1f}x; "
                     f"chain6: {c['speedup_chain6_vs_generic_forward']:.1f}x")
        for t in (1, 2):
            reuse, chain = (c[f"linearize_250_ms_{t}t_transition_fd_{m}"] for m in ("reuse1", "chain6"))
            lines.append(f"250-knot linearization, {t} thread(s): reuse1 {reuse:.0f} ms, chain6 {chain:.0f} ms")
        for t in (1, 2):
            s, it, ms = (c[f"cold_{t}t_{k}"] for k in ("s", "iterations", "ms_per_iteration"))
            lines.append(f"cold solve, {t} thread(s): {s:.2f} s, {it:.0f} iterations, {ms:.0f} ms/iteration "
                         f"(target {TARGETS['ms_per_iteration_2t']:.0f} ms with 2 threads)")
        lines.append(f"250-knot rollout: {c['rollout_250_ms_gated']:.1f} ms with the contact gate, "
                     f"{c['rollout_250_ms_ungated']:.1f} ms without ({c['rollout_speedup_gated']:.2f}x; "
                     f"{100 * c['rollout_gated_step_fraction']:.0f} % of steps skip collision detection)")
        for name, what in (("all4", "planner"), ("all4_no_gate_no_skip", "no gate/skip"), ("all4_plain", "plain iLQR")):
            lines.append(
                f"four swipes, {what:<12}: {c[name + '_ms_per_iteration']:5.1f} ms/iteration (linearize "
                f"{c[name + '_ms_per_iteration_linearize']:.1f}, "
                f"backward {c[name + '_ms_per_iteration_backward']:.1f}, "
                f"line search {c[name + '_ms_per_iteration_forward']:.1f}), {c[name + '_iterations_mean']:.1f} "
                f"iterations, solve mean {c[name + '_mean_s']:.3f} s max {c[name + '_max_s']:.3f} s, "
                f"{c[name + '_intended']:.0f}/4 registered")
        lines.append(f"ms/iteration vs no gate/skip: {c['all4_iteration_speedup_vs_no_gate_no_skip']:.2f}x; "
                     f"solve time vs the plain iLQR: {c['all4_speedup_vs_plain']:.2f}x")
        for name, what in (("warm_same_state", "same state"), ("warm_perturbed_state", "arm moved 0.005 rad")):
            lines.append(f"warm re-solve, {what}: {c[name + '_s']:.2f} s ({c[name + '_iterations']:.0f} it) "
                         f"(target {TARGETS['warm_resolve_s']} s)")
    lines.append(f"python: cold solve {res['python_cold_solve_s']:.2f} s ({res['python_cold_iterations']} it), "
                 f"warm re-solve {res['python_warm_resolve_s']:.2f} s ({res['python_warm_iterations']} it)")
    return "\n".join(lines)


if __name__ == "__main__":
    r = run_benchmark(quick="--quick" in sys.argv)
    print(format_result(r))
    if "--json" in sys.argv:
        pathlib.Path(sys.argv[sys.argv.index("--json") + 1]).write_text(json.dumps(r, indent=1))
