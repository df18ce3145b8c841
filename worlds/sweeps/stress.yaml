# The stress suite on the curved field: every condition of worlds/stress/ at the issue's
# limit on the S-shaped 4-row field (field 3's S, worlds/stress/curved_field.yaml), Husky. The
# straight field, both robots and the levels beyond the limits are in stress_*.yaml.
seeds: [0, 1, 2]
run_time_limit_s: 900
set:
  world.field.shape: s_shape
grid:
  scenario: [../stress/small_field.yaml, ../stress/weeds_uniform.yaml,
             ../stress/weeds_patchy.yaml, ../stress/missing_plants.yaml,
             ../stress/gap_runs.yaml, ../stress/noise_flicker.yaml, ../stress/blur_jpeg.yaml,
             ../stress/latency_drops.yaml, ../stress/bumps.yaml, ../stress/closed_canopy.yaml,
             ../stress/low_sun.yaml]
  robot.plugin: [husky]
