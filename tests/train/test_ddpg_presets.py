"""The DDPG baseline's preset: what it shares with the binary PPO, one-line refusals, and no SB3 where none belongs."""

from __future__ import annotations

import subprocess
import sys

import pytest
import yaml

from warehouse_mj.cli import main
from warehouse_mj.errors import UserError
from warehouse_mj_train.presets import PRESETS_DIR, TRAINING, load_training_preset
from warehouse_mj_train.settings import fingerprint


def _preset(tmp_path, change) -> str:
    values = yaml.safe_load((PRESETS_DIR / "ddpg_binary.yaml").read_text())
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


def test_the_budget_and_checkpoint_interval_may_change_on_resume_and_nothing_else():
    base = load_training_preset("ddpg_binary")
    assert load_training_preset("ddpg_binary", minutes=1.5)["minutes"] == 1.5
    assert fingerprint(base) == fingerprint({**base, "minutes": 5, "env_steps": 10**7, "checkpoint_minutes": 1})
    assert fingerprint(base) != fingerprint(load_training_preset("ddpg_binary", envs=8))


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda v: v.update(surprise=1), "unknown setting 'surprise' for a ddpg preset"),
        (lambda v: v.update(algorithm="sac"), "algorithm must be one of ppo, ddpg, got 'sac'"),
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


def test_each_algorithm_refuses_the_other_s_budget():
    with pytest.raises(UserError, match="ddpg_binary is a ddpg preset: its budget is minutes, not iterations"):
        load_training_preset("ddpg_binary", iterations=3)
    with pytest.raises(UserError, match="binary is a ppo preset: its budget is iterations, not minutes"):
        load_training_preset("binary", minutes=3)


@pytest.mark.parametrize(
    "args, message",
    [
        (["--preset", "ddpg_binary", "--checkpoint-every", "5"], "--checkpoint-every counts PPO iterations"),
        (["--preset", "ddpg_binary", "--iterations", "5"], "its budget is minutes, not iterations"),
        (["--preset", "binary", "--checkpoint-minutes", "5"], "--checkpoint-minutes is for ddpg presets"),
        (["--preset", "binary", "--minutes", "5"], "its budget is iterations, not minutes"),
        (["--preset", "ddpg_binary", "--minutes", "-1"], "--minutes"),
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


def test_nothing_but_the_ddpg_trainer_imports_stable_baselines3():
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
        "import warehouse_mj_train.checkpoint, warehouse_mj_train.bench, warehouse_mj_train.ddpg_settings\n"
        "from warehouse_mj_train.presets import load_training_preset\n"
        "load_training_preset('ddpg_binary'); load_training_preset('binary')\n"
        "assert not [m for m in sys.modules if m.startswith('stable_baselines3')]\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
