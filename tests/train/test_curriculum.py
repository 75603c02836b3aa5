"""The density curriculum: its settings, its gate, and the trainer moving from stage to stage and resuming at one."""

from __future__ import annotations

import json

import numpy as np
import pytest

from warehouse_mj.errors import UserError
from warehouse_mj_train import settings as run_settings
from warehouse_mj_train.curriculum import CurriculumGate, DensityCurriculum
from warehouse_mj_train.presets import load_training_preset
from warehouse_mj_train.runlog import RunLogger
from warehouse_mj_train.trainer import Trainer

ENV = {"density": "high"}


def _episodes(successes: int, failures: int) -> list[dict]:
    return [{"outcome": "success"}] * successes + [{"outcome": "collision"}] * failures


def test_the_shipped_preset_climbs_to_its_own_density():
    settings = load_training_preset("near_miss_curriculum")
    curriculum = DensityCurriculum.from_dict(settings["curriculum"], settings["env"], "preset")
    assert curriculum.densities == ("low", "medium", "high") == (*curriculum.densities[:2], settings["env"]["density"])
    near_miss = load_training_preset("near_miss")
    assert {k: v for k, v in settings.items() if k not in ("curriculum", "preset", "description")} == {
        k: v for k, v in near_miss.items() if k not in ("preset", "description")
    }


@pytest.mark.parametrize(
    ("block", "env", "message"),
    [
        ("low", ENV, "must be a mapping"),
        ({"densities": ["low", "high"], "gate": 0.5}, ENV, "unknown curriculum setting 'gate'"),
        ({"densities": ["high"]}, ENV, "two or more densities"),
        ({"densities": ["low", "busy"]}, ENV, "unknown density 'busy'"),
        ({"densities": ["medium", "low", "high"]}, ENV, "must rise"),
        ({"densities": ["low", "low", "high"]}, ENV, "must rise"),
        ({"densities": ["low", "medium"]}, ENV, r"must end at the run's env.density \(high\)"),
        ({"densities": ["low", "high"]}, {"density": "high", "people": 3}, "env.people set"),
        ({"densities": ["low", "high"], "success_gate": 0.0}, ENV, r"success_gate must be a share in \(0, 1\]"),
        ({"densities": ["low", "high"], "success_gate": 1.5}, ENV, "success_gate"),
        ({"densities": ["low", "high"], "success_gate": True}, ENV, "success_gate"),
        ({"densities": ["low", "high"], "window": 0}, ENV, "window must be a positive integer"),
    ],
)
def test_a_bad_curriculum_is_refused_in_one_line(block, env, message):
    with pytest.raises(UserError, match=message) as caught:
        DensityCurriculum.from_dict(block, env, "preset.yaml")
    assert "\n" not in str(caught.value)


def test_the_settings_check_the_curriculum_before_a_run_starts():
    settings = load_training_preset("near_miss")
    settings["curriculum"] = {"densities": ["low", "medium"]}
    with pytest.raises(UserError, match=r"must end at the run's env\.density"):
        run_settings.validate(settings, "test settings")


def test_the_gate_opens_on_the_stage_s_own_window_and_never_past_the_last_stage():
    gate = CurriculumGate(DensityCurriculum(("low", "medium", "high"), success_gate=0.6, window=10))
    assert gate.density == "low" and gate.success is None
    assert not gate.record(_episodes(9, 0))  # nine of ten episodes: the window is not full yet
    assert gate.record(_episodes(0, 1)) and gate.success == pytest.approx(0.9)
    gate.advance()
    assert gate.density == "medium" and gate.success is None  # the new stage counts its own episodes
    assert not gate.record(_episodes(5, 5))  # 50% < 60%
    assert not gate.record(_episodes(5, 0))  # the last ten: five failures, five successes
    assert gate.record(_episodes(1, 0))  # the last ten: four failures, six successes
    gate.advance()
    assert gate.density == "high"
    assert not gate.record(_episodes(20, 0))  # the last stage lasts to the end of the run
    with pytest.raises(RuntimeError):
        gate.advance()
    with pytest.raises(UserError, match="stage 3"):
        CurriculumGate(gate.curriculum, 3)


def _settings() -> dict:
    """near_miss_curriculum on a small layout, 4 envs, 8-step rollouts, 1 s episodes."""
    settings = load_training_preset("near_miss_curriculum", envs=4)
    settings["env"].update(layout_preset="small", layout_seeds=[3], timeout_base_s=1.0, timeout_speed_fraction=100.0)
    settings.update(rollout_steps=8, iterations=3, torch_threads=1)
    settings["ppo"]["num_mini_batches"] = 2
    return run_settings.validate(settings, "test settings")


def test_the_trainer_moves_to_the_next_density_when_the_gate_opens_and_resumes_there(tmp_path, monkeypatch):
    settings = _settings()
    run = tmp_path / "run"
    trainer = Trainer(settings, run)
    try:
        batch = trainer.env.env
        assert batch.config.density == "low"
        low_people = batch.scene_summary()["people"]
        # the gate opens after the first iteration (an untrained policy succeeds too rarely to open it)
        opened = iter([True, False, False])
        monkeypatch.setattr(trainer.curriculum, "record", lambda episodes: next(opened))
        first = trainer.iteration(0)
        assert first.curriculum_stage == 0  # the iteration trained at low; the next one at medium
        assert trainer.curriculum.density == "medium" and trainer.env.env.config.density == "medium"
        assert trainer.env.env is not batch and trainer.env.env.scene_summary()["people"] > low_people
        started = trainer.episodes_started
        np.testing.assert_array_equal(trainer.env.env.state().episode_index, np.arange(started - 4, started))
        assert trainer.iteration(1).curriculum_stage == 1
        trainer.save(1)
    finally:
        trainer.close()
    resumed = Trainer(settings, run, resume=True)
    log = RunLogger(run, resumed.start_iteration)
    try:
        assert resumed.curriculum.stage == 1 and resumed.env.env.config.density == "medium"
        resumed.train(3, checkpoint_every=1, export=False, on_iteration=lambda stats, t: log.log(stats, t.rolling()))
    finally:
        log.close()
        resumed.close()
    (line,) = [json.loads(text) for text in (run / "progress.jsonl").read_text().splitlines()]
    assert line["iteration"] == 3 and line["curriculum/stage"] == 1
