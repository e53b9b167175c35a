# @package _global_
# A CI-sized run: fewer PI2 updates with faster-decaying exploration, no literal-reading
# comparison; everything else as in the paper profile.
profile: quick
pi2:
  original:
    n_updates: 200
    noise_decay: 0.985
  new:
    n_updates: 300
    noise_decay: 0.99
    compare_per_step: false
learners:
  seeds: [100, 101]
  budget: 2000
  n_checkpoints: 10
  target_rollouts: 1000
rcm_map:
  grid: [2, 2]
  budget: 1000
  optimum: false
