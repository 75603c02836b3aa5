"""N environments split over worker processes: every core runs physics and Python.

A WarehouseNavBatch steps its physics in MuJoCo's C threads, but its per-step Python (obstacle
simulation, near-miss monitor, route follower, rewards) runs on one core while the others wait.
``ParallelNavBatch`` gives each worker process a contiguous block of environments as its own
single-threaded WarehouseNavBatch, so the Python of one block runs while another block's
physics does: the Python leaves the critical path instead of adding to it. Actions and
observations travel through shared memory; each step's small info dict through a pipe.

It satisfies the ``NavBatch`` interface (``interface.py``) as WarehouseNavBatch does, so
evaluation, rendering and training take either, and it runs the same episodes as one
WarehouseNavBatch of the same size, step for step: each worker's block spreads the layouts as
the whole batch would (``env_offset``, ``batch_envs``), and auto-reset is the parent's, which
numbers the finished environments in the order one batch would (ascending environment id,
``first_auto_episode`` on) and then asks the workers holding them to reset, so a training run's
losses do not depend on how many processes stepped it. The read side (``state``, ``route_m``, the
physics of one environment) asks the workers over their pipes: it costs a round trip, and
nothing when unused.
"""

from __future__ import annotations

import contextlib
import multiprocessing as mp
import os
import traceback
from multiprocessing import shared_memory

import mujoco
import numpy as np

from warehouse_mj.env.batched import WarehouseNavBatch
from warehouse_mj.env.config import EnvConfig
from warehouse_mj.errors import UserError
from warehouse_mj.interface import ActionSpace, NavState, Observation, ObstacleTruth, PeopleAwareness, StepResult
from warehouse_mj.nearmiss import NearMissConfig, NearMissState
from warehouse_mj.observation import ObservationSpec
from warehouse_mj.privileged import PRIVILEGED_DIM, PRIVILEGED_GROUP
from warehouse_mj.robot import load_robot_spec

# per-environment arrays in the shared block, in order
_FIELDS = (
    ("actions", (2,), np.float64),
    ("scan", ("stack", "beams"), np.float32),
    ("proprio", ("proprio",), np.float32),
    (PRIVILEGED_GROUP, (PRIVILEGED_DIM,), np.float32),  # written only when the config asks for it
    ("reward", (), np.float64),
    ("terminated", (), np.bool_),
    ("truncated", (), np.bool_),
)


