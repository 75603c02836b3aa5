# binary_student_rated_anchored: the clean ablation of near_miss_student_rated_anchored (issue 23), as
# binary_student_rated is of near_miss_student_rated: the same distilled student and the same anchor,
# then PPO fine-tuning with lambda = 0.
description: the same student and anchor as near_miss_student_rated_anchored, then binary-reward PPO (lambda = 0), its ablation
env:
  layout_preset: medium
  layout_seeds: [0, 1, 2, 3]        # training layouts (evaluation uses seeds from 1,000,000)
  density: high
  near_miss: default                # near-miss operator preset (default, day_shift, night_shift) or YAML
  randomization: rated              # the robot as specified, worst corner included (issue 23); --randomization overrides
  near_miss_reward_weight: 0.0      # the penalty stays out of the reward
  observation:
    scan_spacing_steps: 3           # the 3 scans 0.3 s apart: crossing speed shows (4.5 beams for an AGV at 11 m)
    last_command: true              # DWA's memory, which its commands depend on (imitation loss 0.103 -> 0.075)
    drive_history_steps: 5          # 0.5 s of earlier odometry and commands: how the drive answered (issue 23)
envs: 64
rollout_steps: 24                   # steps per environment per iteration (2.4 s of driving)
iterations: 100                     # PPO fine-tuning after the distillation stage (near_miss_student's best checkpoint was 100 of 400)
torch_threads: 2
seed: 0
near_miss_advantage:
  mode: "off"                       # no near-miss term
  lambda_schedule:
    lambda_min: 0.0
    lambda_max: 0.0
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
  learning_rate: 0.00005           # fine-tuning (DRL-VO's step): at 3e-4 PPO unlearned the student (73% -> 54% rolling)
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
obs_groups:
  actor: [scan, proprio]            # what the deployed policy reads
  critic: [scan, proprio, privileged]
critic:
  class_name: warehouse_mj_train.models:ScanModel
  hidden_dims: [128, 128]
  activation: elu
  obs_normalization: true
  encoder_channels: [8, 16]
  encoder_stride: 3
  encoder_pool_bins: 20
distill:
  teacher: privileged_dwa           # reads the privileged group: the environment computes it
  teacher_settings:                 # the teacher this recipe was measured with (results/issue22/student.md):
    escape_drive_s: 0.0             # escapes held over the horizon, no turn-arounds; a student of today's
    turnaround_angles_rad: []       # default privileged_dwa hit racks: 61.5% (results/issue22/teacher.md)
    drive_from_draws: true          # the teacher reads the episode's drive and delays, and slows to stop as a nominal robot does
  rounds: 10                        # DAgger rounds after the teacher's own round (4 rounds: 32% success)
  steps_per_round: 800              # control steps per environment per round (80 s of driving)
  epochs: 6                         # passes over all samples so far after each round
  batch_size: 512                   # 2048 took too few steps: 4 rounds gave 32%, 6 rounds at 512 gave 77%
  learning_rate: 0.001
  override_weight: 5.0              # samples where the teacher overrode DWA's proposal
  finetune_std: 0.1                 # the actor's exploration when PPO takes over (0.2 halved its success)
  critic_warmup_iterations: 50      # PPO iterations that train the critic only
  anchor_learning_rate: 0.0005      # Adam's pull towards the student after each PPO update (10x the PPO's)
