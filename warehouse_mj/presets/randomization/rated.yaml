# rated: the robot as it is specified (the <custom> numerics of assets/robots/diffbot/diffbot.xml,
# README "Specified conditions"), the training preset of issue 23. ISO 3691-4 asks a driverless
# truck to stop within its detection range "in the worst condition (speed, friction, floor,
# gradient, rated load)"; so every drive term spans what the specification allows, up to its
# worst end, and a quarter of the episodes (adverse) draw the drive terms together from the worst
# fifth of their ranges: drawn independently, a slippery floor, a full load, weak motors and long
# delays almost never meet. tests/test_randomization.py checks every bound below against the
# robot's numerics, so the two cannot drift apart.
#
# The lidar's wear is not in a specification: noise and dropout keep sim2real's ranges (a safety
# scanner's 1-3 cm range noise and a few lost beams).
lidar_noise_std_m: [0.0, 0.03]
lidar_dropout_fraction: [0.0, 0.05]
# lidar_latency_budget_ms: a 10 Hz scan's newest return is up to one period old when it is
# published, plus transfer and filtering.
lidar_latency_ms: [0, 120]
# actuation_latency_budget_ms: the motor controllers' loop, the bus and the current's rise.
actuation_latency_ms: [0, 80]
# min_floor_friction_scale: down to sealed concrete with dust or damp (tyre friction 0.4 against
# the dry floor's 0.8), up to a clean, grippy floor.
floor_friction_scale: [0.5, 1.25]
# the build's spread of the chassis mass, and 0 to rated_payload_kg of load.
mass_scale: [0.9, 1.1]
payload_kg: [0.0, 50.0]
# min_motor_strength_scale: the wheel torque at an end-of-discharge battery and hot windings; up
# to a fresh, cool drive a little above nominal.
motor_strength_scale: [0.8, 1.1]
# tyre wear and inflation: 2% either way.
wheel_radius_error: [-0.02, 0.02]
adverse:
  share: 0.25
  end: 0.2
  terms: [lidar_latency_ms, actuation_latency_ms, floor_friction_scale, mass_scale, payload_kg, motor_strength_scale]
