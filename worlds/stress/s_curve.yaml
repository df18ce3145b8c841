# Stress, S-shaped rows: 0.5 m amplitude over a 12 m wavelength (field 3's S, curvature up to
# 0.14 1/m). Swept over 0.5 and 1.0 m amplitude by worlds/sweeps/stress_shapes.yaml.
include: [include/small_field.yaml]
world:
  field:
    shape: s_shape
    s_amplitude_m: 0.5
    s_wavelength_m: 12
