"""Throughput of the environment against the same physics and lidar work with no Python in the loop.

``warehouse-mj bench`` steps WarehouseNavBatch with a simple pursuit controller (so episodes
end and reset as in use) and reports env-steps per second; only ``step`` is timed, not the
controller. The reference takes the same compiled scene in the same state and runs it through
``mujoco.batch.Batch.rollout``: the substeps of many control periods in one C call, the lidar
computed every control period by its periodic rangefinders, the same contacts and sensors.
Ours over the reference is the share of the machine the environment leaves to the physics.

By default one WarehouseNavBatch steps every environment, its physics on all cores. With
``processes`` > 1, batches of several environments run as ``ParallelNavBatch`` over that many
worker processes (each a single-threaded WarehouseNavBatch), so that every core runs physics and
Python; on a 2-core machine that measured slower (ratio 0.752 against 0.774 for one process,
2026-12-13): the per-step Python is a fixed cost per batch, about 2 ms whether the batch holds
32 or 64 environments, so each worker still pays all of it. The reference runs on a
single-process batch of the same configuration, stepped into a representative state, on all
cores. The machines are shared and noisy, so environment and reference are timed in alternating
rounds (the reference's state is restored after each); the ratio is the median over rounds of
each round's pair, and the rates are the medians of their own rounds.
"""

from __future__ import annotations

import statistics
import time

import numpy as np

from warehouse_mj.env.batched import WarehouseNavBatch
from warehouse_mj.env.config import EnvConfig
from warehouse_mj.env.parallel import ParallelNavBatch
from warehouse_mj.interface import NavBatch, Observation
from warehouse_mj.robot import RobotSpec


def pursuit_actions(obs: Observation, robot: RobotSpec) -> np.ndarray:
    """Steer toward the route's subgoal, slowing for what the lidar sees ahead.

    A cheap stand-in for a policy (vectorized, a few microseconds), so that benchmark episodes
    end by success, collision or timeout at rates like a real controller's.
    """
    heading = obs["proprio"][:, 3].astype(np.float64)
    scan = obs["scan"][:, -1]
    beams = scan.shape[1]
    front = np.concatenate([scan[:, : beams // 12], scan[:, -beams // 12 :]], axis=1).min(axis=1)
    front_m = front * robot.lidar_range_max_m - 0.5 * robot.footprint_length_m
    w = np.clip(2.0 * heading, -2.0, 2.0)
    v = np.clip(0.8 * (front_m - 0.3), 0.0, 1.2) * (np.abs(heading) < 0.8)
    return np.stack([v, w], axis=1)


def time_env_steps(env: NavBatch, obs: Observation, steps: int, outcomes: dict[str, int]) -> tuple[float, Observation]:
    """Seconds spent in ``env.step`` over ``steps`` control steps from ``obs``, and the last observation."""
    elapsed = 0.0
    for _ in range(steps):
        actions = pursuit_actions(obs, env.robot)  # the controller's time is not the environment's
        start = time.perf_counter()
        obs, *_, info = env.step(actions)
        elapsed += time.perf_counter() - start
        for episode in info.get("episodes", ()):
            outcomes[episode["outcome"]] = outcomes.get(episode["outcome"], 0) + 1
    return elapsed, obs


def bench(config: EnvConfig, num_envs: int, steps: int, rounds: int, with_reference: bool, processes: int) -> dict:
    """Env-steps/s of one batch size (and of the reference), medians over alternating rounds."""
    parallel = processes > 1 and num_envs > 1
    env = ParallelNavBatch(config, num_envs, workers=processes) if parallel else WarehouseNavBatch(config, num_envs)
    reference_env = None
    try:
        obs = env.reset()
        outcomes: dict[str, int] = {}
        _, obs = time_env_steps(env, obs, 10, outcomes)
        if with_reference:
            reference_env = WarehouseNavBatch(config, num_envs) if parallel else env
            if parallel:
                time_env_steps(reference_env, reference_env.reset(), 10, {})
        ours, reference = [], []
        for _ in range(rounds):
            elapsed, obs = time_env_steps(env, obs, steps, outcomes)
            ours.append(num_envs * steps / elapsed)
            if reference_env is not None:
                reference.append(num_envs * steps / reference_env.time_physics_reference(steps))
        # each round's ratio pairs two timings taken back to back, so that a shared machine's
        # slow spells cancel out of it; the median over rounds is the reported ratio
        ratios = [a / b for a, b in zip(ours, reference, strict=True)] if reference else []
        return {
            "env_steps_per_s": statistics.median(ours),
            "reference_env_steps_per_s": statistics.median(reference) if reference else None,
            "ratio": statistics.median(ratios) if ratios else None,
            "ratio_per_round": [round(r, 3) for r in ratios],
            "processes": processes if parallel else 1,
            "outcomes": outcomes,
        }
    finally:
        env.close()
        if reference_env is not None and reference_env is not env:
            reference_env.close()


def scene_details(config: EnvConfig) -> dict:
    """Counts and sizes of the benchmarked scene, from a one-environment batch."""
    probe = WarehouseNavBatch(config, 1)
    details = probe.scene_summary()
    probe.close()
    return details


def run_bench(
    config: EnvConfig, env_counts: tuple[int, ...], steps: int, reference_envs: int, processes: int, rounds: int = 7
) -> dict:
    """The benchmark's JSON document (see ``warehouse-mj bench --help``)."""
    result: dict = {"env_steps_per_s": {}, "details": {}}
    for n in env_counts:
        with_reference = n == reference_envs
        # small batches run more steps so that every timing covers a similar amount of work
        measured = bench(
            config, n, max(10, steps * 16 // max(n, 16)), rounds if with_reference else 3, with_reference, processes
        )
        result["env_steps_per_s"][str(n)] = round(measured.pop("env_steps_per_s"), 1)
        reference = measured.pop("reference_env_steps_per_s")
        ratio = measured.pop("ratio")
        if with_reference:
            result["reference_env_steps_per_s"] = round(reference, 1)
            result["ratio"] = round(ratio, 3)
        else:
            measured.pop("ratio_per_round")
        result["details"][str(n)] = measured
    detail = scene_details(config)
    result["settings"] = {
        "density": config.density,
        "layout_preset": config.layout_preset,
        "randomization": config.randomization,
        "control_hz": config.control_hz,
        "substeps": detail["substeps"],
        "timestep_s": detail["timestep_s"],
        "beams": detail["beams"],
        "threads": config.threads,
        "processes": processes,
        "people": detail["people"],
        "agvs": detail["agvs"],
        "debris": detail["debris"],
        "geoms": detail["geoms"],
        "steps_per_round": steps,
        "rounds": rounds,
        "reference": "mujoco.batch.Batch.rollout of the same scene and state, lidar at 10 Hz, no Python inside",
        "reference_envs": reference_envs,
    }
    return result