def _layout(
    num_envs: int, beams: int, observation: ObservationSpec
) -> tuple[dict[str, tuple[int, tuple[int, ...], np.dtype]], int]:
    """Offsets, shapes and dtypes of the shared arrays, and the block's size in bytes."""
    out, offset = {}, 0
    sizes = {"beams": beams, "stack": observation.scan_stack, "proprio": observation.proprio_dim}
    for name, shape, dtype in _FIELDS:
        full = (num_envs, *(sizes.get(s, s) for s in shape))
        dtype = np.dtype(dtype)
        offset = -(-offset // 8) * 8
        out[name] = (offset, full, dtype)
        offset += int(np.prod(full)) * dtype.itemsize
    return out, offset


def _views(buffer, layout) -> dict[str, np.ndarray]:
    return {
        name: np.ndarray(shape, dtype=dtype, buffer=buffer, offset=offset)
        for name, (offset, shape, dtype) in layout.items()
    }


def _lean_info(info: dict, start: int) -> dict:
    """What the parent merges: per-environment arrays, and episode summaries with global ids."""
    out = {k: v for k, v in info.items() if k not in ("episodes", "done_ids", "final_obs")}
    if "episodes" in info:
        out["episodes"] = [dict(e, env=e["env"] + start) for e in info["episodes"]]
        out["done_ids"] = info["done_ids"] + start
        out["final_obs"] = info["final_obs"]
    return out


def _worker(
    conn,
    shm_name: str,
    config: EnvConfig,
    start: int,
    stop: int,
    num_envs: int,
) -> None:
    """One worker: a single-threaded WarehouseNavBatch over environments [start, stop) of ``num_envs``.

    It never resets by itself: the parent numbers the episodes and sends ``reset_envs``.
    """
    shm = None
    try:
        shm = shared_memory.SharedMemory(name=shm_name)
        env = WarehouseNavBatch(
            config.replace(threads=1), stop - start, auto_reset=False, env_offset=start, batch_envs=num_envs
        )
        views = _views(shm.buf, _layout(num_envs, env.robot.lidar_beams, env.observation_spec)[0])
        rows = slice(start, stop)

        def publish(reward=None, terminated=None, truncated=None) -> None:
            views["scan"][rows] = env.scan_history.stack()
            views["proprio"][rows] = env.proprio
            if env.privileged is not None:
                views[PRIVILEGED_GROUP][rows] = env.privileged
            if reward is not None:
                views["reward"][rows] = reward
                views["terminated"][rows] = terminated
                views["truncated"][rows] = truncated

        conn.send(("ready", None))
        while True:
            command, *arguments = conn.recv()
            if command == "reset":
                env.reset(np.arange(start, stop))
                publish()
                conn.send(("ok", None))
            elif command == "reset_envs":
                local_ids, episode_indices = arguments
                env.reset_envs(local_ids, episode_indices)
                publish()
                conn.send(("ok", None))
            elif command == "warm_route_planners":
                env.warm_route_planners()
                conn.send(("ok", None))
            elif command in ("state", "route_m", "physics_model", "physics_state", "people_awareness", "obstacles"):
                conn.send(("ok", getattr(env, command)(*arguments)))
            elif command == "step":
                _, reward, terminated, truncated, info = env.step(views["actions"][rows].copy())
                publish(reward, terminated, truncated)
                conn.send(("ok", _lean_info(info, start)))
            elif command == "close":
                env.close()
                conn.send(("ok", None))
                return
    except UserError as error:
        conn.send(("user_error", str(error)))
    except Exception:  # reported to the parent, which raises it
        conn.send(("error", traceback.format_exc()))
    finally:
        del shm


class ParallelNavBatch(ActionSpace):
    """WarehouseNavBatch's stepping interface over ``workers`` processes (default: the CPU count)."""

    def __init__(
        self,
        config: EnvConfig | None = None,
        num_envs: int = 1,
        workers: int | None = None,
        auto_reset: bool = True,
        first_auto_episode: int | None = None,
    ) -> None:
        config = config or EnvConfig()
        config.validate()
        if not isinstance(num_envs, int) or num_envs < 1:
            raise UserError(f"num_envs must be a positive integer, got {num_envs!r}")
        self.config = config
        self.num_envs = num_envs
        self.auto_reset = auto_reset
        self._first_auto_episode = num_envs if first_auto_episode is None else int(first_auto_episode)
        self._next_episode = self._first_auto_episode
        self.robot = load_robot_spec()
        self.near_miss_config = NearMissConfig.load(config.near_miss)
        self.control_period_s = 1.0 / config.control_hz
        workers = max(1, min(workers or os.cpu_count() or 1, num_envs))
        bounds = np.linspace(0, num_envs, workers + 1).round().astype(int)
        self._bounds = bounds  # worker w serves environments bounds[w]..bounds[w + 1] - 1
        self.observation_spec = config.observation_spec()
        layout, size = _layout(num_envs, self.robot.lidar_beams, self.observation_spec)
        self._shm = shared_memory.SharedMemory(create=True, size=max(size, 1))
        self._views = _views(self._shm.buf, layout)
        self._groups = ("scan", "proprio", PRIVILEGED_GROUP) if config.privileged else ("scan", "proprio")
        context = mp.get_context("spawn")
        self._conns, self._procs = [], []
        self._closed = False
        try:
            for w in range(workers):
                parent, child = context.Pipe()
                proc = context.Process(
                    target=_worker,
                    args=(
                        child,
                        self._shm.name,
                        config,
                        int(bounds[w]),
                        int(bounds[w + 1]),
                        num_envs,
                    ),
                    daemon=True,
                )
                proc.start()
                self._conns.append(parent)
                self._procs.append(proc)
            self._gather()
        except BaseException:
            self.close()
            raise

    # ----- the NavBatch interface ------------------------------------------------------------
    def observation(self) -> Observation:
        """The current observation of every environment (copies); ``privileged`` too when configured."""
        return {group: self._views[group].copy() for group in self._groups}

    def reset(self, episode_indices: np.ndarray | None = None) -> Observation:
        """Start an episode in every environment (by default episodes 0..N-1, auto-reset numbering anew)."""
        if episode_indices is None:
            self._next_episode = self._first_auto_episode
        else:
            self.reset_envs(np.arange(self.num_envs), episode_indices)
            return self.observation()
        for conn in self._conns:
            conn.send(("reset",))
        self._gather()
        return self.observation()

    def reset_envs(self, ids: np.ndarray, episode_indices: np.ndarray) -> None:
        """Start episode ``episode_indices[k]`` in environment ``ids[k]``, in whichever workers hold them."""
        ids = np.asarray(ids, dtype=np.int64)
        episode_indices = np.asarray(episode_indices, dtype=np.int64)
        worker_of = np.searchsorted(self._bounds, ids, side="right") - 1
        asked = []
        for w, conn in enumerate(self._conns):
            mine = worker_of == w
            if mine.any():
                conn.send(("reset_envs", ids[mine] - self._bounds[w], episode_indices[mine]))
                asked.append(conn)
        self._gather(asked)

    def state(self) -> NavState:
        """A read-only snapshot of every environment now, gathered from the workers."""
        for conn in self._conns:
            conn.send(("state",))
        parts: list[NavState] = self._gather()
        merged = {}
        for name, value in vars(parts[0]).items():
            if name == "near_miss":
                if value is None:
                    merged[name] = None
                else:
                    merged[name] = NearMissState(
                        **{k: np.concatenate([getattr(p.near_miss, k) for p in parts]) for k in vars(value)}
                    )
            else:
                merged[name] = np.concatenate([getattr(p, name) for p in parts])
        return NavState(**merged)

    def _ask(self, command: str, env: int):
        """One worker's answer to a question about global environment ``env``."""
        if not 0 <= env < self.num_envs:
            raise IndexError(f"environment {env} is not in 0..{self.num_envs - 1}")
        w = int(np.searchsorted(self._bounds, env, side="right") - 1)
        self._conns[w].send((command, int(env - self._bounds[w])))
        return self._gather([self._conns[w]])[0]

    def route_m(self, env: int) -> np.ndarray:
        """(K, 2) polyline of environment ``env``'s global route (metres)."""
        return self._ask("route_m", env)

    def physics_model(self, env: int) -> mujoco.MjModel:
        """A copy of environment ``env``'s MuJoCo model (pickled across from its worker)."""
        return self._ask("physics_model", env)

    def physics_state(self, env: int) -> np.ndarray:
        """Environment ``env``'s ``mujoco.mjtState.mjSTATE_INTEGRATION`` state, mocap included (from its worker)."""
        return self._ask("physics_state", env)

    def obstacles(self, env: int) -> ObstacleTruth:
        """Environment ``env``'s people, AGVs and placed debris now, from the worker that runs it."""
        return ObstacleTruth(**vars(self._ask("obstacles", env)))  # unpickling skips the read-only flags

    def people_awareness(self, env: int) -> PeopleAwareness:
        """Which of environment ``env``'s people are attentive, have noticed the robot, give way now."""
        return self._ask("people_awareness", env)

    def step(self, actions: np.ndarray) -> StepResult:
        """Advance every environment one control period (see WarehouseNavBatch.step)."""
        actions = np.asarray(actions, dtype=np.float64)
        if actions.shape != (self.num_envs, 2):
            raise UserError(f"actions must have shape ({self.num_envs}, 2), got {actions.shape}")
        self._views["actions"][:] = actions
        for conn in self._conns:
            conn.send(("step",))
        info = _merge(self._gather())
        views = self._views
        reward, terminated, truncated = views["reward"].copy(), views["terminated"].copy(), views["truncated"].copy()
        if self.auto_reset and "done_ids" in info:
            done = info["done_ids"]  # ascending: the workers' blocks in order, each ascending
            self.reset_envs(done, self._next_episode + np.arange(len(done)))
            self._next_episode += len(done)
        return self.observation(), reward, terminated, truncated, info

    def warm_route_planners(self) -> None:
        """Every worker computes its route fields now (``WarehouseNavBatch.warm_route_planners``)."""
        for conn in self._conns:
            conn.send(("warm_route_planners",))
        self._gather()

    def close(self) -> None:
        """Stop the workers and free the shared memory."""
        if self._closed:
            return
        self._closed = True
        for conn, proc in zip(self._conns, self._procs, strict=False):
            try:
                if proc.is_alive():
                    conn.send(("close",))
                    conn.recv()
            except (EOFError, OSError, BrokenPipeError):
                pass
            proc.join(timeout=5)
            if proc.is_alive():
                proc.terminate()
        self._shm.close()
        self._shm.unlink()

    def __del__(self) -> None:
        with contextlib.suppress(Exception):  # interpreter shutdown: nothing left to free safely
            self.close()

    def _gather(self, conns: list | None = None) -> list:
        """Each asked worker's answer (all by default), in order; a worker's failure is raised here."""
        answers = []
        for conn in self._conns if conns is None else conns:
            try:
                status, payload = conn.recv()
            except EOFError:
                raise RuntimeError("an environment worker process died") from None
            if status == "user_error":
                raise UserError(payload)
            if status == "error":
                raise RuntimeError(f"an environment worker failed:\n{payload}")
            answers.append(payload)
        return answers


def _merge(infos: list[dict]) -> dict:
    """Concatenate the workers' per-environment info arrays, in environment order."""
    out: dict = {}
    for key, value in infos[0].items():
        if key in ("episodes", "done_ids", "final_obs", "faults_total"):
            continue
        if isinstance(value, dict):
            out[key] = {k: np.concatenate([i[key][k] for i in infos]) for k in value}
        elif isinstance(value, np.ndarray):
            out[key] = np.concatenate([i[key] for i in infos])
    out["faults_total"] = sum(i["faults_total"] for i in infos)
    finished = [i for i in infos if "episodes" in i]
    if finished:
        out["episodes"] = [e for i in finished for e in i["episodes"]]
        out["done_ids"] = np.concatenate([i["done_ids"] for i in finished])
        groups = finished[0]["final_obs"]
        out["final_obs"] = {k: np.concatenate([i["final_obs"][k] for i in finished]) for k in groups}
    return out
