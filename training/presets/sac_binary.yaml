# sac_binary: Stable-Baselines3's SAC in ddpg_binary's place, every shared setting ddpg_binary's. SAC
# explores by a stochastic policy whose entropy it keeps near a target (the coefficient learned), with
# TD3's twin critics: the other off-policy answer to DDPG's brittleness. Issue 22 asks, if DDPG stays
# below 50% success, whether the library's TD3 and SAC do better on the same experience.
# Copy this file and edit it to make your own preset: warehouse-mj train --preset my_preset.yaml
description: binary-reward SAC (Stable-Baselines3), the check beside the paper's DDPG baseline
algorithm: sac
env:                                # binary.yaml's env block, key for key
  layout_preset: medium
  layout_seeds: [0, 1, 2, 3]        # training layouts (evaluation uses seeds from 1,000,000)
  density: high
  near_miss: default                # near-miss operator preset (default, day_shift, night_shift) or YAML
  randomization: sim2real           # --randomization overrides
  near_miss_reward_weight: 0.0      # the penalty stays out of the reward
envs: 64
# The budget is the binary PPO's experience: 1500 iterations x 64 envs x 24 steps = 2,304,000 env
# steps (binary.yaml), so the algorithms are compared on the same number of env steps. minutes
# caps the wall clock on a slow or shared machine.
env_steps: 2304000                  # environment steps across --resume stretches
minutes: 90                         # wall-clock cap across --resume stretches (--minutes overrides): twin critics cost more per step
checkpoint_minutes: 10              # training minutes between checkpoints (--checkpoint-minutes overrides)
torch_threads: 1                    # one: 64 small gradient steps per update; two OpenMP threads on two busy cores ran 30x slower (measured beside a PPO run)
seed: 0
# Stable-Baselines3 SAC. ddpg_binary's buffer, warm-up and update-to-data ratio; SAC's own step size
# and entropy terms at SB3's defaults (the SAC paper's 3e-4 and a learned coefficient aiming at an
# entropy of minus the action dimension).
sac:
  learning_rate: 0.0003             # SB3's default for SAC
  buffer_size: 200000               # ddpg_binary's
  batch_size: 256                   # SB3's default
  tau: 0.005                        # SB3's default
  gamma: 0.99                       # binary.yaml's
  learning_starts: 10000            # ddpg_binary's
  train_freq: 1                     # ddpg_binary's
  gradient_steps: 2                 # ddpg_binary's: two per vectorised step of 64 transitions
  ent_coef: auto                    # SB3's default: learned
  target_entropy: auto              # SB3's default: -2, minus the action dimension
network:                            # binary.yaml's actor / critic: the same MLP widths, activation and encoder
  hidden_dims: [128, 128]           # actor (pi) and critic (qf) MLPs
  activation: elu
  obs_normalization: true           # the proprio vector through rsl-rl's EmpiricalNormalization
  encoder_channels: [8, 16]
  encoder_stride: 3                 # 360 beams -> 120 -> 40 positions
  encoder_pool_bins: 20             # 20 sectors of 18 degrees
