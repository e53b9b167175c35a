# The KUKA LWR4+ of the paper, modelled for this project (rcmskill/data/lwr4plus.urdf).
defaults:
  - robot_schema
name: lwr4plus
