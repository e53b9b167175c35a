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
