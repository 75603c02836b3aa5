"""The number rules every configuration shares: one-line errors naming the source and the field."""

from __future__ import annotations

import numpy as np
import pytest

from warehouse_mj import validation
from warehouse_mj.errors import UserError


@pytest.mark.parametrize("value", [True, False, np.bool_(True), "1", None, [1.0], float("nan"), float("inf"), -np.inf])
def test_bools_strings_and_non_finite_values_are_not_numbers(value):
    with pytest.raises(UserError, match=r"^my\.yaml: alpha must be a finite number, got ") as info:
        validation.finite_number(value, "alpha", "my.yaml")
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("value", [0, 2, -3.5, np.float32(1.5), np.int64(7)])
def test_numbers_come_back_as_floats(value):
    result = validation.finite_number(value, "alpha", "my.yaml")
    assert result == float(value) and type(result) is float


@pytest.mark.parametrize(
    ("value", "bounds", "rule"),
    [
        (0.0, {"low": 0.0, "low_open": True}, "must be positive"),
        (-1, {"low": 0.0}, "must be >= 0"),
        (1, {"low": 1.0, "low_open": True}, "must be > 1"),
        (0.5, {"low": 1.0}, "must be >= 1"),
        (0.95, {"high": 0.9}, "must be <= 0.9"),
        (0.9, {"high": 0.9, "high_open": True}, "must be < 0.9"),
        (11, {"low": 0.0, "high": 10.0, "low_open": True}, "must be <= 10"),
    ],
)
def test_bounds_name_the_side_crossed(value, bounds, rule):
    with pytest.raises(UserError, match=f"^PeopleConfig: speed_mps {rule}, got {value!r}$"):
        validation.bounded(value, "speed_mps", "PeopleConfig", **bounds)


def test_bounds_are_closed_unless_open():
    assert validation.bounded(0, "x", "s", low=0.0, high=1.0) == 0.0
    assert validation.bounded(1, "x", "s", low=0.0, high=1.0) == 1.0
    assert validation.positive(1e-9, "x", "s") == 1e-9
    assert validation.non_negative(0, "x", "s") == 0.0
    with pytest.raises(UserError, match="x must be positive"):
        validation.positive(0, "x", "s")


@pytest.mark.parametrize(
    ("value", "minimum", "kind"),
    [
        (-1, 0, "a non-negative integer"),
        (0, 1, "a positive integer"),
        (2, 3, "an integer >= 3"),
        (1.0, 0, "a non-negative integer"),
        (True, 0, "a non-negative integer"),
        ("3", 0, "a non-negative integer"),
    ],
)
def test_counts_are_integers_never_bools_or_floats(value, minimum, kind):
    with pytest.raises(UserError, match=f"^cfg: people must be {kind}, got "):
        validation.count(value, "people", "cfg", minimum)
    assert not validation.is_count(value, minimum)


def test_counts_accept_numpy_integers():
    assert validation.count(np.int64(4), "people", "cfg") == 4
    assert validation.is_count(np.int32(0))


def test_pairs_are_two_bounded_numbers_in_order():
    assert validation.number_pair([0.5, 1.5], "speed", "cfg", low=0.0, low_open=True) == (0.5, 1.5)
    assert validation.number_pair((1, 1), "speed", "cfg") == (1.0, 1.0)
    for pair, rule in (
        ([1, 2, 3], r"a \[low, high\] pair"),
        ("ab", r"a \[low, high\] pair"),
        (1.0, r"a \[low, high\] pair"),
        ([1.2, 0.8], "ordered, low <= high"),
        ([0.0, 1.0], "positive"),
        ([0.5, "x"], "a finite number"),
    ):
        with pytest.raises(UserError, match=f"^cfg: speed must be {rule}"):
            validation.number_pair(pair, "speed", "cfg", low=0.0, low_open=True)


def test_the_subject_is_whatever_is_given_and_the_value_stays_on_one_line():
    with pytest.raises(UserError, match=r"^people must be a non-negative integer, got -1$"):
        validation.count(-1, "people")
    with pytest.raises(UserError, match=r"^must be positive, got -2$"):
        validation.positive(-2)
    with pytest.raises(UserError) as info:
        validation.finite_number("line one\nline two" * 20, "alpha", "my.yaml")
    assert "\n" not in str(info.value) and len(str(info.value)) < 140


def test_unknown_keys_are_refused_by_name_with_the_known_ones():
    validation.refuse_unknown_keys({"alpha": 1, "beta": 2}, ("alpha", "beta"), "penalty", "my.yaml")
    with pytest.raises(UserError) as caught:
        validation.refuse_unknown_keys({"alpha": 1, "zeta": 2, "gamma": 3}, ("alpha", "beta"), "penalty", "my.yaml")
    # the first unknown key in sorted order, so the message is the same on every run
    assert str(caught.value) == "my.yaml: unknown penalty setting 'gamma'; known: alpha, beta"
    with pytest.raises(UserError, match=r"^src: unknown x setting 3; known: a$"):
        validation.refuse_unknown_keys({3: 0}, ["a"], "x", "src")  # YAML may give a non-string key
