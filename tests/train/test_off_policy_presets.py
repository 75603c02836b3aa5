"""The off-policy presets: what DDPG shares with the binary PPO, TD3 and SAC with DDPG; refusals, no stray SB3."""

from __future__ import annotations

import subprocess
import sys

import pytest
import yaml

from warehouse_mj.cli import main
from warehouse_mj.errors import UserError
from warehouse_mj_train.presets import PRESETS_DIR, TRAINING, load_training_preset
from warehouse_mj_train.settings import fingerprint


def _preset(tmp_path, change, preset: str = "ddpg_binary") -> str:
    values = yaml.safe_load((PRESETS_DIR / f"{preset}.yaml").read_text())
    change(values)
    path = tmp_path / "changed.yaml"
    path.write_text(yaml.safe_dump(values))
    return str(path)


def test_ddpg_binary_shares_the_binary_ppo_s_environment_reward_and_encoder():
    assert "ddpg_binary" in TRAINING.names()
    ddpg, binary = load_training_preset("ddpg_binary"), load_training_preset("binary")
    assert ddpg["algorithm"] == "ddpg" and ddpg["preset"] == "ddpg_binary"
    assert ddpg["env"] == binary["env"] and ddpg["env"]["near_miss_reward_weight"] == 0.0
    assert (ddpg["envs"], ddpg["seed"]) == (binary["envs"], 0)
    assert ddpg["torch_threads"] == 1  # small gradient steps: one thread (two spun 30x slower on busy cores)
    for key, value in ddpg["network"].items():
        assert binary["actor"][key] == value == binary["critic"][key], key
    assert ddpg["ddpg"]["gamma"] == binary["ppo"]["gamma"]
    # the same experience as the binary PPO, two gradient steps per vectorised step, an hour's cap
    assert ddpg["env_steps"] == binary["iterations"] * binary["envs"] * binary["rollout_steps"]
    assert ddpg["ddpg"]["gradient_steps"] == 2 and ddpg["ddpg"]["train_freq"] == 1
    assert ddpg["minutes"] == 60


@pytest.mark.parametrize("preset", ["td3_binary", "sac_binary"])
def test_td3_and_sac_are_ddpg_binary_but_for_their_algorithm_block_and_cap(preset):
    ddpg, other = load_training_preset("ddpg_binary"), load_training_preset(preset)
    algorithm = other["algorithm"]
    assert algorithm == preset.removesuffix("_binary") and algorithm in other and "ddpg" not in other
    own = {"algorithm", algorithm, "ddpg", "preset", "description", "minutes"}
    assert {k: v for k, v in other.items() if k not in own} == {k: v for k, v in ddpg.items() if k not in own}
    shared = ("buffer_size", "batch_size", "tau", "gamma", "learning_starts", "train_freq", "gradient_steps")
    assert {k: other[algorithm][k] for k in shared} == {k: ddpg["ddpg"][k] for k in shared}


def test_the_budget_and_checkpoint_interval_may_change_on_resume_and_nothing_else():
    base = load_training_preset("ddpg_binary")
    assert load_training_preset("ddpg_binary", minutes=1.5)["minutes"] == 1.5
    assert fingerprint(base) == fingerprint({**base, "minutes": 5, "env_steps": 10**7, "checkpoint_minutes": 1})
    assert fingerprint(base) != fingerprint(load_training_preset("ddpg_binary", envs=8))


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda v: v.update(surprise=1), "unknown setting 'surprise' for a ddpg preset"),
        (lambda v: v.update(algorithm="a2c"), "algorithm must be one of ppo, ddpg, td3, sac, got 'a2c'"),
        (lambda v: v.update(algorithm="sac"), "unknown setting 'ddpg' for a sac preset"),
        (lambda v: v.pop("minutes"), "missing training setting 'minutes'"),
        (lambda v: v.update(minutes=0), "minutes must be positive"),
        (lambda v: v.update(env_steps=1.5e6), "env_steps must be a positive integer"),
        (lambda v: v.update(env_steps=0), "env_steps must be"),
        (lambda v: v["ddpg"].update(polyak=0.1), "ddpg: unknown setting 'polyak'"),
        (lambda v: v["ddpg"].pop("tau"), "ddpg: missing setting 'tau'"),
        (lambda v: v["ddpg"].update(tau=0), "tau must be positive"),
        (lambda v: v["ddpg"].update(gamma=1.5), "gamma must be <= 1"),
        (lambda v: v["ddpg"].update(gradient_steps=0), "gradient_steps must be -1"),
        (lambda v: v["ddpg"].update(learning_starts=-5), "learning_starts must be a non-negative integer"),
        (lambda v: v["ddpg"].update(buffer_size=128), "batch_size (256) exceeds ddpg.buffer_size"),
        (lambda v: v["ddpg"].update(action_noise_std="a lot"), "action_noise_std must be a finite number"),
        (lambda v: v["network"].update(hidden_dims=[]), "hidden_dims must be a non-empty list"),
        (lambda v: v["network"].update(encoder_stride=7), "do not divide by the encoder stride 7"),
        (lambda v: v["network"].update(activation="sparkle"), "network: activation"),
        (lambda v: v["network"].update(range_max_m=10.0), "range_max_m is the lidar range"),
        (lambda v: v["network"].update(distribution_cfg={}), "network: unknown setting 'distribution_cfg'"),
        (lambda v: v["env"].update(randomization="chaos"), "unknown randomization preset"),
    ],
)
def test_bad_values_are_one_line_user_errors(tmp_path, change, message):
    with pytest.raises(UserError) as info:
        load_training_preset(_preset(tmp_path, change))
    assert message in str(info.value) and "\n" not in str(info.value)


