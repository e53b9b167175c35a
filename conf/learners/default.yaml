# The learners' comparison (Fig. 12); defaults: rcmskill.experiments.learners.ComparisonSettings.
defaults:
  - learners_schema
