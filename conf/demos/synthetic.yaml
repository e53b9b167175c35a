# The synthetic hands-on demonstrator (docs/method.md); defaults: rcmskill.demos.SyntheticDemos.
defaults:
  - synthetic_schema