@pytest.mark.parametrize(
    "preset, change, message",
    [
        ("sac_binary", lambda v: v["sac"].update(ent_coef="lots"), "sac: ent_coef must be auto or a positive number"),
        ("sac_binary", lambda v: v["sac"].update(ent_coef=0), "ent_coef must be auto or a positive number, got 0"),
        ("sac_binary", lambda v: v["sac"].update(target_entropy=None), "target_entropy must be auto or a finite"),
        ("sac_binary", lambda v: v["sac"].update(action_noise_std=0.1), "sac: unknown setting 'action_noise_std'"),
        ("td3_binary", lambda v: v["td3"].pop("policy_delay"), "td3: missing setting 'policy_delay'"),
        ("td3_binary", lambda v: v["td3"].update(policy_delay=0), "policy_delay must be a positive integer"),
        ("td3_binary", lambda v: v["td3"].update(target_noise_clip=-1), "target_noise_clip must be >= 0"),
        ("td3_binary", lambda v: v["td3"].update(buffer_size=100), "td3.batch_size (256) exceeds td3.buffer_size"),
    ],
)
def test_td3_and_sac_settings_are_checked_with_one_line_errors(tmp_path, preset, change, message):
    with pytest.raises(UserError) as info:
        load_training_preset(_preset(tmp_path, change, preset))
    assert message in str(info.value) and "\n" not in str(info.value)


def test_each_algorithm_refuses_the_other_s_budget():
    with pytest.raises(UserError, match="ddpg_binary is a ddpg preset: its budget is minutes, not iterations"):
        load_training_preset("ddpg_binary", iterations=3)
    with pytest.raises(UserError, match="binary is a ppo preset: its budget is iterations, not minutes"):
        load_training_preset("binary", minutes=3)
    with pytest.raises(UserError, match="sac_binary is a sac preset: its budget is minutes, not iterations"):
        load_training_preset("sac_binary", iterations=3)


@pytest.mark.parametrize(
    "args, message",
    [
        (["--preset", "ddpg_binary", "--checkpoint-every", "5"], "--checkpoint-every counts PPO iterations"),
        (["--preset", "ddpg_binary", "--iterations", "5"], "its budget is minutes, not iterations"),
        (["--preset", "binary", "--checkpoint-minutes", "5"], "--checkpoint-minutes is for off-policy"),
        (["--preset", "binary", "--minutes", "5"], "its budget is iterations, not minutes"),
        (["--preset", "ddpg_binary", "--minutes", "-1"], "--minutes"),
        (["--preset", "sac_binary", "--processes", "2"], "the sac baseline steps its environments in one process"),
        (["--preset", "binary", "--env-steps", "5000"], "--env-steps is for off-policy"),
        (["--preset", "td3_binary", "--env-steps", "0"], "--env-steps"),
    ],
)
def test_the_train_command_refuses_the_other_algorithm_s_options(tmp_path, capsys, args, message):
    code = None
    try:
        code = main(["train", *args, "--out", str(tmp_path / "run")])
    except SystemExit as exit_:  # argparse's own refusals
        code = exit_.code
    err = capsys.readouterr().err.strip()
    assert code == 2 and message in err and len(err.splitlines()) == 1
    assert not (tmp_path / "run").exists()


def test_nothing_but_the_off_policy_trainer_imports_stable_baselines3():
    """The simulation package, the deploy side and the PPO side import and run with SB3 unimportable."""
    code = (
        "import sys\n"
        "class Block:\n"
        "    def find_spec(self, name, path=None, target=None):\n"
        "        if name.split('.')[0] == 'stable_baselines3':\n"
        "            raise ImportError('blocked')\n"
        "sys.meta_path.insert(0, Block())\n"
        "import warehouse_mj, warehouse_mj.cli, warehouse_mj.deploy, warehouse_mj.env.batched\n"
        "import warehouse_mj.evaluation.runner, warehouse_mj.policies\n"
        "import warehouse_mj_train.cli, warehouse_mj_train.trainer, warehouse_mj_train.export\n"
        "import warehouse_mj_train.checkpoint, warehouse_mj_train.bench, warehouse_mj_train.off_policy_settings\n"
        "from warehouse_mj_train.presets import load_training_preset\n"
        "for name in ('ddpg_binary', 'td3_binary', 'sac_binary', 'binary'): load_training_preset(name)\n"
        "assert not [m for m in sys.modules if m.startswith('stable_baselines3')]\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
