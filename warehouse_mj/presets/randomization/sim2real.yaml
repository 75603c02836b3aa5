# sim2real: wide ranges, drawn anew every episode, so that a policy trained here does not rely on
# any one value of what differs between simulation and the real robot (ISO 3691-4 asks the
# brakes to work in the worst case of speed, friction and load: friction and payload cover it).
lidar_noise_std_m: [0.0, 0.03]
lidar_dropout_fraction: [0.0, 0.05]
lidar_latency_ms: [0, 80]
actuation_latency_ms: [0, 80]
floor_friction_scale: [0.6, 1.25]
mass_scale: [0.9, 1.1]
payload_kg: [0.0, 40.0]
motor_strength_scale: [0.8, 1.1]
wheel_radius_error: [-0.02, 0.02]
