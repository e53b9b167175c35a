# Your own demonstrations: demos=file demos.path=PATH (a CSV/NPZ file, a directory or a glob).
defaults:
  - file_schema
path: ???
