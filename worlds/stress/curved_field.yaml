# The stress suite's curved field, and its S-shaped-rows condition: the small field with field
# 3's S (0.5 m amplitude over a 12 m wavelength, curvature up to 0.14 1/m; set in
# include/small_field.yaml, so `world.field.shape: s_shape` on any stress scenario gives this
# field). Swept over 0.5 and 1.0 m amplitude by worlds/sweeps/stress_shapes.yaml.
include: [include/small_field.yaml]
world:
  field:
    shape: s_shape
