demos:
  kind: synthetic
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
pi2:
  control_weight: 1.0
  n_reuse: 0
  eta1: 1000000.0
  eta2: 1000.0
  eta3: 10000000000.0
  sample_time: 0.001
  original:
    n_updates: 600
    n_rollouts: 10
    lam: 10.0
    noise: 0.003
    noise_decay: 0.995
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
    n_updates: 600
    n_rollouts: 40
    lam: 3.0
    noise: 0.02
    noise_decay: 0.993
    learn_goal: false
    goal_noise: 0.0003
    rcm_cost: via
    line: via_rcm
    terminal_weight: 10000000000.0
    compare_per_step: true
    snapshots:
    - 0
    - 10
    - 30
    - 100
    - -1
robot:
  name: lwr4plus
  tool_length: 0.25
  tool_diameter: 0.006
  reach: 1.1785
  rate: 50.0
  substeps: 20
  frames: 60
  fps: 10.0
  image:
  - 480
  - 360
paths:
  results: results
  notebooks: null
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
  'n': 20
  k_p: 0.001
notebooks:
- demonstrations
- gmm_basis
- gmr_regression
- pi2_original_rcm
- pi2_new_rcm
- robot_run
jobs: 2
