# Near-miss preset "night_shift": tight and efficient, for floors with few or no people. Narrow
# buffer, short time-to-collision horizon, a weaker penalty that fades fast with clearance.
# Keys are NearMissConfig fields; distances are clearances in metres; times in seconds.
alpha: 0.7            # penalty at zero clearance (reward units)
beta_per_m: 5.0       # decay of the penalty with clearance, 1/m
reaction_time_s: 0.25 # lidar period + control and actuation latency
buffer_m: 0.15        # operator's buffer (ISO 13855 C, scanner tolerance zones)
ttc_limit_s: 1.5      # penalty also active while time to collision is below this
