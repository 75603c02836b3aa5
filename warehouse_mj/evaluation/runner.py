"""Run a policy over a seeded episode set in parallel worker processes, one JSONL line per episode.

Work is cut into tasks of up to TASK_EPISODES episodes that share a layout and a density; each
worker process builds one batched environment per task (one MuJoCo thread, since the workers
already fill the cores), runs its episodes in the batch's slots, feeding a slot its next
episode as soon as one ends, and returns the records. The parent appends every record to
``episodes.jsonl`` as it arrives (flushed and fsynced), so an interrupted run keeps every
finished episode and ``resume`` skips them.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import multiprocessing as mp
import os
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from warehouse_mj import assets
from warehouse_mj.densities import DEFAULT_PEOPLE_BEHAVIOUR
from warehouse_mj.env.batched import WarehouseNavBatch
from warehouse_mj.env.config import EnvConfig
from warehouse_mj.errors import UserError
from warehouse_mj.evaluation.episode_set import EPISODE_SET_VERSION, EvalEpisode, episode_config, episode_set
from warehouse_mj.evaluation.metrics import heading_oscillations
from warehouse_mj.evaluation.visibility import LineOfSight, collision_visibility
from warehouse_mj.interface import NavBatch, NavState, ObstacleTruth
from warehouse_mj.policies import Policy, policy_display_name, split_field

EPISODES_FILE = "episodes.jsonl"
TASK_EPISODES = 50
_DECIMALS = 3


@dataclass(frozen=True)
class EvalSpec:
    """What one evaluation run is: the policy, the episode sets and the environment around them."""

    policy: str  # "dwa", a .pt checkpoint or an .onnx file
    episodes: int
    densities: tuple[str, ...]
    randomization: str
    seed: int
    layout_preset: str = "medium"
    envs_per_worker: int = 16
    near_miss: str = "default"  # near-miss operator preset or YAML path: the event threshold of the counts
    people: str = DEFAULT_PEOPLE_BEHAVIOUR  # how people react to the robot: mixed, oblivious or attentive

    @property
    def policy_name(self) -> str:
        """Short name for tables: ``policies.policy_display_name`` of the policy argument."""
        return policy_display_name(self.policy)

    @property
    def randomization_name(self) -> str:
        """The preset's name, or the file's stem."""
        return Path(self.randomization).stem

    @property
    def near_miss_name(self) -> str:
        """The near-miss preset's name, or the file's stem."""
        return Path(self.near_miss).stem


@dataclass(frozen=True)
class Task:
    """Episodes of one layout and density, run by one worker in one batched environment."""

    spec: EvalSpec
    episodes: tuple[EvalEpisode, ...]


def plan_tasks(spec: EvalSpec, done: set[tuple[str, int]]) -> list[Task]:
    """The tasks covering every episode not yet in ``done`` ((density, number) keys)."""
    tasks = []
    for density in spec.densities:
        by_layout: dict[int, list[EvalEpisode]] = {}
        for episode in episode_set(spec.seed, density, spec.episodes):
            if episode.key not in done:
                by_layout.setdefault(episode.layout_seed, []).append(episode)
        for episodes in by_layout.values():
            for start in range(0, len(episodes), TASK_EPISODES):
                tasks.append(Task(spec, tuple(episodes[start : start + TASK_EPISODES])))
    return tasks


def _round(values: np.ndarray) -> list:
    return np.round(values, _DECIMALS).tolist()


def run_task(task: Task) -> list[dict]:
    """Run one task's episodes (in a worker process) in a fresh batch and return their records."""
    from warehouse_mj.policies import env_config_for, load_policy, reads_privileged
    from warehouse_mj.robot import load_robot_spec

    spec = task.spec
    first = task.episodes[0]
    base = EnvConfig(
        layout_preset=spec.layout_preset,
        randomization=spec.randomization,
        near_miss=spec.near_miss,
        people_behaviour=spec.people,
        threads=1,
        privileged=reads_privileged(spec.policy),  # computed only for planners that read it: no episode changes
    )
    slots = min(spec.envs_per_worker, len(task.episodes))
    policy = load_policy(spec.policy, slots, load_robot_spec(), 1.0 / base.control_hz)
    config = episode_config(env_config_for(policy, base), first, spec.seed)  # a checkpoint's own observation
    env = WarehouseNavBatch(config, num_envs=slots, auto_reset=False)
    try:
        return run_episodes(env, policy, spec, task.episodes)
    finally:
        env.close()


