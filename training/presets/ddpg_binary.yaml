# ddpg_binary: the paper's own binary baseline. DDPG from Stable-Baselines3 2.9.2 on the binary PPO's
# environment, reward and scan encoder (binary.yaml): the only safety signal is the binary collision
# penalty of the reward (-10 on any contact). The binary PPO stays the clean ablation of the method.
# Copy this file and edit it to make your own preset: warehouse-mj train --preset my_preset.yaml
description: binary-reward DDPG (Stable-Baselines3), the paper's baseline
algorithm: ddpg
env:                                # binary.yaml's env block, key for key
  layout_preset: medium
  layout_seeds: [0, 1, 2, 3]        # training layouts (evaluation uses seeds from 1,000,000)
  density: high
  near_miss: default                # near-miss operator preset (default, day_shift, night_shift) or YAML
  randomization: sim2real           # --randomization overrides
  near_miss_reward_weight: 0.0      # the penalty stays out of the reward
envs: 64
# The budget is the binary PPO's experience: 1500 iterations x 64 envs x 24 steps = 2,304,000 env
# steps (binary.yaml), so the two algorithms are compared on the same number of env steps. minutes
# caps the wall clock on a slow or shared machine; on 2 quiet cores the steps end first (below).
env_steps: 2304000                  # environment steps across --resume stretches
minutes: 60                         # wall-clock cap across --resume stretches (--minutes overrides)
checkpoint_minutes: 10              # training minutes between checkpoints (--checkpoint-minutes overrides)
torch_threads: 1                    # one: 64 small gradient steps per update; two OpenMP threads on two busy cores ran 30x slower (measured beside a PPO run)
seed: 0
# Stable-Baselines3 DDPG. Sources: SB3's DDPG defaults (learning_rate, batch_size, tau, gamma) and the
# RL Zoo's hyperparams/ddpg.yml (buffer_size, learning_starts, normal action noise of std 0.1).
# The update-to-data ratio is this project's: the Zoo's one gradient step per env step
# (gradient_steps: -1 with 64 envs, 64 steps of 256 samples per vectorised step) bought 64k env
# steps in 30 minutes here and never drove (issue 22). Two gradient steps per vectorised step (one
# per 32 transitions, each transition sampled about 8 times over the run) fit the 2.3M env steps
# into the hour: measured beside a PPO run, 450 env-steps/s and 14 gradient steps/s at this ratio.
ddpg:
  learning_rate: 0.001              # SB3's default and the RL Zoo's, actor and critic alike
  buffer_size: 200000               # the RL Zoo's; transitions, over all envs (about 1.7 GB at full)
  batch_size: 256                   # SB3's default
  tau: 0.005                        # SB3's default Polyak coefficient
  gamma: 0.99                       # SB3's default, and binary.yaml's: the same objective
  learning_starts: 10000            # the RL Zoo's: env steps of uniform random actions before learning
  train_freq: 1                     # update after every vectorised step (64 env steps)
  gradient_steps: 2                 # per vectorised step of 64 transitions (see above); -1: one per transition
  action_noise_std: 0.1             # NormalActionNoise std in SB3's [-1, 1] action units (the RL Zoo's)
network:                            # binary.yaml's actor / critic: the same MLP widths, activation and encoder
  hidden_dims: [128, 128]           # actor (pi) and critic (qf) MLPs
  activation: elu
  obs_normalization: true           # the proprio vector through rsl-rl's EmpiricalNormalization
  encoder_channels: [8, 16]
  encoder_stride: 3                 # 360 beams -> 120 -> 40 positions
  encoder_pool_bins: 20             # 20 sectors of 18 degrees
