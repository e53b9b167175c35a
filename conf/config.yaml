# Root config of `python -m rcmskill.reproduce` (schema: rcmskill.config.Config).
# Every key here and in the groups is checked against the schema when composed.
defaults:
  - config_schema
  - _self_
  - demos: synthetic
  - dmp: default
  - gmm: default
  - pi2: default
  - robot: lwr4plus
  - paths: default
  - profile: paper
  - override hydra/job_logging: stdout

seed: 0
rcm:
  original: [-0.438, 0.4349, 0.2429]   # P_RCM, sec. IV.B
  new: [-0.345, 0.4342, 0.2521]        # P_RCM_new
goal: [-0.438, 0.4349, 0.1629]         # 8 cm below P_RCM; stays when the RCM moves
start: null                            # null: the demonstrations' mean start (eq. 1 rests there)
reproduction:                          # Fig. 3: eq. (2) from random starts
  n: 20
  k_p: 0.001                           # K_k^p of eq. (2), per sample^2 (the paper gives none)
notebooks: [demonstrations, gmm_basis, gmr_regression, pi2_original_rcm, pi2_new_rcm, robot_run]
jobs: 2                                # notebooks run at once (each in its own kernel)

hydra:
  job:
    chdir: false
  output_subdir: null
  run:
    dir: .
  sweep:
    dir: ${oc.env:RCMSKILL_MULTIRUN,multirun}/${now:%Y-%m-%d}/${now:%H-%M-%S}
    subdir: ${hydra.job.num}
