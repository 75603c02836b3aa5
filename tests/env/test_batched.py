"""The batched navigation environment: shapes, episodes, determinism, terminations, faults."""

from __future__ import annotations

import numpy as np
import pytest

from warehouse_mj.bench import pursuit_actions
from warehouse_mj.env import EnvConfig, WarehouseNavBatch
from warehouse_mj.env.config import DEFAULT_REWARD_WEIGHTS
from warehouse_mj.errors import UserError
from warehouse_mj.nearmiss import near_miss_penalty


def run(env: WarehouseNavBatch, steps: int, actions=None):
    history = []
    for _ in range(steps):
        a = pursuit_actions(env.observation(), env.robot) if actions is None else actions
        obs, reward, terminated, truncated, info = env.step(a)
        history.append((obs, reward, terminated, truncated, info))
    return history


def test_observation_and_action_shapes(small_config):
    env = WarehouseNavBatch(small_config, num_envs=3)
    obs = env.reset()
    assert obs["scan"].shape == (3, 3, 360) and obs["scan"].dtype == np.float32
    assert obs["proprio"].shape == (3, 4) and obs["proprio"].dtype == np.float32
    assert np.all((obs["scan"] >= 0.0) & (obs["scan"] <= 1.0))
    np.testing.assert_array_equal(env.action_low, [0.0, -2.0])
    np.testing.assert_array_equal(env.action_high, [1.5, 2.0])
    obs, reward, terminated, truncated, info = env.step(np.zeros((3, 2)))
    assert reward.shape == terminated.shape == truncated.shape == (3,)
    assert set(info["reward_terms"]) == {"progress", "success", "collision", "time"}
    total = sum(info["reward_terms"].values())
    np.testing.assert_allclose(total, reward)
    assert info["near_miss_penalty"].shape == (3,)
    with pytest.raises(UserError, match="shape"):
        env.step(np.zeros((2, 2)))


def test_scans_stack_oldest_first(small_config):
    env = WarehouseNavBatch(small_config, num_envs=1)
    env.reset()
    first = env.step(np.array([[1.0, 0.0]]))[0]["scan"]
    second = env.step(np.array([[1.0, 0.0]]))[0]["scan"]
    np.testing.assert_array_equal(second[:, 0], first[:, 1])
    np.testing.assert_array_equal(second[:, 1], first[:, 2])


def test_episodes_start_far_enough_apart_and_timeout_scales_with_route(small_config):
    env = WarehouseNavBatch(small_config, num_envs=4)
    env.reset()
    for plan in env.plans:
        assert plan.route.length_m >= small_config.min_route_m
        expected = small_config.timeout_base_s + plan.route.length_m / (small_config.timeout_speed_fraction * 1.5)
        assert plan.timeout_s == pytest.approx(expected)


def test_same_seed_same_episodes_bit_for_bit(small_config):
    a = run(_reset(WarehouseNavBatch(small_config, num_envs=3)), 40)
    b = run(_reset(WarehouseNavBatch(small_config, num_envs=3)), 40)
    for (oa, ra, *_), (ob, rb, *_) in zip(a, b, strict=True):
        np.testing.assert_array_equal(oa["scan"], ob["scan"])
        np.testing.assert_array_equal(oa["proprio"], ob["proprio"])
        np.testing.assert_array_equal(ra, rb)


def test_an_episode_is_the_same_in_any_batch(small_config):
    """Slot 2 of a batch of 3 runs episode 2; alone, episode 2 must be bit-identical."""
    batch = WarehouseNavBatch(small_config, num_envs=3, auto_reset=False)
    batch.reset()
    alone = WarehouseNavBatch(small_config, num_envs=1, auto_reset=False)
    alone.reset_envs(np.array([0]), np.array([2]))
    np.testing.assert_array_equal(batch.scan_history.stack()[2], alone.scan_history.stack()[0])
    for k in range(30):
        action = np.array([[0.8, 0.3 * np.sin(0.2 * k)]])
        ob, rb, tb, *_ = batch.step(np.repeat(action, 3, axis=0))
        oa, ra, *_ = alone.step(action)
        np.testing.assert_array_equal(ob["scan"][2], oa["scan"][0])
        np.testing.assert_array_equal(ob["proprio"][2], oa["proprio"][0])
        assert rb[2] == ra[0]
        if tb[2]:
            break