def run_episodes(env: NavBatch, policy: Policy, spec: EvalSpec, episodes: Sequence[EvalEpisode]) -> list[dict]:
    """Run ``episodes`` in the slots of ``env`` (any NavBatch without auto-reset) and return their records.

    A slot gets the next episode of the queue as soon as its episode ends. Everything is read
    through the ``NavBatch`` interface: the observation for the policy, ``state()`` for the
    trajectory, ``obstacles()`` for the ground truth a collision is explained by, the step's
    episode summaries for the outcome.
    """
    if env.auto_reset:
        raise ValueError("run_episodes needs a batch without auto-reset: it chooses each slot's next episode")
    slots = env.num_envs
    queue = list(episodes)
    running: list[EvalEpisode | None] = [None] * slots
    rows: list[list[list[float]]] = [[] for _ in range(slots)]
    tracks: list[list[np.ndarray]] = [[] for _ in range(slots)]  # every obstacle's (K, 5) per row
    records = []

    def start(slot_ids: list[int]) -> None:
        chosen = [queue.pop(0) for _ in slot_ids]
        env.reset_envs(np.array(slot_ids), np.array([e.episode_index for e in chosen]))
        state = env.state()
        for slot, episode in zip(slot_ids, chosen, strict=True):
            running[slot] = episode
            rows[slot] = [_row(state, slot, 0.0)]
            tracks[slot] = [_track_row(env.obstacles(slot))]
        mask = np.zeros(slots, dtype=bool)
        mask[slot_ids] = True
        policy.reset(mask)

    start(list(range(min(slots, len(queue)))))
    obs = env.observation()
    state = env.state()
    while any(r is not None for r in running):
        actions = policy.act(obs, state)
        obs, *_, info = env.step(actions)
        state = env.state()
        for slot in range(slots):
            if running[slot] is not None:
                rows[slot].append(_row(state, slot, float(state.episode_time_s[slot])))
                tracks[slot].append(_track_row(env.obstacles(slot)))
        finished = {e["env"]: e for e in info.get("episodes", ())}
        cut_steps = getattr(policy, "cut_steps", None)  # ProtectiveField's, counted in this act
        brake_steps = getattr(policy, "brake_steps", None)
        refill = []
        for slot, summary in finished.items():
            episode = running[slot]
            if episode is None:
                continue
            record = _record(spec, episode, summary, rows[slot], env.control_period_s)
            if cut_steps is not None:  # a protective field: the shares of the episode's steps it capped, braked
                steps = max(len(rows[slot]) - 1, 1)
                record["field_cut_share"] = round(float(cut_steps[slot]) / steps, _DECIMALS)
                record["field_brake_share"] = round(float(brake_steps[slot]) / steps, _DECIMALS)
            if record["collision"] is not None:
                record["collision"]["visibility"] = _explain_collision(env, slot, record, tracks[slot])
            records.append(record)
            running[slot] = None
            if len(refill) < len(queue):  # several slots can finish in one step near the queue's end
                refill.append(slot)
        if refill:
            start(refill)
            obs = env.observation()
            state = env.state()
    return records


def _row(state: NavState, slot: int, t: float) -> list[float]:
    """[t, x, y, yaw, v, w, clearance] of one environment (odometry speeds, ground-truth clearance)."""
    return [
        t,
        state.xy_m[slot, 0],
        state.xy_m[slot, 1],
        state.yaw_rad[slot],
        state.speed_mps[slot],
        state.yaw_rate_radps[slot],
        min(state.clearance_m[slot], 99.0),
    ]


def _track_row(obstacles: ObstacleTruth) -> np.ndarray:
    """(K, 5) [x, y, yaw, vx, vy] of every obstacle of one environment now."""
    return np.column_stack([obstacles.xy_m, obstacles.yaw_rad, obstacles.velocity_mps])


def _explain_collision(env: NavBatch, slot: int, record: dict, track: list[np.ndarray]) -> dict | None:
    """The collider's line of sight before contact (``visibility.collision_visibility``), rounded.

    None for the structure (racks and walls are always there to see) and for a collision whose
    collider the attribution could not name. The robot's latency is a control period (the
    decision) plus the episode's drawn lidar and actuation latencies.
    """
    collision = record["collision"]
    body = collision.get("other_id")
    if collision.get("with") not in ("person", "agv", "debris") or body is None:
        return None
    ids = env.obstacles(slot).ids
    if body not in ids:
        return None
    k = ids.index(body)
    draw = record["randomization"]
    latency_s = env.control_period_s + 1e-3 * (
        draw.get("lidar_latency_ms", 0.0) + draw.get("actuation_latency_ms", 0.0)
    )
    sight = LineOfSight(env.physics_model(slot), env.robot)
    collider = np.array([rows[k] for rows in track])
    found = collision_visibility(sight, body, np.array(record["trajectory"]), collider, env.control_period_s, latency_s)
    return {key: round(v, _DECIMALS) if isinstance(v, float) else v for key, v in found.items()}


