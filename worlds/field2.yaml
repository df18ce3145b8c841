# Fig. 6 field 2: short and wide, many row changes (24 rows of 6 m).
include: [include/pipeline.yaml, include/husky.yaml, include/paper_field.yaml]
world:
  field:
    rows: 24
    row_length_m: 6
