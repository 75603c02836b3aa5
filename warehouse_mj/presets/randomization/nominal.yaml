# nominal: the real robot as specified, with the imperfections of a typical safety lidar and
# drive (about 1 cm range noise, a few lost beams, 20 ms delays) and small spreads around them.
lidar_noise_std_m: [0.005, 0.015]
lidar_dropout_fraction: [0.0, 0.01]
lidar_latency_ms: [10, 30]
actuation_latency_ms: [10, 30]
floor_friction_scale: [0.9, 1.1]
mass_scale: [0.98, 1.02]
payload_kg: [0.0, 10.0]
motor_strength_scale: [0.95, 1.05]
wheel_radius_error: [-0.005, 0.005]
