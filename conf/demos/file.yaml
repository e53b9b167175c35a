# Your own demonstrations: demos=file demos.path=PATH (a file, a directory or a glob).
# Defaults: rcmskill.demos.FileDemos (units, transform, rcm_tolerance, ...).
defaults:
  - file_schema
