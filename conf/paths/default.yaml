# Defaults: rcmskill.pipeline.config.PathsConfig.
defaults:
  - paths_schema
