# Defaults: rcmskill.sim.PhantomSettings.
defaults:
  - phantom_schema
