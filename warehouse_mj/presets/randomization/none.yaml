# none: the robot exactly as modelled, a perfect lidar, no latency. For debugging and ablations.
lidar_noise_std_m: 0.0
lidar_dropout_fraction: 0.0
lidar_latency_ms: 0
actuation_latency_ms: 0
floor_friction_scale: 1.0
mass_scale: 1.0
payload_kg: 0.0
motor_strength_scale: 1.0
wheel_radius_error: 0.0
