# The learner of the tasks (notebooks 04-06); defaults: rcmskill.learning.PIBBSettings.
defaults:
  - pibb_schema
