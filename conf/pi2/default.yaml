# Defaults: rcmskill.learning.tasks (CostSettings, OriginalTask, NewTask).
defaults:
  - pi2_schema
