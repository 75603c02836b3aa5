from __future__ import annotations

from types import SimpleNamespace

import pytest

from warehouse_mj.errors import UserError
from warehouse_mj.layout import PRESETS, generate_layout
from warehouse_mj.obstacles.density import DENSITIES, ObstacleCounts, obstacle_counts


@pytest.fixture(scope="module")
def layouts(robot):
    return {name: generate_layout(PRESETS[name], 3, robot, preset=name) for name in PRESETS}


def _fake(area_m2: float, tracks: int, aisles: int):
    return SimpleNamespace(
        name="fake",
        tracks=(None,) * tracks,
        aisles=tuple(SimpleNamespace(kind="aisle") for _ in range(aisles)) + (SimpleNamespace(kind="cross_aisle"),) * 3,
        free_floor_area_m2=lambda: area_m2,
    )


def test_the_table():
    assert list(DENSITIES) == ["none", "low", "medium", "high"]
    assert all(name == row.name for name, row in DENSITIES.items())
    assert DENSITIES["high"].people_per_100m2 >= 2.0
    rates = [row.people_per_100m2 for row in DENSITIES.values()]
    assert rates == sorted(rates)
    fractions = [row.debris_aisle_fraction for row in DENSITIES.values()]
    assert fractions == sorted(fractions)


def test_counts_scale_with_the_layout(layouts):
    for layout in layouts.values():
        area = layout.free_floor_area_m2()
        aisles = sum(a.kind == "aisle" for a in layout.aisles)
        tracks = len(layout.tracks)
        assert obstacle_counts(layout, "none") == ObstacleCounts(0, (0,) * tracks, 0)
        low = obstacle_counts(layout, "low")
        assert low.people == round(0.5 * area / 100) and low.agvs_per_track == (1,) + (0,) * (tracks - 1)
        medium = obstacle_counts(layout, "medium")
        assert medium.agvs_per_track == (1,) * tracks and medium.debris == round(0.2 * aisles)
        high = obstacle_counts(layout, "high")
        assert high.people >= 2.0 * area / 100 - 0.5
        assert high.agvs_per_track == (2,) + (1,) * (tracks - 1) and high.agvs == tracks + 1
        assert high.debris == round(0.34 * aisles)
    assert obstacle_counts(layouts["medium"], "high").people == 14
    assert obstacle_counts(layouts["medium"], "high").agvs == 3


def test_rounding_is_to_the_nearest_with_halves_up():
    assert obstacle_counts(_fake(250.0, 1, 5), "low").people == 1  # 1.25
    assert obstacle_counts(_fake(300.0, 1, 5), "low").people == 2  # 1.5
    assert obstacle_counts(_fake(500.0, 1, 5), "low").people == 3  # 2.5: up, where round() gives 2
    assert obstacle_counts(_fake(100.0, 1, 5), "low").debris == 1  # 0.5 of an aisle rounds up
    assert obstacle_counts(_fake(100.0, 1, 4), "low").debris == 0  # 0.4


def test_explicit_counts_override():
    layout = _fake(1000.0, 3, 10)
    counts = obstacle_counts(layout, "high", people=0, agvs=5, debris=2)
    assert counts == ObstacleCounts(0, (2, 2, 1), 2)
    assert obstacle_counts(layout, "none", agvs=1).agvs_per_track == (1, 0, 0)
    assert obstacle_counts(layout, "none", agvs=0).agvs_per_track == (0, 0, 0)
    assert obstacle_counts(layout, "low", people=7).people == 7
    assert obstacle_counts(layout, "low", people=7).agvs_per_track == (1, 0, 0)


def test_bad_requests_are_one_line_user_errors():
    layout = _fake(1000.0, 2, 10)
    with pytest.raises(UserError, match="none, low, medium, high") as info:
        obstacle_counts(layout, "crowded")
    assert "\n" not in str(info.value)
    for kwargs in ({"people": -1}, {"agvs": -2}, {"debris": -1}, {"people": 1.5}, {"agvs": True}):
        with pytest.raises(UserError, match="non-negative integer"):
            obstacle_counts(layout, "low", **kwargs)
    with pytest.raises(UserError, match="no AGV tracks"):
        obstacle_counts(_fake(100.0, 0, 2), "low", agvs=1)
    assert obstacle_counts(_fake(100.0, 0, 2), "high").agvs_per_track == ()
