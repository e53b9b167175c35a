# Defaults: the dataclass dmp_schema in rcmskill.config.
defaults:
  - dmp_schema