def _record(spec: EvalSpec, episode: EvalEpisode, summary: dict, rows: list[list[float]], dt: float) -> dict:
    outcome = summary["outcome"]
    trajectory = np.array(rows)
    return {
        "policy": spec.policy_name,
        "policy_spec": spec.policy,
        "randomization_preset": spec.randomization_name,
        "near_miss_preset": spec.near_miss_name,
        "people_behaviour": summary["people_behaviour"],
        "attentive_fraction": summary["attentive_fraction"],
        "density": episode.density,
        "episode": episode.number,
        "seed": spec.seed,
        "layout_seed": episode.layout_seed,
        "layout_preset": spec.layout_preset,
        "env_episode_index": episode.episode_index,
        "outcome": "timeout" if outcome == "fault" else outcome,
        "fault": outcome == "fault",
        "time_s": round(summary["time_s"], _DECIMALS),
        "near_misses": summary["near_misses"],
        "near_misses_by_kind": summary["near_misses_by_kind"],
        "spawn_visits": summary["spawn_visits"],
        "min_clearance_m": round(min(summary["min_clearance_m"], 99.0), _DECIMALS),
        "min_person_clearance_m": _rounded_or_none(summary["min_person_clearance_m"]),
        "path_length_m": round(summary["path_length_m"], _DECIMALS),
        "route_length_m": round(summary["route_length_m"], _DECIMALS),
        "smoothness_mean_abs_yaw_accel_radps2": round(summary["mean_abs_yaw_accel_radps2"], _DECIMALS),
        "heading_oscillations": heading_oscillations(trajectory[:, 5]),
        "start": summary["start"],
        "goal": summary["goal"],
        "randomization": {k: round(v, 6) for k, v in summary["randomization"].items()},
        "collision": _rounded_collision(summary["collision"]),
        "trajectory": _round(trajectory),
    }


def _rounded_or_none(value: float | None) -> float | None:
    """A figure to the record's decimals; None (an episode without people) stays None."""
    return None if value is None else round(value, _DECIMALS)


def _rounded_collision(collision: dict | None) -> dict | None:
    """The collision attribution with speeds to mm/s (None without a collision)."""
    if collision is None:
        return None
    return {k: round(v, _DECIMALS) if isinstance(v, float) else v for k, v in collision.items()}


# ----- what a run's records depend on ------------------------------------------------------------
def run_fingerprint(spec: EvalSpec) -> str:
    """A hash of what decides an episode's outcome beyond the episode set itself.

    The policy (DWA's settings, privileged_dwa's and its DWA's, tracked_dwa's with its tracker's,
    or the checkpoint's or ONNX file's bytes), the randomization
    ranges, the near-miss settings (their values, which set the event threshold of the counts),
    the robot model, the layout preset, the people's behaviour and settings, the collision
    attribution's standing speed, and the episode set's numbering (``EPISODE_SET_VERSION``).
    ``--resume`` refuses to add records to a run whose fingerprint differs, so that a table
    never mixes two versions of a policy, a preset, a robot or an episode numbering.
    """
    from warehouse_mj.nearmiss import NearMissConfig
    from warehouse_mj.randomization import RandomizationPreset

    digest = hashlib.sha256()
    fielded, policy_spec = split_field(spec.policy)
    if fielded:  # the field's sizing is part of the policy that drives
        from warehouse_mj.planners.protective_field import ProtectiveFieldConfig
        from warehouse_mj.robot import load_robot_spec

        field = ProtectiveFieldConfig.worst_case(load_robot_spec(), 1.0 / EnvConfig().control_hz)
        digest.update(json.dumps({"field": dataclasses.asdict(field)}, sort_keys=True).encode())
    if policy_spec == "dwa":
        from warehouse_mj.planners.dwa import DWAConfig

        digest.update(json.dumps(dataclasses.asdict(DWAConfig()), sort_keys=True).encode())
    elif policy_spec == "dwa_worst_case":
        from warehouse_mj.planners.dwa import DWAConfig
        from warehouse_mj.robot import load_robot_spec

        config = DWAConfig.worst_case(load_robot_spec(), 1.0 / EnvConfig().control_hz)
        digest.update(json.dumps({"worst_case": dataclasses.asdict(config)}, sort_keys=True).encode())
    elif policy_spec in ("privileged_dwa", "tracked_dwa"):
        from warehouse_mj.planners.dwa import DWAConfig
        from warehouse_mj.planners.privileged_dwa import PrivilegedDWAConfig

        planner = {"dwa": dataclasses.asdict(DWAConfig()), "check": dataclasses.asdict(PrivilegedDWAConfig())}
        if policy_spec == "tracked_dwa":
            from warehouse_mj.planners.scan_tracks import TrackerConfig

            planner["tracker"] = dataclasses.asdict(TrackerConfig())
        digest.update(json.dumps(planner, sort_keys=True).encode())
    else:
        policy = Path(policy_spec)
        for part in (policy, policy.with_name(policy.name + ".data")):  # ONNX weights may sit beside it
            if part.is_file():
                digest.update(part.read_bytes())
    # to_dict() is the ranges alone for a preset without an adverse block (JSON writes a tuple as a
    # list), so runs recorded before the block still resume
    digest.update(json.dumps(RandomizationPreset.load(spec.randomization).to_dict(), sort_keys=True).encode())
    near_miss = dataclasses.asdict(NearMissConfig.load(spec.near_miss))
    digest.update(json.dumps(near_miss, sort_keys=True).encode())
    digest.update(assets.DIFFBOT_XML.read_bytes())
    digest.update(spec.layout_preset.encode())
    # the people's behaviour and their gait and attention settings, and how a collision is attributed
    config = EnvConfig(people_behaviour=spec.people)
    people = {
        "behaviour": spec.people,
        "people": dataclasses.asdict(config.people_config()),
        "standing": config.standing_speed_mps,
    }
    digest.update(json.dumps(people, sort_keys=True).encode())
    digest.update(f"episode set {EPISODE_SET_VERSION}".encode())
    return digest.hexdigest()[:16]


