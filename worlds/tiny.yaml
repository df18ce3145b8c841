# A small, fast field for tests: 3 rows of 4 m, coarse terrain grid, small margins.
include: [include/pipeline.yaml, include/husky.yaml, include/paper_field.yaml]
world:
  field:
    rows: 3
    row_length_m: 4
    headland_m: 1.0
  terrain:
    resolution_m: 0.1
    margin_m: 2.0
