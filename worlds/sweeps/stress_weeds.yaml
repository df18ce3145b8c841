# Stress: uniform weeds, 40 per m^2 (the issue's limit) and 80 (beyond).
# Part of the stress suite (worlds/stress/README.md): the straight 4-row stress field, both
# robots, the issue's limit and beyond it.
scenario: ../stress/weeds_uniform.yaml
seeds: [0, 1, 2]
run_time_limit_s: 900
grid:
  robot.plugin: [husky, bonnbot]
  world.weeds.density_per_m2: [40, 80]
x_label: "weeds per m^2 (uniform)"
