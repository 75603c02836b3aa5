"""``bench --train`` reports the environment alone in the training configuration beside training (issue 21)."""

from __future__ import annotations

import statistics

import yaml

from warehouse_mj_train.bench import run_train_bench
from warehouse_mj_train.presets import PRESETS_DIR


def test_the_training_benchmark_sets_training_against_the_environment_alone(tmp_path):
    values = yaml.safe_load((PRESETS_DIR / "near_miss.yaml").read_text())
    values["env"].update(layout_preset="small", layout_seeds=[3, 4])
    values.update(rollout_steps=8, torch_threads=1)
    values["ppo"]["num_mini_batches"] = 2
    preset = tmp_path / "small.yaml"
    preset.write_text(yaml.safe_dump(values))
    result = run_train_bench(str(preset), envs=4, iterations=3)
    for key in ("env_alone_steps_per_s", "env_alone_random_steps_per_s", "env_in_training_steps_per_s",
                "train_env_steps_per_s"):  # fmt: skip
        assert result[key] > 0, key
    assert len(result["train_ratio_per_iteration"]) == 3
    assert result["train_ratio"] == round(statistics.median(result["train_ratio_per_iteration"]), 3)
    # end to end includes the update and inference, so it is slower than stepping inside training
    assert result["train_env_steps_per_s"] < result["env_in_training_steps_per_s"]
    seconds = result["seconds_per_iteration"]
    assert seconds["env_step"] < seconds["collect"] < seconds["total"]
    assert result["settings"]["layout_seeds"] == [3, 4] and result["settings"]["env_steps_per_iteration"] == 32
