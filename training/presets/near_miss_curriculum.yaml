# near_miss_curriculum: the near_miss preset, trained through a success-gated density curriculum
# (issue 22, item 5; warehouse_mj_train/curriculum.py): low density first, medium when 60% of the
# last 200 episodes at low succeeded, high (the run's density, where it is evaluated) likewise.
# The one change against near_miss: the curriculum block at the end. Measured as a lever on the
# training layouts (results/levers.md).
description: near-miss PPO (step mode) through a success-gated density curriculum, low to high
env:
  layout_preset: medium
  layout_seeds: [0, 1, 2, 3]        # training layouts (evaluation uses seeds from 1,000,000)
  density: high
  near_miss: default                # near-miss operator preset (default, day_shift, night_shift) or YAML
  randomization: sim2real           # --randomization overrides
  near_miss_reward_weight: 0.0      # the penalty stays out of the reward
envs: 64
rollout_steps: 24                   # steps per environment per iteration (2.4 s of driving)
iterations: 1500                    # the default budget
torch_threads: 2
seed: 0
near_miss_advantage:
  mode: step                        # step: A - lambda P (the paper); gae: A - lambda A_P (a penalty critic)
  lambda_schedule:
    lambda_min: 0.05                # while the robot explores
    lambda_max: 0.5                 # once it reaches goals reliably
    success_thresholds: [0.3, 0.5, 0.7]   # rolling success rate raising lambda a step each
    window: 200                     # finished episodes in the rolling rate
    max_step: 0.05                  # lambda rises at most this much per iteration
ppo:
  num_learning_epochs: 4            # 4, not rsl-rl's 5: 20% less update (bench --train), same learning per sample (A/B in docs/results/near_miss_curve.md)
  num_mini_batches: 4
  clip_param: 0.2
  gamma: 0.99
  lam: 0.95
  value_loss_coef: 1.0
  entropy_coef: 0.005
  learning_rate: 0.001
  max_grad_norm: 1.0
  schedule: fixed                   # not rsl-rl's adaptive: it froze seed 1 of near_miss and binary (results/README.md)
  desired_kl: 0.01                  # read by schedule: adaptive only
actor:
  class_name: warehouse_mj_train.models:ScanModel
  hidden_dims: [128, 128]
  activation: elu
  obs_normalization: true
  encoder_channels: [8, 16]
  encoder_stride: 3                 # 360 beams -> 120 -> 40 positions: the update's cost (bench --train)
  encoder_pool_bins: 20             # 20 sectors of 18 degrees
  distribution_cfg: {class_name: GaussianDistribution, init_std: 0.6, std_type: log, std_range: [0.05, 1.0]}
critic:
  class_name: warehouse_mj_train.models:ScanModel
  hidden_dims: [128, 128]
  activation: elu
  obs_normalization: true
  encoder_channels: [8, 16]
  encoder_stride: 3
  encoder_pool_bins: 20
curriculum:
  densities: [low, medium, high]    # rising; the last is env.density
  success_gate: 0.6                 # success over the stage's last `window` episodes that moves it on
  window: 200
