# The stress suite's field: the paper's field cut to 4 rows of 8 m (like worlds/tiny.yaml, but
# the paper's terrain grid and headland), Husky, default pipeline. Straight by default; the
# S-curve used by `curved_field.yaml` is set here too, so `world.field.shape: s_shape` on any
# stress scenario gives the curved field.
include: [../../include/pipeline.yaml, ../../include/husky.yaml, ../../include/paper_field.yaml]
world:
  field:
    rows: 4
    row_length_m: 8
    # The curved field: field 3's S (0.5 m amplitude, 12 m wavelength), 2/3 of a wavelength
    # over the 8 m rows, so each row bends one way and back past its start line.
    s_amplitude_m: 0.5
    s_wavelength_m: 12
