# Near-miss preset "day_shift": cautious, for floors with people about. Wider buffer, longer
# reaction time and time-to-collision horizon, a stronger and slower-decaying penalty.
# Keys are NearMissConfig fields; distances are clearances in metres; times in seconds.
alpha: 1.5            # penalty at zero clearance (reward units)
beta_per_m: 2.0       # decay of the penalty with clearance, 1/m
reaction_time_s: 0.4  # lidar period + control and actuation latency
buffer_m: 0.5         # operator's buffer (ISO 13855 C, scanner tolerance zones)
ttc_limit_s: 3.0      # penalty also active while time to collision is below this
