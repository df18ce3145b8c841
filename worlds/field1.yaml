# Fig. 6 field 1: large and long (12 rows of 40 m), a few small weeds.
include: [include/pipeline.yaml, include/husky.yaml, include/paper_field.yaml]
world:
  field:
    rows: 12
    row_length_m: 40
  weeds:
    density_per_m2: 0.5
    radius_min_m: 0.01
    radius_max_m: 0.02
