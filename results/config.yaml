demos:
  n_demos: 7
  n_samples: 1000
  start_above_rcm:
  - 0.0
  - 0.0
  - 0.15
  start_radius: 0.05
  duration_range:
  - 0.9
  - 1.3
  passage_range:
  - 0.5
  - 0.65
  tremor_amplitude: 0.00015
  tremor_band:
  - 8.0
  - 12.0
  noise_std: 3.0e-05
  hold:
  - 0.2
  - 0.3
  balanced: true
  rate: 1000.0
  kind: synthetic
dmp:
  n_basis: 30
  width: 2.0
  alpha_s: 0.01
  k_p: 1.0
  k_v: null
  dt: 1.0
  scaling: none
  scale_floor: 0.01
gmm:
  n_components: 10
  tol: 0.0001
  max_iter: 500
  reg_covar: 1.0e-06
  init: time
  covariance: paper
  start_blend: 100
pi2:
  control_weight: 1.0
  fix_start: true
  eta1: 1000000.0
  eta2: 1000.0
  eta3: 10000000000.0
  sample_time: 0.001
  original:
    n_rollouts: 10
    lam: 10.0
    noise_decay: 0.995
    n_reuse: 0
    n_updates: 600
    noise: 0.003
    learn_goal: true
    goal_noise: 0.0003
    disturbance: 0.005
    goal_disturbance: 0.005
    terminal_weight: 1000000000.0
    snapshots:
    - 0
    - 10
    - 30
    - 100
    - -1
  new:
    n_rollouts: 40
    lam: 3.0
    noise_decay: 0.993
    n_reuse: 0
    n_updates: 600
    noise: 0.02
    learn_goal: false
    goal_noise: 0.0003
    rcm_cost: via
    line: via_rcm
    terminal_weight: 10000000000.0
    snapshots:
    - 0
    - 10
    - 30
    - 100
    - -1
    compare_per_step: true
robot:
  name: lwr4plus
  tool_length: 0.25
  tool_diameter: 0.006
  rate: 50.0
  substeps: 20
  port_tolerance: 0.005
  solver_iterations: 10
  position_gain: 1.0
  velocity_gain: 1.0
  frames: 60
  fps: 10.0
  image:
  - 480
  - 360
phantom:
  wall: 0.01
  port_width: 0.03
  slope:
  - 0.0989
  - 0.0
  half_extent:
  - 0.16
  - 0.15
  wall_tolerance: 0.005
paths:
  results: results
  notebooks: null
claims:
  passage_mm: 1.0
  goal_mm: 1.0
  reference_rms_mm: 1.0
  tip_rms_mm: 1.0
  shaft_rcm_mm: 1.0
profile: paper
seed: 0
rcm:
  original:
  - -0.438
  - 0.4349
  - 0.2429
  new:
  - -0.345
  - 0.4342
  - 0.2521
goal:
- -0.438
- 0.4349
- 0.1629
start: null
reproduction:
  stiffness_scale: 5.0e-08
  k_max: 0.05
  k_p: 0.001
  stiffness: conditional
  'n': 20
  readings:
  - eq2
  - tracking
  box_scales:
  - 1.0
  - 2.0
learner:
  name: pi2
learners:
  names:
  - pi2
  - pibb
  - pi2_cma
  - cma_es
  seeds:
  - 100
  - 101
  - 102
  - 103
  - 104
  - 105
  - 106
  - 107
  - 108
  - 109
  budget: 10000
  n_checkpoints: 25
  first_checkpoint: 100
  target_rollouts: 5000
  target_ratio: 2.0
  n_jobs: 2
  pibb:
    n_rollouts: 20
    covariance: adapt
    decay: 0.99
    structure: diagonal
    learning_rate: 0.3
    min_std: 0.03
    max_std: 3.0
    mirrored: true
    h: 3.0
  pi2_cma:
    n_rollouts: 10
    covariance: adapt
    decay: 0.99
    structure: diagonal
    learning_rate: 0.5
    min_std: 0.01
    max_std: 3.0
    mirrored: true
    lam: 3.0
  cma_es:
    popsize: 20
    sigma0: 0.3
    diagonal: 0
    active: true
    covariance_rate: 0.025
rcm_map:
  grid:
  - 7
  - 7
  extent:
  - 0.1
  - 0.1
  learner: pi2_cma
  budget: 5000
  optimum: true
  n_jobs: 2
notebooks:
- demonstrations
- gmm_basis
- gmr_regression
- pi2_original_rcm
- pi2_new_rcm
- robot_run
- learners
- rcm_map
jobs: 2
log_level: warning
allow_failed_claims: false
