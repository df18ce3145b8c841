# main: tiny with its field from the include part and two --set lines
include: [include/pipeline.yaml, include/husky.yaml, inc.yaml]
world:
  field: {rows: 2, row_length_m: 3, headland_m: 1.0}
  terrain: {resolution_m: 0.1, margin_m: 2.0}
#%%
# The paper's test field: 8 rows, 20 m long, 50 +- 5 cm apart, plants 5-15 cm apart.
world:
  field:
    rows: 8
    row_length_m: 20
    row_spacing_m: 0.5
    row_spacing_std_m: 0.05
    shape: straight
    headland_m: 1.5
    next_rows_side: left
  plants:
    gap_min_m: 0.05
    gap_max_m: 0.15
    lateral_std_m: 0.01
    radius_min_m: 0.04
    radius_max_m: 0.07
    missing_probability: 0.0
  terrain:
    amplitude_m: 0.0
#%%
world.field.rows=3
run.time_limit_s=20
