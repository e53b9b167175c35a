# Defaults: the dataclass gmm_schema in rcmskill.config.
defaults:
  - gmm_schema
