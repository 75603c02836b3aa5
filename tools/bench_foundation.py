"""Benchmark the foundation: layout generation + compile time, and the model's step rate.

Prints one JSON object. Timings are medians over repeats; compare numbers from one run only
(the machines are shared and noisy).

  python tools/bench_foundation.py [--repeats 15] [--steps 3000]
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import mujoco

from warehouse_mj.layout import PRESETS, generate_layout
from warehouse_mj.layout.mjcf import build_spec
from warehouse_mj.robot import DiffDrive, load_robot_spec


def _median_ms(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return 1000 * statistics.median(times)


def _steps_per_s(model: mujoco.MjModel, steps: int, repeats: int = 3) -> float:
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    data.ctrl[:] = DiffDrive(load_robot_spec()).wheel_speeds(0.8, 0.3)
    rates = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(steps):
            mujoco.mj_step(model, data)
        rates.append(steps / (time.perf_counter() - start))
    return statistics.median(rates)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=15)
    parser.add_argument("--steps", type=int, default=3000)
    args = parser.parse_args()
    robot = load_robot_spec()
    result: dict = {"generate_and_compile_ms": {}, "step_rate_per_s": {}}
    for name, params in PRESETS.items():
        result["generate_and_compile_ms"][name] = round(
            _median_ms(
                lambda p=params, n=name: build_spec(generate_layout(p, 7, robot, preset=n), robot).compile(),
                args.repeats,
            ),
            2,
        )
    layout = generate_layout(PRESETS["medium"], 7, robot, preset="medium")
    shipped = build_spec(layout, robot).compile()
    every_step_spec = build_spec(layout, robot)
    for sensor in every_step_spec.sensors:
        if sensor.type == mujoco.mjtSensor.mjSENS_RANGEFINDER:
            sensor.interval = [0.0, 0.0]
    every_step_model = every_step_spec.compile()
    no_lidar = build_spec(layout, robot).compile()
    no_lidar.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_SENSOR
    result["step_rate_per_s"] = {
        "medium_lidar_10hz": round(_steps_per_s(shipped, args.steps)),
        "medium_lidar_every_step": round(_steps_per_s(every_step_model, args.steps // 5)),
        "medium_no_sensors": round(_steps_per_s(no_lidar, args.steps)),
    }
    result["settings"] = {
        "timestep_s": shipped.opt.timestep,
        "geoms": shipped.ngeom,
        "lidar_beams": robot.lidar_beams,
        "lidar_rate_hz": robot.lidar_rate_hz,
        "threads": 1,
    }
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
