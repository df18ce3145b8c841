# Fig. 6 field 3: S-shaped rows (0.5 m amplitude, 12 m wavelength).
include: [include/pipeline.yaml, include/husky.yaml, include/paper_field.yaml]
world:
  field:
    rows: 8
    row_length_m: 20
    shape: s_shape
    s_amplitude_m: 0.5
    s_wavelength_m: 12
