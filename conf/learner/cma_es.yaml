# The learner of the tasks (notebooks 04-06); defaults: rcmskill.learning.CMAESSettings.
defaults:
  - cma_es_schema
