"""The privileged group's pure functions: the robot frame, the nearest slots, the layout of the vector."""

from __future__ import annotations

import numpy as np
import pytest

from warehouse_mj.privileged import (
    AGV_AHEAD_S,
    AGV_SLOTS,
    DEBRIS_SLOTS,
    DRAW_TERMS,
    PEOPLE_SLOTS,
    PRIVILEGED_DIM,
    PRIVILEGED_FIELDS,
    nearest_slots,
    privileged_features,
    to_robot_frame,
)


def test_to_robot_frame_puts_a_point_ahead_on_plus_x_and_to_the_left_on_plus_y():
    yaw = np.array([np.pi / 2])  # facing +y in the world
    ahead_left = np.array([[[0.0, 2.0], [-1.0, 0.0]]])  # 2 m ahead, 1 m to the left
    np.testing.assert_allclose(to_robot_frame(ahead_left, yaw), [[[2.0, 0.0], [0.0, 1.0]]], atol=1e-12)


def test_nearest_slots_orders_by_distance_skips_absent_items_and_leaves_spare_slots_empty():
    rel = np.array([[[5.0, 0.0], [1.0, 0.0], [0.5, 0.0]]])
    present = np.array([[True, True, False]])
    order, filled = nearest_slots(rel, present, 4)
    assert order[0, :2].tolist() == [1, 0]
    assert filled[0].tolist() == [True, True, False, False]
    order, filled = nearest_slots(np.zeros((2, 0, 2)), np.zeros((2, 0), dtype=bool), 2)
    assert order.shape == (2, 2) and not filled.any()


def _features(**changes):
    n = 1
    values = dict(
        robot_xy=np.array([[10.0, 0.0]]),
        robot_yaw_rad=np.array([0.0]),
        robot_velocity_xy=np.array([[0.0, 1.0]]),  # sliding sideways to the left
        robot_yaw_rate_radps=np.array([0.3]),
        people_xy=np.array([[[13.0, 0.0], [11.0, 1.0]]]),
        people_velocity_xy=np.array([[[0.0, 0.0], [-1.0, 0.0]]]),
        people_attentive=np.array([[True, False]]),
        people_noticed=np.array([[False, False]]),
        agv_xy=np.zeros((n, 0, 2)),
        agv_velocity_xy=np.zeros((n, 0, 2)),
        agv_yaw_rad=np.zeros((n, 0)),
        agv_ahead_xy=np.zeros((n, 0, len(AGV_AHEAD_S), 2)),
        debris_xy=np.array([[[0.0, 0.0], [10.0, 3.0]]]),
        debris_present=np.array([[False, True]]),
        draws=np.arange(len(DRAW_TERMS), dtype=float)[None, :],
        clearance_m=np.array([9.0]),
    )
    values.update(changes)
    return dict(zip(PRIVILEGED_FIELDS, privileged_features(**values)[0].tolist(), strict=True))


def test_the_vector_has_the_named_layout_and_its_values_mean_what_the_names_say():
    agv_features = 7 + 2 * len(AGV_AHEAD_S)
    slot_dims = 7 * PEOPLE_SLOTS + agv_features * AGV_SLOTS + 3 * DEBRIS_SLOTS
    assert PRIVILEGED_DIM == len(PRIVILEGED_FIELDS) == slot_dims + 3 + len(DRAW_TERMS) + 1
    f = _features()
    # the nearest person first: 1 m ahead, 1 m to the left, walking backwards towards the robot
    assert (f["person0_x_m"], f["person0_y_m"], f["person0_vx_mps"], f["person0_present"]) == (1.0, 1.0, -1.0, 1.0)
    assert (f["person1_x_m"], f["person1_attentive"]) == (3.0, 1.0)
    assert f["person2_present"] == 0.0 and f["person2_x_m"] == 0.0  # fewer people than slots
    assert all(f[f"agv{k}_present"] == 0.0 for k in range(AGV_SLOTS))
    assert (f["debris0_y_m"], f["debris0_present"], f["debris1_present"]) == (3.0, 1.0, 0.0)  # parked slot left out
    assert (f["robot_forward_mps"], f["robot_lateral_mps"]) == pytest.approx((0.0, 1.0))
    assert f["robot_yaw_rate_radps"] == pytest.approx(0.3)
    assert [f[f"draw_{t}"] for t in DRAW_TERMS] == list(range(len(DRAW_TERMS)))
    assert f["clearance_m"] == 5.0  # capped at the clearance sensors' reach


def test_an_agv_s_heading_is_given_in_the_robot_frame():
    f = _features(
        robot_yaw_rad=np.array([np.pi / 2]),
        agv_xy=np.array([[[10.0, 4.0]]]),
        agv_velocity_xy=np.array([[[1.0, 0.0]]]),
        agv_yaw_rad=np.array([[0.0]]),  # driving along world +x: to the robot's right
        agv_ahead_xy=np.array([[[[11.0, 4.0], [11.5, 4.5], [11.5, 5.5]]]]),  # then turning left (world +y)
    )
    assert (f["agv0_x_m"], f["agv0_y_m"]) == pytest.approx((4.0, 0.0))
    assert (f["agv0_vx_mps"], f["agv0_vy_mps"]) == pytest.approx((0.0, -1.0))
    assert (f["agv0_heading_cos"], f["agv0_heading_sin"]) == pytest.approx((0.0, -1.0))
    # its way ahead, robot frame: world +x is the robot's -y, world +y its +x
    assert (f["agv0_ahead1s_x_m"], f["agv0_ahead1s_y_m"]) == pytest.approx((4.0, -1.0))
    assert (f["agv0_ahead3s_x_m"], f["agv0_ahead3s_y_m"]) == pytest.approx((5.5, -1.5))
