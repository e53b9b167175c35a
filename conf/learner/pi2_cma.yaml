# The learner of the tasks (notebooks 04-06); defaults: rcmskill.learning.PI2CMASettings.
defaults:
  - pi2_cma_schema