# ----- the episodes file -------------------------------------------------------------------------
def read_episodes(path: Path) -> list[dict]:
    """Records of an episodes.jsonl; a torn last line (an interrupted write) is ignored."""
    records = []
    try:
        lines = Path(path).read_text().splitlines()
    except FileNotFoundError:
        return []
    for number, line in enumerate(lines):
        if not line.strip():
            continue
        try:
            records.append(json.loads(line))
        except json.JSONDecodeError:
            if number == len(lines) - 1:
                break
            raise UserError(f"{path}: line {number + 1} is not JSON") from None
    return records


def _append(handle, record: dict) -> None:
    handle.write(json.dumps(record, separators=(",", ":")) + "\n")
    handle.flush()
    os.fsync(handle.fileno())


def _truncate_torn_line(path: Path) -> None:
    """Drop a last line without its newline (an interrupted append) before appending more."""
    if not path.exists():
        return
    data = path.read_bytes()
    if data and not data.endswith(b"\n"):
        keep = data.rfind(b"\n") + 1
        with open(path, "r+b") as handle:
            handle.truncate(keep)


def run_evaluation(spec: EvalSpec, out_dir: Path, resume: bool, workers: int, progress: bool = True) -> Path:
    """Run (or finish) an evaluation into out_dir/episodes.jsonl; returns its path."""
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise UserError(f"--out {out_dir} exists and is not a folder")
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / EPISODES_FILE
    existing = read_episodes(path)
    mine = [
        r
        for r in existing
        if r["policy"] == spec.policy_name
        and r["randomization_preset"] == spec.randomization_name
        and r.get("people_behaviour", "oblivious") == spec.people
    ]
    if existing and not resume:
        raise UserError(f"{path} already holds {len(existing)} episodes: pass --resume to finish it, or another --out")
    if resume and any(r["seed"] != spec.seed for r in mine):
        raise UserError(f"{path} was made with another --seed; resume with the same seed")
    fingerprint = run_fingerprint(spec)
    if resume and any(r.get("run_fingerprint") != fingerprint for r in mine):
        raise UserError(
            f"{path} was made with other settings (policy, randomization ranges or robot model "
            f"changed since); evaluate into another --out"
        )
    done = {(r["density"], r["episode"]) for r in mine}
    tasks = plan_tasks(spec, done)
    total = sum(len(t.episodes) for t in tasks)
    _truncate_torn_line(path)
    with open(path, "a") as handle:
        for record in task_records(tasks, workers, total, progress):
            record["run_fingerprint"] = fingerprint
            _append(handle, record)
    return path


def task_records(tasks: list[Task], workers: int, total: int, progress: bool) -> Iterator[dict]:
    """Records as tasks finish, from a pool of worker processes (or in-process for one worker)."""
    from tqdm import tqdm

    bar = tqdm(total=total, unit="episode", disable=not progress or total == 0, dynamic_ncols=True)
    try:
        if workers <= 1 or len(tasks) <= 1:
            for task in tasks:
                for record in run_task(task):
                    bar.update(1)
                    yield record
            return
        context = mp.get_context("spawn")
        with context.Pool(processes=min(workers, len(tasks))) as pool:
            for records in pool.imap_unordered(run_task, tasks):
                for record in records:
                    bar.update(1)
                    yield record
    finally:
        bar.close()
