# rated_corner: the rated preset (warehouse_mj/presets/randomization/rated.yaml) with every episode at its
# adverse corner (share 1.0): the worst fifth of every drive term together. Issue 23 chose among draws of
# the anchored recipe by it, on the training layouts (results/issue23/draws.md); tests/test_result_presets.py
# keeps its ranges equal to rated's.
lidar_noise_std_m: [0.0, 0.03]
lidar_dropout_fraction: [0.0, 0.05]
lidar_latency_ms: [0, 120]
actuation_latency_ms: [0, 80]
floor_friction_scale: [0.5, 1.25]
mass_scale: [0.9, 1.1]
payload_kg: [0.0, 50.0]
motor_strength_scale: [0.8, 1.1]
wheel_radius_error: [-0.02, 0.02]
adverse:
  share: 1.0
  end: 0.2
  terms: [lidar_latency_ms, actuation_latency_ms, floor_friction_scale, mass_scale, payload_kg, motor_strength_scale]