def test_obstacles_move_in_the_physics(small_config):
    env = WarehouseNavBatch(small_config, num_envs=2)
    env.reset()
    world = env.worlds[0]
    people = world.mocap_pos[:, world.people_slice].copy()
    agvs = world.mocap_pos[:, world.agv_slice].copy()
    run(env, 20, actions=np.zeros((2, 2)))
    assert world.counts.people > 0 and sum(world.counts.agvs_per_track) > 0
    moved_people = np.linalg.norm(world.mocap_pos[:, world.people_slice, :2] - people[..., :2], axis=-1)
    moved_agvs = np.linalg.norm(world.mocap_pos[:, world.agv_slice, :2] - agvs[..., :2], axis=-1)
    assert moved_people.max() > 0.5 and moved_agvs.max() > 0.5
    # the mocap bodies stand where the obstacle simulations say, at the period's start
    np.testing.assert_allclose(world.mocap_pos[:, world.people_slice, :2], world.people.previous_xy, atol=0.2)


def test_driving_into_a_rack_is_a_terminal_collision(small_config):
    config = small_config.replace(density="none", randomization="none")
    env = WarehouseNavBatch(config, num_envs=1)
    env.reset()
    outcome = None
    for _ in range(200):  # turn toward the nearest side and drive: aisles are racks on both sides
        _, _, terminated, _, info = env.step(np.array([[1.0, 1.5]]))
        if terminated[0]:
            outcome = info["episodes"][0]["outcome"]
            assert info["collision"][0]
            break
    assert outcome == "collision"


def test_the_pursuit_controller_reaches_goals_in_an_empty_warehouse(small_config):
    config = small_config.replace(density="none", randomization="none")
    env = WarehouseNavBatch(config, num_envs=4)
    env.reset()
    outcomes = [e["outcome"] for _, _, _, _, info in run(env, 400) for e in info.get("episodes", ())]
    assert "success" in outcomes


def test_timeout_is_a_truncation(small_config):
    config = small_config.replace(timeout_base_s=0.5, timeout_speed_fraction=100.0, density="none")
    env = WarehouseNavBatch(config, num_envs=2)
    env.reset()
    history = run(env, 8, actions=np.zeros((2, 2)))
    truncated_steps = [k for k, (_, _, term, trunc, _) in enumerate(history) if trunc.any()]
    assert truncated_steps
    info = history[truncated_steps[0]][4]
    assert {e["outcome"] for e in info["episodes"]} == {"timeout"}
    assert not history[truncated_steps[0]][2].any()


def test_a_fault_in_one_environment_resets_it_alone(small_config):
    env = WarehouseNavBatch(small_config, num_envs=3)
    env.reset()
    twin = WarehouseNavBatch(small_config, num_envs=3)
    twin.reset()
    actions = np.tile([0.5, 0.0], (3, 1))
    env.step(actions)
    twin.step(actions)
    world = env.worlds[0]
    world.qvel[1, :] = np.nan  # a blown-up simulation
    _, reward, _, truncated, info = env.step(actions)
    _, reward_twin, *_ = twin.step(actions)
    assert info["fault"][1] and truncated[1] and not info["fault"][[0, 2]].any()
    assert info["faults_total"] == 1
    assert [e["outcome"] for e in info["episodes"]] == ["fault"]
    np.testing.assert_array_equal(reward[[0, 2]], reward_twin[[0, 2]])
    obs, *_ = env.step(actions)
    assert np.all(np.isfinite(obs["proprio"])) and np.all(np.isfinite(world.qpos))


def test_episode_summaries_carry_metrics_and_randomization(small_config):
    config = small_config.replace(randomization="sim2real")
    env = WarehouseNavBatch(config, num_envs=4)
    env.reset()
    episodes = [e for *_, info in run(env, 300) for e in info.get("episodes", ())]
    assert episodes
    for e in episodes:
        assert e["outcome"] in {"success", "collision", "timeout"}
        assert e["near_misses"] >= 0 and e["path_length_m"] >= 0.0 and e["time_s"] > 0.0
        assert set(e["randomization"]) >= {"lidar_noise_std_m", "payload_kg", "wheel_radius_error_left"}
    draws = {e["randomization"]["payload_kg"] for e in episodes}
    assert len(draws) > 1


