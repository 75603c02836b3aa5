"""The lever presets committed under results/levers/ load through the one preset loader, so the commands
of results/README.md that name them still run."""

from __future__ import annotations

from pathlib import Path

import pytest

from warehouse_mj_train.presets import load_training_preset

LEVERS = sorted((Path(__file__).resolve().parent.parent / "results" / "levers").glob("*.yaml"))


def test_there_are_lever_presets():
    assert len(LEVERS) >= 6


@pytest.mark.parametrize("path", LEVERS, ids=lambda p: p.stem)
def test_every_lever_preset_loads(path):
    settings = load_training_preset(str(path))
    assert settings["preset"] == path.stem
    # each repeats its run: the adaptive levers steer the step, every other lever ran at the fixed 1e-3
    assert settings["ppo"]["schedule"] == ("adaptive" if path.stem.endswith("_adaptive") else "fixed")
