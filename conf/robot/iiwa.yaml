# The KUKA iiwa shipped with pybullet_data, as a second robot.
defaults:
  - robot_schema
name: iiwa
# base-shoulder 0.36, shoulder-elbow 0.42, elbow-wrist 0.4, wrist-flange 0.126 m
reach: 1.306
