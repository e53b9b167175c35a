# Root config of `python -m rcmskill.reproduce` and `python -m rcmskill.run`.
# Every value is a default of the schema rcmskill.pipeline.config.Config, composed from the
# settings of the classes that use them (docs/keys.md); this file and the group files only
# choose schemas and groups, and every key is checked against the schema when composed.
defaults:
  - config_schema
  - _self_
  - demos: synthetic
  - dmp: default
  - gmm: default
  - pi2: default
  - robot: lwr4plus
  - phantom: default
  - claims: default
  - learner: pi2
  - learners: default
  - rcm_map: default
  - paths: default
  - profile: paper
  - override hydra/job_logging: stdout
  - override hydra/help: rcmskill

hydra:
  job:
    chdir: false
  output_subdir: null
  run:
    dir: .
  sweep:
    dir: ${oc.env:RCMSKILL_MULTIRUN,multirun}/${now:%Y-%m-%d}/${now:%H-%M-%S}
    subdir: ${hydra.job.num}
  callbacks:
    report:
      _target_: rcmskill.pipeline.app.SweepReport
