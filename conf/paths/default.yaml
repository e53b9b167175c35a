# Defaults: the dataclass paths_schema in rcmskill.config.
defaults:
  - paths_schema
