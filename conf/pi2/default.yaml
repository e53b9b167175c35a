# Defaults: the dataclass pi2_schema in rcmskill.config.
defaults:
  - pi2_schema
