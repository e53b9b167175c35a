# Defaults: rcmskill.core.SkillSettings.
defaults:
  - gmm_schema
