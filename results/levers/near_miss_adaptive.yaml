# The adaptive step-size lever (results/README.md): training/presets/near_miss.yaml with rsl-rl's ppo.schedule: adaptive.
# near_miss: the paper's method (section 3.2). PPO whose policy advantage is A_t - lambda P_t, the
# near-miss penalty P_t = alpha exp(-beta d) of the lidar monitor, lambda annealed with success.
# Copy this file and edit it to make your own preset: warehouse-mj train --preset my_preset.yaml
description: near-miss PPO, the penalty in the advantage (step mode), lambda annealed by success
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
  schedule: adaptive                # rsl-rl's: the step steered to desired_kl (the lever of results/README.md)
  desired_kl: 0.01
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
