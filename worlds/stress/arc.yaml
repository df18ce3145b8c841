# Stress, curved rows: every row a circular arc of 10 m radius (curvature 0.1 1/m; the 8 m rows
# turn by 46 deg). Swept over 10 and 5 m radius by worlds/sweeps/stress_arc.yaml.
include: [include/small_field.yaml]
world:
  field:
    shape: arc
    arc_radius_m: 10
