# Reference for the stress suite: the clean small field with S-shaped rows (4 rows of 8 m,
# 0.5 m amplitude, 12 m wavelength: field 3's shape).
include: [include/small_field.yaml]
world:
  field:
    shape: s_shape
