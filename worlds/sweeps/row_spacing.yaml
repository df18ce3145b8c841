# Robustness to a wrong row distance (paper Fig. 7 bottom): real rows 20-80 cm apart, the
# navigation assumes 50 cm, once as the paper does (assumed) and once correcting the shift from
# the neighbouring rows it sees (estimate). Paper: 100 % rows for 40-60 cm.
# With the Husky (0.57 m track, 0.11 m wheels) the 25, 30 and 35 cm levels are refused at load
# (exit 2): its wheels would run over the neighbouring rows. They show as failed runs, not as
# navigation results; 20 cm passes with the wheels between the second rows.
scenario: ../paper_test_field.yaml
seeds: [0]
run_time_limit_s: 900
set:
  world.field.rows: 4
  world.field.row_length_m: 8
  world.field.row_spacing_std_m: 0.02
  navigation.row_spacing_m: 0.5
grid:
  navigation.row_spacing: [assumed, estimate]
  world.field.row_spacing_m: {from: 0.20, to: 0.80, step: 0.05}
x_label: "actual row distance (m); assumed 0.50"
paper:
  source: "Ahmadi et al., ICRA 2020, Fig. 7 (bottom)"
  claim: "100 % rows visited for row distances of 40–60 cm with 50 cm assumed (the paper's
    navigation is this sweep's `assumed` mode)."
  range: [0.40, 0.60]
  metric: visited_pct
  value: 100
