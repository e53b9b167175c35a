# The learner of the tasks (notebooks 04-06): the paper's PI2, the tasks' own settings (pi2.*).
defaults:
  - pi2_schema
