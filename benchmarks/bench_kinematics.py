"""Kinematics latency through the Python API (baxter2048.kinematics.Arm) and in C++ (the
bench_kinematics binary), with KDL's own solvers on the same chain as the in-run baseline.
Per-call figures: CPU time of this process over loops of calls (best of 3) for FK and the Jacobian,
per-call wall time (median) for IK. Python call overhead = Python per-call time - C++ per-call time
of the same operation (Arm::fk with its checks, measured by the binary in this run)."""

from __future__ import annotations

import json
import pathlib
import subprocess
import sys
import time

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
READY = np.array([0.0, -0.6, 0.0, 1.2, 0.0, 1.0, 0.0])


def _us_per_call(fn, seconds: float) -> float:
    """CPU microseconds per fn() call: best of 3 loops, each at least seconds/3 long."""
    best, n = float("inf"), 256
    reps = 0
    while reps < 3:
        t0 = time.process_time()
        for _ in range(n):
            fn()
        dt = time.process_time() - t0
        if dt < seconds / 3:
            n *= 2
            continue
        best = min(best, 1e6 * dt / n)
        reps += 1
    return best


def _phone_targets(n: int, seed: int) -> list[np.ndarray]:
    """Stylus-down poses over the phone, as tests/python/test_kinematics.py draws them: x 0.6-0.8 m,
    y -0.45..-0.2 m, z -0.2..0 in base, any yaw, tilt up to 0.15 rad about a random horizontal axis."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        d, tilt, yaw = rng.uniform(0, 2 * np.pi), rng.uniform(0, 0.15), rng.uniform(-np.pi, np.pi)
        k = np.array([np.cos(d), np.sin(d), 0.0])
        K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
        tilt_R = np.eye(3) + np.sin(tilt) * K + (1 - np.cos(tilt)) * K @ K
        c, s = np.cos(yaw), np.sin(yaw)
        down = np.array([[c, s, 0], [s, -c, 0], [0, 0, -1]])  # Rz(yaw) Rx(pi)
        T = np.eye(4)
        T[:3, :3] = tilt_R @ down
        T[:3, 3] = [rng.uniform(0.6, 0.8), rng.uniform(-0.45, -0.2), rng.uniform(-0.2, 0.0)]
        out.append(T)
    return out


def _median_us(calls) -> tuple[float, float]:
    times = []
    ok = 0
    for call in calls:
        t0 = time.perf_counter()
        ok += bool(call())
        times.append(1e6 * (time.perf_counter() - t0))
    return float(np.median(times)), ok / len(times)


def run_benchmark(quick: bool = False) -> dict:
    from baxter2048.kinematics import Arm, KdlReference

    seconds = 0.3 if quick else 1.0
    n_ik = 300 if quick else 1000
    binary = HERE.parent / "build" / "benchmarks" / "bench_kinematics"
    if not binary.exists():
        raise FileNotFoundError(f"{binary} not found: build the project first (make build)")
    cpp = json.loads(subprocess.run([str(binary), str(seconds / 2), str(n_ik)], check=True,
                                    capture_output=True, text=True).stdout)

    arm = Arm()
    stylus = Arm(tip="stylus_tip")
    kdl = KdlReference(arm)
    q = np.array([0.3, -0.5, 0.2, 1.0, -0.1, 0.8, 0.4])
    py = {
        "py_fk_us": _us_per_call(lambda: arm.fk(q), seconds),
        "py_fk_frame_us": _us_per_call(lambda: arm.fk_frame(q, "stylus_tip"), seconds),
        "py_jacobian_us": _us_per_call(lambda: arm.jacobian(q), seconds),
        "py_kdl_fk_us": _us_per_call(lambda: kdl.fk(q), seconds),
        "py_kdl_jacobian_us": _us_per_call(lambda: kdl.jacobian(q), seconds),
    }
    qs = np.random.default_rng(0).uniform(arm.lower, arm.upper, size=(10000, 7))
    t0 = time.process_time()
    arm.fk_batch(qs)
    py["py_fk_batch_us_per_pose"] = 1e6 * (time.process_time() - t0) / len(qs)

    targets = _phone_targets(n_ik, seed=1)
    kdl_stylus = KdlReference(stylus, 1e-4)

    def ours(T):
        return lambda: stylus.solve_ik(T, READY, position_tolerance=1e-4, rotation_tolerance=1e-3).converged

    def theirs(T):
        def call():
            qk, _ = kdl_stylus.ik_lma(T, READY)
            Tk = stylus.fk(qk)
            return np.linalg.norm(Tk[:3, 3] - T[:3, 3]) <= 1e-4
        return call

    py["py_ik_phone_median_us"], py["py_ik_phone_success"] = _median_us([ours(T) for T in targets])
    py["py_kdl_lma_phone_median_us"], py["py_kdl_lma_phone_success"] = _median_us(
        [theirs(T) for T in targets])
    py["py_fk_overhead_us"] = py["py_fk_us"] - cpp["fk_checked_us"]
    py["py_fk_speedup_vs_kdl"] = py["py_kdl_fk_us"] / py["py_fk_us"]
    py["py_jacobian_speedup_vs_kdl"] = py["py_kdl_jacobian_us"] / py["py_jacobian_us"]
    py["py_ik_speedup_vs_kdl_lma"] = py["py_kdl_lma_phone_median_us"] / py["py_ik_phone_median_us"]
    return {**{f"cpp_{k}": v for k, v in cpp.items() if k != "checksum"}, **py}


def format_result(r: dict) -> str:
    return "\n".join([
        "C++ (per call)                      ours        KDL      ratio",
        f"  FK right_hand                 {r['cpp_fk_us']:8.3f} us {r['cpp_kdl_fk_us']:7.3f} us"
        f" {r['cpp_fk_speedup_vs_kdl']:7.1f}x   (target <= 0.4 us)",
        f"  Jacobian 6x7                  {r['cpp_jacobian_us']:8.3f} us {r['cpp_kdl_jacobian_us']:7.3f} us"
        f" {r['cpp_jacobian_speedup_vs_kdl']:7.1f}x",
        f"  IK phone, 0.1 mm/1 mrad, med  {r['cpp_ik_phone_median_us']:8.2f} us"
        f" {r['cpp_kdl_lma_phone_median_us']:7.2f} us {r['cpp_ik_speedup_vs_kdl_lma']:7.1f}x   (target <= 50 us)",
        f"    p90 {r['cpp_ik_phone_p90_us']:.2f} us, solved {100 * r['cpp_ik_phone_success']:.2f} %"
        f" (KDL LMA solved {100 * r['cpp_kdl_lma_phone_success']:.2f} %,"
        f" {100 * r['cpp_kdl_lma_phone_within_limits']:.1f} % within limits)",
        f"  IK phone, 10 um/0.1 mrad, med {r['cpp_ik_phone_tight_median_us']:8.2f} us"
        f" (solved {100 * r['cpp_ik_phone_tight_success']:.2f} %)",
        f"  IK random pose + random start {r['cpp_ik_random_start_median_us']:8.2f} us median,"
        f" p90 {r['cpp_ik_random_start_p90_us']:.1f} us (solved {100 * r['cpp_ik_random_start_success']:.2f} %)",
        "Python (per call)",
        f"  Arm.fk                        {r['py_fk_us']:8.3f} us {r['py_kdl_fk_us']:7.3f} us"
        f" {r['py_fk_speedup_vs_kdl']:7.1f}x   overhead vs C++ {r['py_fk_overhead_us']:.2f} us (target <= 2)",
        f"  Arm.fk_frame(stylus_tip)      {r['py_fk_frame_us']:8.3f} us",
        f"  Arm.jacobian                  {r['py_jacobian_us']:8.3f} us {r['py_kdl_jacobian_us']:7.3f} us"
        f" {r['py_jacobian_speedup_vs_kdl']:7.1f}x",
        f"  Arm.fk_batch, per pose        {r['py_fk_batch_us_per_pose']:8.3f} us",
        f"  Arm.solve_ik phone, median    {r['py_ik_phone_median_us']:8.2f} us"
        f" {r['py_kdl_lma_phone_median_us']:7.2f} us {r['py_ik_speedup_vs_kdl_lma']:7.1f}x"
        f"   (solved {100 * r['py_ik_phone_success']:.1f} % vs {100 * r['py_kdl_lma_phone_success']:.1f} %)",
    ])


if __name__ == "__main__":
    res = run_benchmark(quick="--quick" in sys.argv)
    print(format_result(res))
    print(json.dumps(res))
