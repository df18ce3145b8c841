# The whole field is ice (one patch of 20 m radius, friction 0): the wheels spin, the robot
# does not move; the run must stop as stalled.
world:
  faults:
    low_friction_patches: 1
    patch_radius_m: 20.0
    patch_friction: 0.0
