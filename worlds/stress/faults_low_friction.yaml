# Six muddy patches of 0.6 m radius with friction 0.05 on the rows.
world:
  faults:
    low_friction_patches: 6
    patch_radius_m: 0.6
    patch_friction: 0.05
