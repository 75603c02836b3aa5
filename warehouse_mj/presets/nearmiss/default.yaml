# Near-miss preset "default": the balanced setting for training and evaluation when no shift
# profile is asked for. Keys are NearMissConfig fields; distances are clearances (robot footprint
# to obstacle surface), in metres; times in seconds.
alpha: 1.0            # penalty at zero clearance (reward units)
beta_per_m: 3.0       # decay of the penalty with clearance, 1/m
reaction_time_s: 0.3  # lidar period + control and actuation latency
buffer_m: 0.3         # operator's buffer (ISO 13855 C, scanner tolerance zones)
ttc_limit_s: 2.0      # penalty also active while time to collision is below this