def test_randomization_reaches_the_physics(small_config):
    env = WarehouseNavBatch(small_config.replace(randomization="sim2real"), num_envs=4)
    env.reset()
    world = env.worlds[0]
    chassis = world.index.base_body
    masses = world.fields.body_mass[:, chassis]
    expected = [world.model.body_mass[chassis] * d["mass_scale"] + d["payload_kg"] for d in env.draws]
    np.testing.assert_allclose(masses, expected)
    assert len(set(np.round(masses, 6))) == 4


def test_near_miss_penalty_and_events_come_from_the_module(small_config):
    """P_t is the module's ``near_miss_penalty`` of what the monitor saw this step; an episode's near-miss count
    in its summary is the per-step events of that episode, plus at most one visit still on at its end."""
    config = small_config.replace(density="high", timeout_base_s=8.0, timeout_speed_fraction=100.0)
    env = WarehouseNavBatch(config, num_envs=4)  # 8 s episodes: several end within the 15 s
    env.reset()
    penalties, counted, summaries = [], np.zeros(4, dtype=np.int64), []
    for _ in range(150):
        *_, info = env.step(pursuit_actions(env.observation(), env.robot))
        near = info["near_miss"]
        expected = near_miss_penalty(near["clearance_m"], near["msd_m"], near["ttc_s"], env.near_miss_config)
        np.testing.assert_array_equal(info["near_miss_penalty"], expected)
        penalties.append(info["near_miss_penalty"])
        counted += info["near_miss_events"]
        for e in info.get("episodes", ()):
            assert e["near_misses"] - counted[e["env"]] in (0, 1), e  # finish() may close one visit still on
            summaries.append((e["near_misses"], int(counted[e["env"]])))
            counted[e["env"]] = 0
        np.testing.assert_array_equal(env.state().near_misses, counted)  # the running count, reset with the episode
    penalties = np.concatenate(penalties)
    assert np.all(penalties >= 0.0) and penalties.max() > 0.0
    # the checks had teeth: finished episodes held per-step events, and a visit still on at an end was counted
    assert sum(c for _, c in summaries) > 0 and any(n == c + 1 for n, c in summaries), summaries


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"density": "rush_hour"}, "rush_hour"),
        ({"randomization": "no_such_preset"}, "unknown randomization preset"),
        ({"near_miss": "no_such_preset"}, "no_such_preset"),
        ({"layout_preset": "huge"}, "huge"),
    ],
)
def test_bad_configuration_values_are_clear_errors(small_config, changes, message):
    with pytest.raises(UserError, match=message):
        WarehouseNavBatch(small_config.replace(**changes), num_envs=1)


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"control_hz": 0}, "control_hz"),
        ({"min_route_m": -1.0}, "min_route_m"),
        ({"people": -2}, "people"),
        ({"layout_seeds": ()}, "layout_seeds"),
        ({"reward_weights": {"speed": 1.0}}, "unknown reward term"),
        ({"seed": 1.5}, "seed"),
    ],
)
def test_bad_option_values_are_refused(small_config, changes, message):
    with pytest.raises(UserError, match=message):
        small_config.replace(**changes)


def test_config_files(tmp_path):
    path = tmp_path / "env.yaml"
    path.write_text("density: high\nlayout_preset: small\nlayout_seeds: [1, 2]\n")
    config = EnvConfig.load(path)
    assert config.density == "high" and config.layout_seeds == (1, 2)
    path.write_text("densty: high\n")
    with pytest.raises(UserError, match="unknown environment option 'densty'"):
        EnvConfig.load(path)
    path.write_text("a: [\n")
    with pytest.raises(UserError, match="not valid YAML"):
        EnvConfig.load(path)
    with pytest.raises(UserError, match="cannot read"):
        EnvConfig.load(tmp_path / "missing.yaml")


def test_several_layouts_share_the_batch():
    config = EnvConfig(layout_preset="small", layout_seeds=(1, 2), density="low")
    env = WarehouseNavBatch(config, num_envs=4)
    env.reset()
    assert len(env.worlds) == 2
    assert [w.layout.seed for w in env.worlds] == [1, 2]
    run(env, 5)


def _reset(env: WarehouseNavBatch) -> WarehouseNavBatch:
    env.reset()
    return env


def test_a_preset_changes_only_the_reward_terms_it_names():
    config = EnvConfig.from_dict({"reward_weights": {"collision": -30.0, "time": 0}})
    assert config.reward_weights["collision"] == -30.0 and config.reward_weights["time"] == 0
    for name in ("progress", "success"):
        assert config.reward_weights[name] == DEFAULT_REWARD_WEIGHTS[name]
