# Defaults: rcmskill.experiments.claims.ClaimsSettings.
defaults:
  - claims_schema
