"""Timings of the physiology stages: 3CC-r fatigue step, strength Γ_max, OpenSim elbow backend.

Prints a markdown list (bench/run collects it into bench/RESULTS.md). Not a test.
Run: .venv/bin/python bench/bench_physiology.py
"""
import math
import statistics
import time

import numpy as np

from fatigue_dhm_ros.core.model import fatigue, strength


def per_call_us(fn, n, repeats=5):
    """Median over ``repeats`` of the mean time per call of ``fn`` over ``n`` calls, µs."""
    fn()
    samples = []
    for _ in range(repeats):
        t = time.perf_counter()
        for _ in range(n):
            fn()
        samples.append((time.perf_counter() - t) / n * 1e6)
    return statistics.median(samples)


def main():
    rng = np.random.default_rng(0)
    print("- control period budget: 10 ms (dt = 0.01 s)")
    model = fatigue.FatigueModel.from_params({}, dt=0.01)
    tl = rng.uniform(0, 1, (36, 2))
    print(f"- FatigueModel.step, 36 × 2 units: {per_call_us(lambda: model.step(tl), 2000):.1f} µs")
    gmax = rng.uniform(10, 200, (36, 2))
    tau = rng.uniform(-100, 100, 36)
    print(f"- fatigue.target_load: {per_call_us(lambda: fatigue.target_load(tau, gmax), 5000):.1f} µs")
    unit = fatigue.ThreeCompartment(1, 0.0182, 0.00168, 15.0, 0.01)
    print(f"- ThreeCompartment.step, 1 unit: {per_call_us(lambda: unit.step(0.7), 5000):.1f} µs")
    t = time.perf_counter()
    et = fatigue.simulated_endurance_time(0.0182, 0.00168, 0.7, dt=0.01)
    print(f"- simulated endurance, shoulder 70 %: {et:.2f} s (closed form "
          f"{fatigue.endurance_time(0.0182, 0.00168, 0.7):.2f} s) in {(time.perf_counter() - t) * 1e3:.0f} ms")

    sm = strength.StrengthModel.from_params({}, 84.6, 1.755, "male")
    q = rng.uniform(-1, 1, 36)
    qd = rng.uniform(-2, 2, 36)
    print(f"- StrengthModel.max_torque (analytic): {per_call_us(lambda: sm.max_torque(q, qd), 2000):.1f} µs")
    try:
        import opensim  # noqa: F401
    except ImportError:
        print("- OpenSim backend: opensim not installed, skipped")
        return
    t = time.perf_counter()
    so = strength.StrengthModel.from_params({"strength.backend": "opensim"}, 84.6, 1.755, "male")
    print(f"- OpenSim arm26 build + initSystem: {(time.perf_counter() - t) * 1e3:.0f} ms")
    angles = iter(np.linspace(0.05, 2.2, 100000))
    elbow = so.opensim
    print(f"- OpenSimElbow.compute (uncached, one posture): "
          f"{per_call_us(lambda: elbow.compute(next(angles)), 50, repeats=3) / 1e3:.2f} ms")
    qe = q.copy()
    print(f"- StrengthModel.max_torque (opensim backend, cached posture): "
          f"{per_call_us(lambda: so.max_torque(qe, qd), 2000):.1f} µs")
    cells = len(np.arange(0, math.radians(130), so.config.opensim_resolution))
    print(f"- cache grid {math.degrees(so.config.opensim_resolution):.0f}°: ≤ {cells + 1} cells per shoulder angle")


if __name__ == "__main__":
    main()
