# Where the skill transfers (Fig. 13); defaults: rcmskill.experiments.rcm_map.MapSettings.
defaults:
  - rcm_map_schema
