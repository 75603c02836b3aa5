# reality_gap: an evaluation-only stress test, beyond every training preset on each term: a worn
# lidar (noisier, more lost beams, slower), a slow drive loop, a slippery floor, a heavy payload,
# weak motors and mismatched tyres. Compare against the nominal evaluation (eval --compare).
lidar_noise_std_m: [0.04, 0.06]
lidar_dropout_fraction: [0.08, 0.12]
lidar_latency_ms: [100, 150]
actuation_latency_ms: [100, 150]
floor_friction_scale: [0.45, 0.55]
mass_scale: [1.15, 1.25]
payload_kg: [60.0, 80.0]
motor_strength_scale: [0.65, 0.75]
wheel_radius_error: [-0.03, 0.03]
