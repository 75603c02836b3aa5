"""The presets committed under results/ (the levers' training presets, issue 23's corner randomization) load
through the one preset loaders, so the commands of results/ that name them still run."""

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


def test_the_adverse_corner_preset_is_rated_at_its_corner():
    """results/issue23/rated_corner.yaml copies rated's ranges (issue 23 chose by it): they must not drift apart."""
    from warehouse_mj.randomization import RandomizationPreset

    corner = RandomizationPreset.load(
        str(Path(__file__).resolve().parent.parent / "results" / "issue23" / "rated_corner.yaml")
    )
    rated = RandomizationPreset.load("rated")
    assert corner.ranges == rated.ranges
    assert corner.adverse.share == 1.0
    assert (corner.adverse.end, corner.adverse.terms) == (rated.adverse.end, rated.adverse.terms)
