# Defaults: rcmskill.core.DMPSettings.
defaults:
  - dmp_schema
