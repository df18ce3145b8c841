# Fig. 6 field 4: parabola-shaped rows (curvature 0.02 1/m at the vertex in the row middle).
include: [include/pipeline.yaml, include/husky.yaml, include/paper_field.yaml]
world:
  field:
    rows: 8
    row_length_m: 20
    shape: parabola
    parabola_curvature_1pm: 0.02
